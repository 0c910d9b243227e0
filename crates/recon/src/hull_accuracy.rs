//! How a reconstructed surface and its reference compare with the visual hull's own
//! boundary: the limit any silhouette-driven surface is judged against.

use grasp_core::{Point3, Vector3, VisualHull};

use crate::error::ReconError;
use crate::hull_surface::{HullSurface, hull_surface};
use crate::surface_accuracy::{SurfaceAccuracy, surface_accuracy};

/// The visual hull's boundary and how the reference and the reconstruction compare with it
/// ([`hull_accuracy`]).
#[derive(Debug, Clone)]
pub struct HullAccuracy {
    /// The hull's boundary mesh (the hull oracle's frame, m).
    pub surface: HullSurface,
    /// The hull's boundary against the reference: the best a silhouette-driven surface can
    /// do.
    pub hull_vs_object: SurfaceAccuracy,
    /// The reconstructed surface against the hull's boundary.
    pub recon_vs_hull: SurfaceAccuracy,
}

/// A triangle mesh: vertices (m) and triangles (indices into them).
pub type MeshRef<'a> = (&'a [Point3], &'a [[u32; 3]]);

/// The hull's boundary ([`hull_surface`], grid `spacing` m) over the box of `enclosing`
/// (points around the hull, e.g. the reticulum's start on an ellipsoid that contains it)
/// grown by two cells and 2 % of its diagonal, judged against `reference` and judging
/// `recon`, both with [`surface_accuracy`]'s area sampling (`samples` each way).
pub fn hull_accuracy(
    hull: &dyn VisualHull,
    enclosing: &[Point3],
    recon: MeshRef<'_>,
    reference: MeshRef<'_>,
    spacing: f64,
    samples: usize,
) -> Result<HullAccuracy, ReconError> {
    let Some(first) = enclosing.first() else {
        return Err(ReconError::Accuracy {
            message: "no points around the hull to bound its box".into(),
        });
    };
    let (mut lo, mut hi) = (*first, *first);
    for p in enclosing {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let pad = Vector3::repeat(2.0 * spacing + 0.02 * (hi - lo).norm());
    let surface = hull_surface(hull, &(lo - pad), &(hi + pad), spacing)?;
    let hull_vs_object = surface_accuracy(
        &surface.vertices,
        &surface.triangles,
        reference.0,
        reference.1,
        samples,
    )?;
    let recon_vs_hull = surface_accuracy(
        recon.0,
        recon.1,
        &surface.vertices,
        &surface.triangles,
        samples,
    )?;
    Ok(HullAccuracy {
        surface,
        hull_vs_object,
        recon_vs_hull,
    })
}
