//! # contact-kinematics
//!
//! Thesis Ch. 4, Sec. 4.2–4.3, eqs. (4.2)–(4.9): the contact variables of a grasp as the
//! passive joints of "extended fingers".
//!
//! - [`SurfaceChart`]s `c^o(ξ)` ([`SphereChart`], [`EllipsoidChart`], [`CylinderChart`],
//!   [`PlaneChart`] / box faces, and a [`QuadricPatch`] fitted to a reconstructed
//!   [`grasp_core::SurfaceGrid`]), their [`GaussFrame`] `R_c^o` and the matrix `C(ξ)` of
//!   eq. (4.4);
//! - [`ContactJacobians`]: the grasp matrix `G_i` (eq. (4.5)), `J_ξ`, the XYZ-Euler `T(θ)`
//!   (eq. (4.6)), `J_θ` (eq. (4.8)) and `J_η = [−J_ξ  J_θ]` (eq. (4.9));
//! - the [`ExtendedFingerJacobian`] `J̃_i = [J_i  J_ηi]`, its passive columns chosen by the
//!   contact model ([`passive_variables`]);
//! - grasp classification ([`classify_grasp`]: redundant, indeterminate, null-space
//!   dimensions) and the closure ([`contact_closure`], [`closure_residual`]);
//! - a planar specialisation with 3 components ([`PlanarLine`], [`PlanarCircle`],
//!   [`PlanarContactJacobians`], [`PlanarExtendedFingerJacobian`], [`planar_closure`],
//!   [`classify_planar_grasp`]).
//!
//! Frames and conventions: velocities and Jacobians are in the **base** (hand palm) frame,
//! twists `[linear; angular]`; charts are in the **object** frame; the object pose
//! `T_o = (R_o, o_o)` is the object frame in the base frame; normals point out of the
//! object; lengths in metres, angles in radians.
//!
//! ```
//! use contact_kinematics::{
//!     ContactJacobians, ExtendedFingerJacobian, GaussFrame, PlanarContactFrame,
//!     PlanarContactJacobians, PlanarExtendedFingerJacobian, PlanarLine, SphereChart,
//! };
//! use grasp_core::{ContactModel, Isometry3, Matrix3, Point3, Vector3, Vector6};
//! use contact_kinematics::nalgebra::{Isometry2, Matrix3xX, Matrix6xX, Point2, Vector2};
//!
//! // 3-D: a hard finger on the equator of a 5 cm sphere centred 0.3 m in front of the palm.
//! let sphere = SphereChart::new(Point3::origin(), 0.05)?;
//! let frame = GaussFrame::new(&sphere, &Vector2::new(0.0, 0.0))?; // (longitude, latitude)
//! assert!((frame.normal() - Vector3::x()).norm() < 1e-12);
//! let object = Isometry3::translation(0.3, 0.0, 0.0);
//! let contact = ContactJacobians::new(&object, &frame, &Matrix3::identity(), &Vector3::zeros())?;
//! // A pure spin of the object about its centre moves the material contact point by ω × r.
//! let spin = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
//! let v_c = contact.object_contact_twist(&spin);
//! assert!((v_c.fixed_rows::<3>(0) - Vector3::new(0.0, 0.05, 0.0)).norm() < 1e-15);
//! // The extended finger of a 3-joint finger with a hard-finger contact: 3 + 3 columns.
//! let mut jt = ExtendedFingerJacobian::new(3, ContactModel::HardFinger { friction: 0.5 });
//! jt.update(&Matrix6xX::zeros(3), &contact)?;
//! assert_eq!(jt.matrix().ncols(), 6);
//!
//! // Planar: a frictionless point on the top side (y = 0.05) of a bar, 2 passive variables.
//! let top = PlanarLine::new(Point2::new(0.0, 0.05), Vector2::x(), Vector2::y())?;
//! let pframe = PlanarContactFrame::new(&top, 0.2)?;
//! let pc = PlanarContactJacobians::new(&Isometry2::identity(), &pframe);
//! assert_eq!(pc.contact_point, Point2::new(0.2, 0.05));
//! let mut pj = PlanarExtendedFingerJacobian::new(7, ContactModel::Frictionless);
//! pj.update(&Matrix3xX::zeros(7), &pc)?;
//! assert_eq!(pj.matrix().ncols(), 9);
//! # Ok::<(), contact_kinematics::ContactKinematicsError>(())
//! ```

/// The `nalgebra` this crate's API is written in (2-D poses, ξ, dynamic Jacobians).
pub use nalgebra;

mod chart;
mod charts;
mod classification;
mod closure;
mod closure_params;
mod contact_jacobians;
mod contact_model;
mod error;
mod euler;
mod extended_finger;
mod foot_point_line_search;
mod gauss_frame;
mod planar;

pub use chart::{ChartDerivatives, SurfaceChart};
pub use charts::cylinder::CylinderChart;
pub use charts::ellipsoid::EllipsoidChart;
pub use charts::plane::{BoxFace, PlaneChart};
pub use charts::quadric_patch::{QuadricPatch, QuadricPatchParams};
pub use charts::sphere::SphereChart;
pub use classification::{
    ClassificationParams, GraspClassification, GraspFinger, PlanarGraspFinger, classify_grasp,
    classify_planar_grasp,
};
pub use closure::{ContactVariables, closure_residual, contact_closure};
pub use closure_params::{ClosureInfo, ClosureParams};
pub use contact_jacobians::{
    ContactJacobians, Matrix6x3, Matrix6x5, finger_side_contact_rotation, grasp_matrix,
};
pub use contact_model::{passive_variables, planar_passive_variables};
pub use error::ContactKinematicsError;
pub use euler::{
    DEFAULT_EULER_SINGULARITY_TOLERANCE, check_euler_regular, euler_rate_matrix, rotation_vector,
    unwrap_near, xyz_euler_angles, xyz_euler_rotation,
};
pub use extended_finger::{
    ContactSpace, ExtendedFingerJacobian, ExtendedJacobian, Planar, PlanarExtendedFingerJacobian,
    Spatial,
};
pub use gauss_frame::GaussFrame;
pub use planar::closure::{PlanarContactVariables, planar_closure, planar_closure_residual};
pub use planar::curve::{
    CurveDerivatives, PlanarCircle, PlanarContactFrame, PlanarCurve, PlanarLine,
};
pub use planar::jacobians::{PlanarContactJacobians, planar_grasp_matrix};
