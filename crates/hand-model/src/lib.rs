//! # hand-model
//!
//! Multi-fingered hands loaded from URDF (urdf-rs): the kinematic tree, fingers as serial
//! chains from the palm to fingertip links, forward kinematics of every link, geometric
//! fingertip Jacobians (thesis eq. (4.1), `v_f = J(q) q̇`, 6 × n, `base` frame, linear rows
//! then angular rows), `<mimic>` couplings with full and actuated-reduced Jacobians,
//! singularity measures, normalised joint-limit distances, allocation-free fingertip
//! position IK, and collision shapes (parry) with finger–finger, finger–palm and
//! finger–obstacle distances — everything the grasp planner's kinematic barriers
//! (thesis Sec. 3.4.2) and the CLIK (Ch. 4) need from a hand.
//!
//! All poses are in the `base` frame (the palm link), in metres and radians.
//!
//! ```
//! use hand_model::{singularity_measures, FingertipKinematics, Hand, HandOptions};
//!
//! // The bundled DEXMART-like hand: five fingers, 20 revolute joints.
//! let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default())?;
//! assert_eq!(hand.fingers().len(), 5);
//! assert_eq!(hand.dof(), 20);
//!
//! let q = hand.mid_configuration();
//! let mut kin = FingertipKinematics::new(&hand);
//! hand.fingertip_kinematics(&q, &mut kin)?;
//! let index = hand.finger_index("index").unwrap();
//! let p = kin.tip_position(index);
//! assert!(p.y > 0.05, "the index fingertip is beyond the palm: {p}");
//! assert!(singularity_measures(kin.jacobian(index)).min_singular_value > 1e-3);
//! # Ok::<(), hand_model::HandError>(())
//! ```

pub mod collision_geometry;
mod collision_queries;
mod error;
pub mod finger;
mod fingertip_ik;
mod fingertip_kinematics;
mod hand;
mod joint;
mod joint_limits;
mod link;
pub mod mesh_resolver;
pub mod parry_bridge;
mod singularity;
mod swept_sphere_bound;
mod urdf_loader;
mod urdf_structure;

pub use collision_geometry::{CollisionShape, LoadWarning, ShapeSource};
pub use collision_queries::PlacedShapes;
pub use error::HandError;
pub use finger::Finger;
pub use fingertip_ik::{IkGiveUp, IkInfo, IkParams, IkWorkspace};
pub use fingertip_kinematics::FingertipKinematics;
pub use hand::Hand;
pub use joint::{Joint, JointKind, JointLimits, Mimic};
pub use joint_limits::normalized_limit_distance;
pub use link::Link;
pub use singularity::{SingularityMeasures, singularity_measures};
pub use swept_sphere_bound::{SweptSphereBound, segment_distance};
pub use urdf_loader::{HandOptions, MAX_MIMIC_COEFFICIENT};
pub use urdf_structure::{MAX_URDF_BYTES, MAX_URDF_DEPTH};

/// The bundled DEXMART-like hand (`crates/hand-model/hands/dexmart_like.urdf`): five fingers of one
/// abduction and three flexion joints each, primitive collision shapes, a `palm_camera`
/// frame. See `crates/hand-model/hands/README.md` for its geometry.
pub const DEXMART_LIKE_URDF: &str = include_str!("../hands/dexmart_like.urdf");

/// The bundled DEXMART-like hand with each finger's distal (DIP) joint following its PIP
/// joint through `<mimic>` (`crates/hand-model/hands/dexmart_like_coupled.urdf`).
pub const DEXMART_LIKE_COUPLED_URDF: &str = include_str!("../hands/dexmart_like_coupled.urdf");
