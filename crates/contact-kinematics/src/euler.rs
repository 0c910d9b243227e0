//! XYZ Euler angles of the ball-and-socket contact joint (thesis eq. (4.6)).
//!
//! The contact frame Σ_c seen from the fingertip frame Σ_f is
//! `R_c^f(θ) = R_x(θ₁) R_y(θ₂) R_z(θ₃)` (rotations about the *current* axes, so θ₃ twists
//! about the contact normal Z_c). Its angular velocity relative to Σ_f, expressed in Σ_f, is
//! `ω_{f,c}^f = T(θ) θ̇` with
//!
//! ```text
//!        ⎡ 1    0       sin θ₂      ⎤
//! T(θ) = ⎢ 0  cos θ₁  −sin θ₁ cos θ₂ ⎥
//!        ⎣ 0  sin θ₁   cos θ₁ cos θ₂ ⎦
//! ```
//!
//! singular at θ₂ = ±π/2 (`det T = cos θ₂`).

use grasp_core::{Matrix3, Vector3};

use crate::error::ContactKinematicsError;

/// Default tolerance on `|cos θ₂|` below which the XYZ Euler angles are treated as singular.
pub const DEFAULT_EULER_SINGULARITY_TOLERANCE: f64 = 1e-6;

/// The rotation `R_x(θ₁) R_y(θ₂) R_z(θ₃)` (of the contact frame in the fingertip frame).
pub fn xyz_euler_rotation(theta: &Vector3) -> Matrix3 {
    let (s1, c1) = theta[0].sin_cos();
    let (s2, c2) = theta[1].sin_cos();
    let (s3, c3) = theta[2].sin_cos();
    Matrix3::new(
        c2 * c3,
        -c2 * s3,
        s2,
        c1 * s3 + s1 * s2 * c3,
        c1 * c3 - s1 * s2 * s3,
        -s1 * c2,
        s1 * s3 - c1 * s2 * c3,
        s1 * c3 + c1 * s2 * s3,
        c1 * c2,
    )
}

/// `T(θ)` of eq. (4.6): `ω_{f,c}^f = T(θ) θ̇` for `R_x(θ₁) R_y(θ₂) R_z(θ₃)`; expressed in
/// the fingertip frame.
pub fn euler_rate_matrix(theta: &Vector3) -> Matrix3 {
    let (s1, c1) = theta[0].sin_cos();
    let (s2, c2) = theta[1].sin_cos();
    Matrix3::new(1.0, 0.0, s2, 0.0, c1, -s1 * c2, 0.0, s1, c1 * c2)
}

/// Checks that θ is away from the singularity θ₂ = ±π/2: `|cos θ₂| ≥ tolerance`.
pub fn check_euler_regular(theta: &Vector3, tolerance: f64) -> Result<(), ContactKinematicsError> {
    let c2 = theta[1].cos().abs();
    if c2 >= tolerance {
        Ok(())
    } else {
        Err(ContactKinematicsError::EulerSingular {
            cos_theta2: c2,
            tolerance,
        })
    }
}

/// The XYZ Euler angles of a rotation matrix `r = R_x(θ₁) R_y(θ₂) R_z(θ₃)`, on the branch
/// θ₂ ∈ [−π/2, π/2]; θ₁ and θ₃ are shifted by multiples of 2π to lie within π of
/// `reference` (pass the previous value to keep a continuous history).
///
/// Errors with [`ContactKinematicsError::EulerSingular`] when `cos θ₂ < tolerance`.
pub fn xyz_euler_angles(
    r: &Matrix3,
    reference: &Vector3,
    tolerance: f64,
) -> Result<Vector3, ContactKinematicsError> {
    let c2 = r[(0, 0)].hypot(r[(0, 1)]);
    if c2.is_nan() || c2 < tolerance {
        return Err(ContactKinematicsError::EulerSingular {
            cos_theta2: c2,
            tolerance,
        });
    }
    let theta2 = r[(0, 2)].atan2(c2);
    let theta1 = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let theta3 = (-r[(0, 1)]).atan2(r[(0, 0)]);
    Ok(Vector3::new(
        unwrap_near(theta1, reference[0]),
        theta2,
        unwrap_near(theta3, reference[2]),
    ))
}

/// The rotation vector (axis × angle, angle in [0, π]) of a rotation matrix: the inverse of
/// `exp(S(v))`. Accurate near the identity (through the quaternion's vector part and
/// `atan2`, not `acos` of the trace), where closure residuals live.
pub fn rotation_vector(r: &Matrix3) -> Vector3 {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*r),
    );
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s < 1e-300 {
        return v * 2.0;
    }
    v * (2.0 * s.atan2(w) / s)
}

/// `angle + 2πk` for the integer k that brings it within π of `reference`.
pub fn unwrap_near(angle: f64, reference: f64) -> f64 {
    if !reference.is_finite() {
        return angle;
    }
    let tau = std::f64::consts::TAU;
    angle + tau * ((reference - angle) / tau).round()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_the_product_of_axis_rotations() {
        let th = Vector3::new(0.3, -0.7, 1.9);
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), th[0])
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), th[1])
            * nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), th[2]);
        assert!((r.matrix() - xyz_euler_rotation(&th)).norm() < 1e-14);
        let back = xyz_euler_angles(r.matrix(), &Vector3::zeros(), 1e-9).unwrap();
        assert!((back - th).norm() < 1e-13);
    }

    #[test]
    fn rotation_vector_inverts_the_exponential() {
        for v in [
            Vector3::new(1e-9, -2e-9, 3e-9),
            Vector3::new(0.3, -1.2, 0.5),
            Vector3::new(0.0, 0.0, 3.1),
        ] {
            let r = nalgebra::Rotation3::from_scaled_axis(v);
            let back = rotation_vector(r.matrix());
            assert!(
                (back - v).norm() < 1e-12 * (1.0 + v.norm()),
                "{back} vs {v}"
            );
        }
    }

    #[test]
    fn unwrap_keeps_history_continuous() {
        let a = unwrap_near(-3.1, 3.1);
        assert!((a - (-3.1 + std::f64::consts::TAU)).abs() < 1e-15);
        assert_eq!(unwrap_near(0.5, 0.4), 0.5);
    }
}
