//! The object pose error `e_o` of eqs. (4.10), (4.12): position and orientation.
//!
//! Orientation error: the vector part of the unit quaternion `Q_d ⊗ Q⁻¹` (scalar part made
//! non-negative), i.e. `ε_e = η ε_d − η_d ε − ε_d × ε` with `Q = (η, ε)` (Siciliano et al.),
//! expressed in the frame the poses are given in (`base`). Sign: `e = desired − actual`,
//! so the law `ω = ω_d + K e_O` drives it to zero; for small errors `e_O ≈ ½ φ u`, half the
//! rotation vector that takes the actual frame onto the desired one.

use grasp_core::{Isometry3, Vector6};

/// `e_o = [p_d − p; vec(Q_d Q⁻¹)]` (m, dimensionless), `[linear; angular]`.
///
/// ```
/// use grasp_core::{Isometry3, Vector3};
/// let d = Isometry3::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.2));
/// let a = Isometry3::identity();
/// let e = clik::pose_error(&d, &a);
/// assert!((e[0] - 1.0).abs() < 1e-15);
/// assert!((e[5] - (0.1f64).sin()).abs() < 1e-15); // sin(φ/2) about +z
/// ```
pub fn pose_error(desired: &Isometry3, actual: &Isometry3) -> Vector6 {
    let dp = desired.translation.vector - actual.translation.vector;
    let qe = desired.rotation * actual.rotation.inverse();
    let q = qe.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    Vector6::new(dp.x, dp.y, dp.z, s * q.i, s * q.j, s * q.k)
}

/// Planar pose error `[x_d − x, y_d − y, wrap(φ_d − φ)]` (m, m, rad), `wrap` into (−π, π].
///
/// ```
/// let e = clik::planar_pose_error(&[0.0, 0.0, 3.1], &[0.0, 0.0, -3.1]);
/// assert!((e[2] - (6.2 - 2.0 * std::f64::consts::PI)).abs() < 1e-12);
/// ```
pub fn planar_pose_error(desired: &[f64; 3], actual: &[f64; 3]) -> [f64; 3] {
    [
        desired[0] - actual[0],
        desired[1] - actual[1],
        wrap_angle(desired[2] - actual[2]),
    ]
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut r = a.rem_euclid(TAU);
    if r > PI {
        r -= TAU;
    }
    r
}
