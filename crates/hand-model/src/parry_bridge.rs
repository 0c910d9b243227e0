//! The boundary between nalgebra (used everywhere in floatgrasp) and parry's glam types, for
//! the crates that query parry shapes (hand-model's collision geometry, the planner's reach
//! and idle-finger checks).
//!
//! parry 0.2x/0.3x moved from nalgebra to glam (`glamx`). floatgrasp keeps nalgebra for all
//! its geometry and depends on the current `parry3d-f64` (f64, glam-based); the
//! conversions live here so the choice is made once (docs/conventions.md, Conventions).
//! Crates below hand-model that call parry once (preshape's convex hull, recon's
//! point-to-mesh distances) convert points at their call site.

use grasp_core::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
pub use parry3d_f64 as parry;
use parry3d_f64::math::{Pose as ParryPose, Rotation as ParryRotation, Vector as ParryVector};

/// nalgebra vector → parry vector.
pub fn to_parry_vector(v: &Vector3) -> ParryVector {
    ParryVector::new(v.x, v.y, v.z)
}

/// nalgebra point → parry vector (parry uses vectors for points).
pub fn to_parry_point(p: &Point3) -> ParryVector {
    ParryVector::new(p.x, p.y, p.z)
}

/// parry vector → nalgebra vector.
pub fn from_parry_vector(v: ParryVector) -> Vector3 {
    Vector3::new(v.x, v.y, v.z)
}

/// parry vector → nalgebra point.
pub fn from_parry_point(v: ParryVector) -> Point3 {
    Point3::new(v.x, v.y, v.z)
}

/// nalgebra isometry → parry pose (same frames, same meaning).
pub fn to_parry_pose(iso: &Isometry3) -> ParryPose {
    let q = iso.rotation.quaternion();
    ParryPose::from_parts(
        to_parry_vector(&iso.translation.vector),
        ParryRotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// parry pose → nalgebra isometry.
pub fn from_parry_pose(pose: &ParryPose) -> Isometry3 {
    let r = pose.rotation;
    Isometry3::from_parts(
        Translation3::from(from_parry_vector(pose.translation)),
        UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::pose_from_xyz_rpy;

    #[test]
    fn pose_round_trip_and_action_agree() {
        let iso = pose_from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -1.1, 2.5]);
        let pp = to_parry_pose(&iso);
        let back = from_parry_pose(&pp);
        assert!((back.to_homogeneous() - iso.to_homogeneous()).norm() < 1e-14);
        let p = Point3::new(0.3, 0.7, -0.9);
        let a = iso * p;
        let b = from_parry_point(pp * to_parry_point(&p));
        assert!((a - b).norm() < 1e-14);
    }
}
