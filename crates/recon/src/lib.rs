//! # recon
//!
//! The elastic reticulum of thesis Sec. 3.3: `n_s` points sampled on the preshaped
//! ellipsoid, each a mass `m` with a damper `b` and springs `k` to its four cross
//! neighbours (each pole to its whole nearest parallel),
//!
//! ```text
//! m ẍ_ij   + b ẋ_ij   + k(4 x_ij − x_{i−1,j} − x_{i,j+1} − x_{i+1,j} − x_{i,j−1}) = f_ij
//! m ẍ_pole + b ẋ_pole + k(n_m x_pole − Σ_j x_{nearest parallel, j})              = f_pole
//! ```
//!
//! pushed toward the estimated centroid by `f = α F_a n`, with α reversing and shrinking
//! (`α ← −ε α`) at every crossing of the visual-hull boundary, until the surface balances on
//! the hull. The hull is any [`grasp_core::VisualHull`] oracle; the initial surface a
//! [`grasp_core::Ellipsoid`]; the output [`grasp_core::SurfaceGrid`] snapshots (points,
//! outward normals, neighbours), a triangulation, PLY/OBJ files and a JSON report. All
//! geometry is in the frame of the ellipsoid and the oracle (normally `world`), metres.
//!
//! ```
//! use grasp_core::{Ellipsoid, Point3, VisualHull};
//! use recon::{Observers, ReconParams, Reconstruction, StopReason};
//!
//! /// A sphere of radius 5 cm at the origin as the visual hull.
//! struct Sphere;
//! impl VisualHull for Sphere {
//!     fn contains(&self, p: &Point3) -> bool {
//!         p.coords.norm() <= 0.05
//!     }
//! }
//!
//! // Start from a 7 cm sphere, thesis parameters (n_s = 1500 → 39 × 39 + 2 = 1523 points).
//! let start = Ellipsoid::sphere(Point3::origin(), 0.07).unwrap();
//! let mut recon = Reconstruction::new(&start, Point3::origin(), &Sphere, ReconParams::default())?;
//! let info = recon.run(&Sphere, Observers::default());
//! assert!(info.converged && info.reason == StopReason::Equilibrium);
//! assert_eq!(info.points, 1523);
//! let worst = recon
//!     .positions()
//!     .iter()
//!     .map(|p| (p.coords.norm() - 0.05).abs())
//!     .fold(0.0, f64::max);
//! assert!(worst < 1e-4, "every point within 0.1 mm of the sphere, got {worst}");
//! # Ok::<(), recon::ReconError>(())
//! ```
//!
//! Modules, one concept each: [`Reticulum`] (topology, latitude law, triangulation),
//! [`Integrator`] (dynamics, time step, stability bound), [`AlphaSequence`] (the α law and
//! the crossing velocity rule), [`surface_quantities`] (normals, volume, volume centroid),
//! [`SnapshotSlot`]/[`Observers`] (publishing), [`mesh_export`] (PLY/OBJ),
//! [`bisect_to_hull`] (the ray-bisection reference), [`Reconstruction`] (the run),
//! [`surface_accuracy`] (area-sampled distances to a reference) and [`hull_surface`] (the
//! visual hull's own boundary, the limit those distances are judged against).

mod alpha_sequence;
mod attraction_centre;
mod bisection;
mod error;
mod hull_accuracy;
mod hull_surface;
mod implicit_springs;
mod integrator;
pub mod mesh_export;
pub mod mesh_import;
mod params;
mod reconstruction;
mod reticulum;
mod snapshot;
mod surface_accuracy;
pub mod surface_quantities;

pub use alpha_sequence::AlphaSequence;
pub use attraction_centre::attraction_centre;
pub use bisection::bisect_to_hull;
pub use error::ReconError;
pub use hull_accuracy::{HullAccuracy, MeshRef, hull_accuracy};
pub use hull_surface::{HullSurface, MAX_HULL_CORNERS, hull_surface};
pub use implicit_springs::{ImplicitSprings, SpringIntegration};
pub use integrator::{Integrator, force_limited_time_step, spring_stable_time_step};
pub use params::ReconParams;
pub use reconstruction::{ReconInfo, ReconReport, Reconstruction, StopReason};
pub use reticulum::Reticulum;
pub use snapshot::{Observers, SnapshotCallback, SnapshotSlot};
pub use surface_accuracy::{
    ACCURACY_SAMPLING, SurfaceAccuracy, point_to_mesh_distances, sample_surface, surface_accuracy,
};
