//! The whole preshape stage (thesis Sec. 3.2.3): views → planes → polyhedron → moments →
//! ellipsoid → enlarged ellipsoid.

use grasp_core::{Ellipsoid, Point3, Vector3};

use crate::enlargement::{
    EnlargementInfo, EnlargementParams, containment_factor, enlarge_to_silhouettes,
};
use crate::error::PreshapeError;
use crate::halfspaces::{HalfspaceSystem, bounding_planes};
use crate::moments::{VertexMoments, ellipsoid_from_moments, vertex_moments};
use crate::outline_cone::outline_planes;
use crate::polyhedron::{Polyhedron, PolyhedronParams, polyhedron_vertices, unrefined_vertices};
use crate::view_cone::ViewCone;

/// Parameters of [`preshape`] (TOML-loadable; unknown keys rejected).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PreshapeParams {
    /// Polyhedron vertex enumeration (defaults: [`PolyhedronParams::default`]).
    pub polyhedron: PolyhedronParams,
    /// Enlargement (default margin 1.05).
    pub enlargement: EnlargementParams,
    /// The table plane `z = table_height` (`world`, m) the object stands on, or none. It
    /// bounds the hull from below for the containment (the cameras above a table never see
    /// under the object, so the visual hull reaches below the table); the moments, and so
    /// the ellipsoid's shape, are those of `P` (eq. (3.1)) either way. `-inf` is no table,
    /// as `None`; NaN and `+inf` are refused.
    pub table_height: Option<f64>,
}

/// Everything the preshape stage computed, in `world` (m); serialisable as `preshape.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Preshape {
    /// The stacked bounding planes `A x ≤ d` (eq. (3.1)), 4 rows per view.
    pub halfspaces: HalfspaceSystem,
    /// The polyhedron `P` and its vertices.
    pub polyhedron: Polyhedron,
    /// Central moments of the vertices and the pseudo-inertia tensor.
    pub moments: VertexMoments,
    /// The ellipsoid of the moments, before enlargement.
    pub raw_ellipsoid: Ellipsoid,
    /// The enlarged ellipsoid: the initial reconstruction surface (Sec. 3.3). It contains
    /// the silhouettes' outline cones (above the table when there is one), and so the
    /// visual hull.
    pub ellipsoid: Ellipsoid,
    /// The enlargement applied: the larger of the silhouettes' and the containment's
    /// factors, times the margin.
    pub enlargement: EnlargementInfo,
}

/// The scale beyond the hull's convex bound the ellipsoid keeps, so that the reticulum
/// starts strictly outside the hull. The bound is conservative already (boxes grown by a
/// margin in pixels, outlines of pixel corners), so it needs no more; the silhouettes'
/// criterion keeps its own margin ([`EnlargementParams::margin`]) for the pixel errors it
/// is exposed to.
pub const CONTAINMENT_MARGIN: f64 = 1.001;

/// Runs Sec. 3.2.3 end to end, in `world` (m).
///
/// [`bounding_planes`] (eq. (3.1)) → [`polyhedron_vertices`] → [`vertex_moments`] →
/// [`ellipsoid_from_moments`] → the enlargement, by the larger of two factors:
/// - [`enlarge_to_silhouettes`]'s with `boundary_rays` (camera centre, direction through a
///   vertex of a silhouette's convex outline), times the margin: every silhouette inside
///   the ellipsoid's outline in every view (the thesis' criterion);
/// - the containment's: every vertex inside of the convex polyhedron bounded by `P`'s
///   planes, every view's outline cone circumscribed by a few planes ([`outline_planes`])
///   and the table plane ([`PreshapeParams::table_height`]). Each silhouette lies inside its outline and its
///   bounding box, so that polyhedron contains the visual hull; it is convex, so the
///   ellipsoid containing its vertices contains all of it. The reconstruction starts
///   outside the hull **by construction**, which the silhouettes' criterion alone does not
///   give (a hull is an intersection of cones, not the cone of one outline). Times
///   [`CONTAINMENT_MARGIN`].
///
/// `boundary_rays` must give one view's rays consecutively (as `vision::boundary_rays`
/// does, view after view).
///
/// Errors: see the stages; fewer than 2 views (or views all from one centre or direction)
/// give [`PreshapeError::UnboundedPolyhedron`]; no boundary rays give
/// [`PreshapeError::EmptyInput`]; a table above the whole hull's bound gives
/// [`PreshapeError::EmptyPolyhedron`].
pub fn preshape(
    views: &[ViewCone],
    boundary_rays: &[(Point3, Vector3)],
    params: &PreshapeParams,
) -> Result<Preshape, PreshapeError> {
    let halfspaces = bounding_planes(views)?;
    let polyhedron = polyhedron_vertices(&halfspaces, &params.polyhedron)?;
    let moments = vertex_moments(&polyhedron.vertices)?;
    let raw_ellipsoid = ellipsoid_from_moments(&moments, polyhedron.vertices.len())?;
    let (_, mut enlargement) =
        enlarge_to_silhouettes(&raw_ellipsoid, boundary_rays, &params.enlargement)?;
    let bound = hull_bound(
        &halfspaces,
        boundary_rays,
        polyhedron.interior_point,
        params,
    )?;
    let (containment, _) = containment_factor(&raw_ellipsoid, &bound)?;
    enlargement.polyhedron_factor = Some(containment);
    enlargement.factor =
        (enlargement.silhouette_factor * enlargement.margin).max(containment * CONTAINMENT_MARGIN);
    let ellipsoid = raw_ellipsoid.scaled(enlargement.factor)?;
    Ok(Preshape {
        halfspaces,
        polyhedron,
        moments,
        raw_ellipsoid,
        ellipsoid,
        enlargement,
    })
}

/// The convex bound of the visual hull the ellipsoid must contain: `P`'s planes, the
/// outline cones' and the table's (`P`'s interior point as the hint that usually spares
/// the LP).
fn hull_bound(
    box_planes: &HalfspaceSystem,
    boundary_rays: &[(Point3, Vector3)],
    hint: Point3,
    params: &PreshapeParams,
) -> Result<Vec<Point3>, PreshapeError> {
    let mut bound = box_planes.clone();
    let outlines = outline_planes(boundary_rays);
    bound.normals.extend(outlines.normals);
    bound.offsets.extend(outlines.offsets);
    match params.table_height {
        Some(z) if z.is_nan() || z == f64::INFINITY => {
            return Err(PreshapeError::InvalidParameter {
                name: "table_height",
                value: z,
                expected: "finite, or -inf for no table",
            });
        }
        Some(z) if z > f64::NEG_INFINITY => {
            bound.normals.push(-Vector3::z());
            bound.offsets.push(-z);
        }
        _ => {}
    }
    unrefined_vertices(&bound, Some(hint), &params.polyhedron)
}
