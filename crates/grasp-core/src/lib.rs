//! # grasp-core
//!
//! The shared vocabulary of floatgrasp, below every other crate: math aliases (all `f64`),
//! [`Pose`], [`Twist`], [`Wrench`], [`Contact`] and [`ContactModel`], the pinhole
//! [`Camera`], the preshaped [`Ellipsoid`], the [`VisualHull`] oracle, the reticulum's
//! [`SurfaceGrid`] with its local [`MongePatch`], and the [`GraspQualityIndex`] trait that
//! lets a user swap the planner's quality index (thesis Sec. 3.4: "any index that works on a
//! discretised surface can replace the proposed one").
//!
//! Conventions (docs/conventions.md, Conventions): SI units; frames are named in every doc comment (`base` =
//! hand palm, `object`, `camera`, `world`); twists and wrenches are `[linear; angular]`;
//! surface normals point **out of** the object and a finger pushes along **−normal**.
//!
//! ```
//! use grasp_core::{Contact, ContactModel, Point3, Vector3, Wrench};
//!
//! // A hard-finger contact on the +x face of a unit cube, normal pointing out.
//! let c = Contact::new(
//!     Point3::new(0.5, 0.0, 0.0),
//!     Vector3::new(1.0, 0.0, 0.0),
//!     ContactModel::HardFinger { friction: 0.5 },
//! )
//! .unwrap();
//! // Pushing along -normal with 2 N gives a pure force on the object (no torque about 0).
//! let w = Wrench::from_force_at(c.push_direction().into_inner() * 2.0, &c.position, &Point3::origin());
//! assert_eq!(w.force, Vector3::new(-2.0, 0.0, 0.0));
//! assert_eq!(w.torque, Vector3::zeros());
//! ```

mod camera;
mod contact;
mod ellipsoid;
mod error;
mod math;
mod monge_patch;
mod pose;
mod quality_index;
mod surface_grid;
mod time_law;
mod twist;
mod visual_hull;
mod wrench;

pub use camera::Camera;
pub use contact::{Contact, ContactModel};
pub use ellipsoid::Ellipsoid;
pub use error::CoreError;
pub use math::{
    Isometry3, Matrix3, Point3, Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
    Vector6, skew,
};
pub use monge_patch::MongePatch;
pub use pose::{Pose, pose_from_xyz_rpy};
pub use quality_index::{GraspQualityIndex, GraspQuery};
pub use surface_grid::SurfaceGrid;
pub use time_law::{QUINTIC_PEAK_VELOCITY, QuinticTimeLaw};
pub use twist::Twist;
pub use visual_hull::{TableClippedHull, VisualHull};
pub use wrench::Wrench;
