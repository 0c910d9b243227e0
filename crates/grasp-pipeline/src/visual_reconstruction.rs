//! The visual reconstruction (thesis Sec. 3.2–3.3) on a rendered mesh: the visual preshape,
//! then the elastic reticulum shrinking from the preshaped ellipsoid onto the silhouettes'
//! visual hull, with its intermediate shapes kept for pictures.

use std::time::Instant;

use grasp_core::{Ellipsoid, Point3, SurfaceGrid, TableClippedHull, VisualHull};
use recon::{Observers, ReconInfo, ReconParams, Reconstruction};
use serde::Serialize;
use triangle_mesh::TriangleMesh;
use vision::SilhouetteHull;

use crate::error::PipelineError;
use crate::visual_preshape::{VisualPreshape, VisualPreshapeParams, visual_preshape};
use recon::{HullAccuracy, SurfaceAccuracy, surface_accuracy};

/// Parameters of [`visual_reconstruction`].
#[derive(Debug, Clone, Default)]
pub struct VisualReconstructionParams {
    /// Everything up to the ellipsoid.
    pub preshape: VisualPreshapeParams,
    /// The reticulum and its dynamics (n_s, m, k, b, F_a, ε, caps, snapshot period).
    pub recon: ReconParams,
    /// The table plane `z = table_height` (`world`, m): the hull is cut there, so the
    /// reconstructed surface never goes below the table and its bottom lies on it
    /// ([`grasp_core::TableClippedHull`]). `None`: the table the job knows (the visual grasp
    /// and `visual_reconstruction` set it), or an uncut hull where none is known.
    pub table_height: Option<f64>,
}

/// Wall-clock timings (ms) of the whole job, rendering excluded.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ReconstructionTimings {
    /// Silhouettes, bounding boxes, triangulation.
    pub vision: f64,
    /// Halfspaces, polyhedron, moments, ellipsoid, enlargement.
    pub preshape: f64,
    /// Building the hull oracle and running the reticulum to equilibrium.
    pub recon: f64,
    /// vision + preshape + recon.
    pub total: f64,
}

/// Everything the visual reconstruction produced.
pub struct VisualReconstruction {
    /// The preshape stage's results (cameras, views, silhouettes, centroid, ellipsoid).
    pub preshape: VisualPreshape,
    /// The silhouettes' visual hull, cut by the table plane.
    pub hull: TableClippedHull<SilhouetteHull>,
    /// The reconstruction's info (iterations, convergence, reason).
    pub info: ReconInfo,
    /// Extra scaling of the preshaped ellipsoid so that the reticulum starts outside the hull
    /// (1 when the preshape already wrapped it).
    pub wrap_factor: f64,
    /// The final surface (points, outward normals, neighbours).
    pub surface: SurfaceGrid,
    /// Its triangulation (indices into `surface.points`, outward).
    pub triangles: Vec<[usize; 3]>,
    /// Intermediate shapes: (step, points), every `recon.snapshot_every` steps.
    pub snapshots: Vec<(usize, Vec<Point3>)>,
    /// Timings.
    pub timing_ms: ReconstructionTimings,
}

/// The reconstruction started on `ellipsoid`, pulled towards [`recon::attraction_centre`].
/// A preshape's ellipsoid contains the visual hull by construction ([`preshape::preshape`]);
/// an ellipsoid from elsewhere that leaves a reticulum point inside `hull` is grown by 5 %
/// steps (up to ×2) until none starts inside. Returns the reconstruction and the factor used.
pub fn wrapped_reconstruction(
    ellipsoid: &Ellipsoid,
    centroid: Point3,
    hull: &dyn VisualHull,
    params: &ReconParams,
) -> Result<(Reconstruction, f64), PipelineError> {
    let centroid = recon::attraction_centre(ellipsoid, centroid, hull);
    let mut factor = 1.0;
    loop {
        let e = ellipsoid
            .scaled(factor)
            .map_err(vision::VisionError::from)?;
        match Reconstruction::new(&e, centroid, hull, params.clone()) {
            Err(recon::ReconError::EllipsoidNotWrapping { .. }) if factor < 2.0 => factor *= 1.05,
            other => return Ok((other?, factor)),
        }
    }
}

impl VisualReconstruction {
    /// Chamfer and Hausdorff distances of the final surface against a reference mesh (see
    /// [`surface_accuracy`] for the sampling).
    pub fn accuracy_against(
        &self,
        mesh: &TriangleMesh,
        samples: usize,
    ) -> Result<SurfaceAccuracy, PipelineError> {
        Ok(surface_accuracy(
            &self.surface.points,
            &self.triangles_u32(),
            &mesh.vertices,
            &mesh.triangles,
            samples,
        )?)
    }

    /// The limit the silhouettes set, measured: [`recon::hull_accuracy`] on this hull, over
    /// the initial reticulum's box (the ellipsoid contains the hull), against `mesh`.
    pub fn hull_accuracy(
        &self,
        mesh: &TriangleMesh,
        spacing: f64,
        samples: usize,
    ) -> Result<HullAccuracy, PipelineError> {
        let start = self.snapshots.first().map(|s| &s.1);
        Ok(recon::hull_accuracy(
            &self.hull,
            start.unwrap_or(&self.surface.points),
            (&self.surface.points, &self.triangles_u32()),
            (&mesh.vertices, &mesh.triangles),
            spacing,
            samples,
        )?)
    }

    /// The triangulation with `u32` indices (as meshes store them).
    pub fn triangles_u32(&self) -> Vec<[u32; 3]> {
        self.triangles.iter().map(|t| t.map(|i| i as u32)).collect()
    }
}

/// Runs the visual preshape on `mesh` (table at `z = table_height`) and the reconstruction.
pub fn visual_reconstruction(
    mesh: &TriangleMesh,
    table_height: f64,
    params: &VisualReconstructionParams,
) -> Result<VisualReconstruction, PipelineError> {
    let mut with_table = params.clone();
    let table = *with_table.table_height.get_or_insert(table_height);
    let cut = &mut with_table.preshape.preshape.table_height;
    cut.get_or_insert(table);
    reconstruction_from_preshape(
        visual_preshape(mesh, table_height, &with_table.preshape)?,
        &with_table,
    )
}

/// The reconstruction (Sec. 3.3) on a visual preshape made already (of rendered views or
/// of photos, [`crate::preshape_from_acquisition`]): the silhouettes' hull, the wrapped
/// ellipsoid's reticulum shrunk onto it, snapshots every `recon.snapshot_every` steps.
pub fn reconstruction_from_preshape(
    pre: VisualPreshape,
    params: &VisualReconstructionParams,
) -> Result<VisualReconstruction, PipelineError> {
    let t0 = Instant::now();
    let hull = TableClippedHull {
        hull: SilhouetteHull::new(&pre.cameras, &pre.silhouettes)?,
        table_height: params.table_height,
    };
    let (mut recon, wrap_factor) = wrapped_reconstruction(
        &pre.preshape.ellipsoid,
        pre.centroid.point,
        &hull,
        &params.recon,
    )?;
    let mut snapshots: Vec<(usize, Vec<Point3>)> = vec![(0, recon.positions().to_vec())];
    let mut keep = |grid: &std::sync::Arc<SurfaceGrid>, step: usize| {
        crate::report_progress("reticulum steps", step, 0);
        snapshots.push((step, grid.points.clone()))
    };
    let info = recon.run(
        &hull,
        Observers {
            slot: None,
            callback: Some(&mut keep),
        },
    );
    crate::report_progress("reticulum steps", info.iterations, info.iterations);
    let surface = recon.surface_grid();
    let triangles = recon.reticulum().triangles();
    let recon_ms = t0.elapsed().as_secs_f64() * 1e3;
    let timing_ms = ReconstructionTimings {
        vision: pre.timing_ms.vision,
        preshape: pre.timing_ms.preshape,
        recon: recon_ms,
        total: pre.timing_ms.total + recon_ms,
    };
    Ok(VisualReconstruction {
        preshape: pre,
        hull,
        info,
        wrap_factor,
        surface,
        triangles,
        snapshots,
        timing_ms,
    })
}
