//! The whole preshape stage (thesis Sec. 3.2.3): views → planes → polyhedron → moments →
//! ellipsoid → enlarged ellipsoid.

use grasp_core::{Ellipsoid, Point3, Vector3};

use crate::enlargement::{
    EnlargementInfo, EnlargementParams, containment_factor, enlarge_to_silhouettes,
};
use crate::error::PreshapeError;
use crate::halfspaces::{HalfspaceSystem, bounding_planes};
use crate::moments::{VertexMoments, ellipsoid_from_moments, vertex_moments};
use crate::polyhedron::{Polyhedron, PolyhedronParams, polyhedron_vertices};
use crate::view_cone::ViewCone;

/// Parameters of [`preshape`] (TOML-loadable; unknown keys rejected).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PreshapeParams {
    /// Polyhedron vertex enumeration (defaults: [`PolyhedronParams::default`]).
    pub polyhedron: PolyhedronParams,
    /// Enlargement (default margin 1.05).
    pub enlargement: EnlargementParams,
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
    /// The enlarged ellipsoid: the initial reconstruction surface (Sec. 3.3).
    pub ellipsoid: Ellipsoid,
    /// The enlargement applied (silhouettes) and the one containing `P` would need
    /// (`polyhedron_factor`, reported only).
    pub enlargement: EnlargementInfo,
}

/// Runs Sec. 3.2.3 end to end, in `world` (m).
///
/// [`bounding_planes`] (eq. (3.1)) → [`polyhedron_vertices`] → [`vertex_moments`] →
/// [`ellipsoid_from_moments`] → [`enlarge_to_silhouettes`] with `boundary_rays` (camera
/// centre, direction through a silhouette boundary pixel). The result's ellipsoid has every
/// silhouette inside its outline in every view; it is **not** scaled to contain `P`'s
/// vertices, but `enlargement.polyhedron_factor` reports the scale (relative to
/// `raw_ellipsoid`) that would need.
///
/// Errors: see the stages; fewer than 2 views (or views all from one centre or direction)
/// give [`PreshapeError::UnboundedPolyhedron`]; no boundary rays give
/// [`PreshapeError::EmptyInput`].
pub fn preshape(
    views: &[ViewCone],
    boundary_rays: &[(Point3, Vector3)],
    params: &PreshapeParams,
) -> Result<Preshape, PreshapeError> {
    let halfspaces = bounding_planes(views)?;
    let polyhedron = polyhedron_vertices(&halfspaces, &params.polyhedron)?;
    let moments = vertex_moments(&polyhedron.vertices)?;
    let raw_ellipsoid = ellipsoid_from_moments(&moments, polyhedron.vertices.len())?;
    let (ellipsoid, mut enlargement) =
        enlarge_to_silhouettes(&raw_ellipsoid, boundary_rays, &params.enlargement)?;
    enlargement.polyhedron_factor =
        Some(containment_factor(&raw_ellipsoid, &polyhedron.vertices)?.0);
    Ok(Preshape {
        halfspaces,
        polyhedron,
        moments,
        raw_ellipsoid,
        ellipsoid,
        enlargement,
    })
}
