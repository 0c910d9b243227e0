//! Trajectories (thesis Sec. 3.5): the planner's intermediate targets become smooth,
//! synchronised fingertip and joint trajectories.
//!
//! targets → [`SpatialFilter`] (zero-phase binomial, endpoints kept, curvature compensated)
//! → [`via_point_indices`] (arc-length decimation) → lifted by δ_f along the normals →
//! [`FingertipPath`] (C² [`PathSpline`] transfer at δ_f, then the perpendicular approach
//! shrinking δ_f to 0) → [`QuinticTimeLaw`] timing, common to all fingers → fingertip IK
//! ([`plan_trajectory`]) with joint-limit and collision checks → [`HandTrajectory`], exported
//! as ROS 2 `JointTrajectory` JSON ([`JointTrajectoryMsg`]) and CSV.
//!
//! ```
//! use grasp_core::{Point3, QuinticTimeLaw, Vector3};
//! use grasp_planner::trajectory::{
//!     FingertipPath, PhaseTiming, SurfaceTarget, TrajectoryParams,
//! };
//!
//! // A planner's walk over a 5 cm sphere (outward normals); the last target is the contact.
//! let c = Point3::new(0.0, 0.0, 0.1);
//! let targets: Vec<SurfaceTarget> = (0..20)
//!     .map(|i| {
//!         let a = 0.05 * i as f64;
//!         let n = Vector3::new(a.cos(), a.sin(), 0.0);
//!         SurfaceTarget::new(c + 0.05 * n, n)
//!     })
//!     .collect();
//! let params = TrajectoryParams::default(); // δ_f = 2 cm
//! let start = targets[0].position + params.delta_f * targets[0].normal;
//! let path = FingertipPath::new(start, &targets, &params)?;
//! let timing = PhaseTiming {
//!     transfer: QuinticTimeLaw::new(1.0)?,
//!     approach: QuinticTimeLaw::new(0.5)?,
//! };
//! // Halfway through the transfer the fingertip floats δ_f above the sphere…
//! let (p, _) = path.sample(0.5, &timing);
//! assert!(((p - c).norm() - 0.07).abs() < 1e-5);
//! // …then it approaches along −normal and stops on the final contact.
//! let (q, v) = path.sample(1.25, &timing);
//! assert!((q - path.contact()).cross(&path.final_normal()).norm() < 1e-15 && v.dot(&path.final_normal()) < 0.0);
//! let (end, v) = path.sample(1.5, &timing);
//! assert!((end - targets[19].position).norm() < 1e-15 && v.norm() == 0.0);
//! # Ok::<(), grasp_planner::PlannerError>(())
//! ```

mod export;
mod fingertip_path;
mod joint_trajectory;
mod params;
mod path_spline;
mod spatial_filter;
mod via_points;
mod visited_targets;

pub use export::{JointTrajectoryMsg, JointTrajectoryPoint, RosDuration, RosHeader, RosTime};
pub use fingertip_path::{FingertipPath, PhaseTiming, SurfaceTarget};
pub use joint_trajectory::{
    FingerTargets, FingertipTrajectory, HandTrajectory, TrajectoryInfo, plan_trajectory,
};
pub use params::TrajectoryParams;
pub use path_spline::PathSpline;
pub use spatial_filter::{SpatialFilter, binomial_weights};
pub use via_points::via_point_indices;
pub use visited_targets::{grasp_trajectory, with_final_contacts};
