//! # preshape
//!
//! Thesis Sec. 3.2.3 (and the initial grasp of Sec. 3.4.1): per view the four planes through
//! the camera centre and two adjacent bounding-box corners (eq. (3.1), `A x ≤ d`), the
//! vertices of the polyhedron `P` they bound (interior point by LP, halfspace intersection
//! through the dual convex hull), the central moments `μ_ijk` of the vertices and the
//! pseudo-inertia tensor whose eigen-decomposition gives an ellipsoid, enlarged until every
//! silhouette lies inside its outline: the surface that starts the reconstruction (Sec. 3.3).
//!
//! Everything is in the `world` frame, in metres. Pipeline: [`bounding_planes`] →
//! [`polyhedron_vertices`] → [`vertex_moments`] → [`ellipsoid_from_moments`] →
//! [`enlarge_to_silhouettes`] (or [`enlarge_to_contain`]); [`preshape`] runs them all;
//! [`initial_grasp`] places the fingertips of Sec. 3.4.1.
//!
//! ```
//! use grasp_core::{Point3, Vector3};
//! use preshape::{PreshapeParams, ViewCone, preshape, initial_grasp};
//!
//! // A cube of half-side h at the origin seen by 3 cameras on the axes at distance D: each
//! // bounding-box cone passes through the cube's silhouette corners.
//! let (h, dist) = (0.05, 1.0);
//! let view = |axis: usize| {
//!     let mut c = Vector3::zeros();
//!     c[axis] = dist;
//!     let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
//!     // The near face's corners bound the silhouette of an axis-aligned cube.
//!     let corner = |su: f64, sv: f64| {
//!         let mut p = Vector3::zeros();
//!         p[axis] = h;
//!         p[u] = su * h;
//!         p[v] = sv * h;
//!         p - c
//!     };
//!     ViewCone {
//!         camera_center: Point3::from(c),
//!         corner_rays: [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)],
//!     }
//! };
//! let views = [view(0), view(1), view(2)];
//! // Silhouette boundary rays: here just the corner rays themselves.
//! let rays: Vec<_> = views
//!     .iter()
//!     .flat_map(|v| v.corner_rays.map(|r| (v.camera_center, r)))
//!     .collect();
//! let result = preshape(&views, &rays, &PreshapeParams::default()).unwrap();
//! // P contains the cube: every corner satisfies A x ≤ d.
//! for s in 0..8 {
//!     let corner = Point3::new(
//!         if s & 1 == 0 { -h } else { h },
//!         if s & 2 == 0 { -h } else { h },
//!         if s & 4 == 0 { -h } else { h },
//!     );
//!     assert!(result.halfspaces.max_violation(&corner) <= 1e-12);
//! }
//! assert!(result.ellipsoid.semi_axes[2] > h);
//! let fingers = initial_grasp(&result.ellipsoid, 3).unwrap();
//! assert_eq!(fingers.len(), 3);
//! ```
//!
//! Failure is typed ([`PreshapeError`]): e.g. a single view bounds no finite polyhedron and
//! gives [`PreshapeError::UnboundedPolyhedron`].

mod enlargement;
mod error;
mod halfspaces;
mod initial_grasp;
mod interior_point;
mod moments;
mod outline_cone;
mod polyhedron;
mod preshape;
mod view_cone;

pub use enlargement::{
    ContainmentInfo, EnlargementInfo, EnlargementParams, enlarge_to_contain, enlarge_to_silhouettes,
};
pub use error::PreshapeError;
pub use halfspaces::{HalfspaceSystem, bounding_planes};
pub use initial_grasp::initial_grasp;
pub use moments::{EIGEN_FLOOR, VertexMoments, ellipsoid_from_moments, vertex_moments};
pub use outline_cone::{OUTLINE_PLANES, outline_planes};
pub use polyhedron::{
    HINT_SLACK, Polyhedron, PolyhedronInfo, PolyhedronParams, polyhedron_vertices,
    polyhedron_vertices_about, unrefined_vertices,
};
pub use preshape::{CONTAINMENT_MARGIN, Preshape, PreshapeParams, preshape};
pub use view_cone::ViewCone;
