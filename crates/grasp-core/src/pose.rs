//! Rigid poses.

use crate::math::{Isometry3, Translation3, UnitQuaternion};

/// A rigid pose `T_a_b`: the frame `b` expressed in frame `a` (rotation + translation, m).
///
/// Applying it to a point given in `b` returns the point in `a`. Which two frames a
/// particular `Pose` relates is said where it is stored (e.g. a fingertip pose is the
/// `tip` frame in the `base` (palm) frame; a camera pose is the `camera` frame in `world`).
pub type Pose = Isometry3;

/// Builds a pose from URDF-style `xyz` (m) and fixed-axis roll–pitch–yaw (rad):
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)`, as the URDF specification defines `<origin rpy>`.
///
/// ```
/// use grasp_core::{pose_from_xyz_rpy, Point3};
/// let t = pose_from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let p = t * Point3::new(1.0, 0.0, 0.0);
/// assert!((p - Point3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
/// ```
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}
