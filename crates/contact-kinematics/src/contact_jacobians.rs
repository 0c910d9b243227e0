//! The grasp matrix `G_i`, the contact Jacobians `J_ξ`, `J_θ` and `J_η` of one contact
//! (thesis eqs. (4.2)–(4.9)), in the base (palm) frame, twists `[linear; angular]`.
//!
//! With the object pose `T_o = (R_o, o_o)` in the base frame, the contact point
//! `p_c = o_o + r`, `r = R_o c^o(ξ)`, and the contact frame `R_c = R_o R_c^o(ξ)`:
//!
//! ```text
//! ȯ_c = ȯ_o + ω_o × r + R_o (∂c^o/∂ξ) ξ̇                       (4.2)
//! ω_c = ω_o + R_o C(ξ) ξ̇                                     (4.3), (4.4)
//! v_c = G_iᵀ v_o + J_ξ ξ̇,  G_i = ⎡ I    0 ⎤,  J_ξ = ⎡R_o ∂c^o/∂ξ⎤   (4.5)
//!                               ⎣S(r)  I ⎦         ⎣R_o C(ξ)   ⎦
//! ω_c = J_O q̇ + R_f T(θ) θ̇,  ȯ_c = J_P q̇                      (4.6), (4.7)
//! v_c = J q̇ + J_θ θ̇,  J_θ = [0; R_f T(θ)]  (6 × 3)               (4.8)
//! J q̇ + J_η η̇ = G_iᵀ v_o,  η = [ξ; θ],  J_η = [−J_ξ  J_θ]  (6 × 5)   (4.9)
//! ```
//!
//! Eq. (4.2) is printed as `ȯ_o + S(c^o) ω_o`; with `G_iᵀ` of (4.5) the consistent (and,
//! by finite differences, correct) term is `ω_o × r = −S(r) ω_o` with r in the base frame,
//! which is what `G_iᵀ v_o` gives. `S(·)` is the skew matrix, `S(a) b = a × b`.

use nalgebra::{Matrix6, Matrix6x2, Vector2};

use grasp_core::{Isometry3, Matrix3, Point3, Vector3, Vector6, skew};

use crate::error::{ContactKinematicsError, all_finite};
use crate::euler::{
    DEFAULT_EULER_SINGULARITY_TOLERANCE, check_euler_regular, euler_rate_matrix, xyz_euler_rotation,
};
use crate::gauss_frame::GaussFrame;

/// `J_θ` block type (6 × 3).
pub type Matrix6x3 = nalgebra::Matrix6x3<f64>;
/// `J_η` block type (6 × 5).
pub type Matrix6x5 = nalgebra::SMatrix<f64, 6, 5>;

/// The contact Jacobians of one contact at one instant, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactJacobians {
    /// Contact point `p_c = o_o + R_o c^o(ξ)` (base frame, m).
    pub contact_point: Point3,
    /// `r = R_o c^o(ξ)`: object origin → contact point (base frame, m).
    pub offset: Vector3,
    /// Contact frame orientation `R_c = R_o R_c^o(ξ)` (base frame).
    pub contact_rotation: Matrix3,
    /// `G_i = [[I, 0], [S(r), I]]` (6 × 6, always invertible): maps a contact wrench at p_c
    /// to the object wrench about o_o; `G_iᵀ v_o` is the twist of the object's material
    /// point at the contact.
    pub grasp_matrix: Matrix6<f64>,
    /// `J_ξ = [R_o ∂c^o/∂ξ; R_o C(ξ)]` (6 × 2).
    pub j_xi: Matrix6x2<f64>,
    /// `T(θ)` of eq. (4.6) (fingertip frame).
    pub euler_rate: Matrix3,
    /// `J_θ = [0; R_f T(θ)]` (6 × 3).
    pub j_theta: Matrix6x3,
    /// `J_η = [−J_ξ  J_θ]` (6 × 5), columns in the order of η = [ξ₁, ξ₂, θ₁, θ₂, θ₃].
    pub j_eta: Matrix6x5,
}

impl ContactJacobians {
    /// The Jacobians of a contact at the Gauss frame `frame` (from [`GaussFrame::new`]) on an
    /// object at `object_pose` (the object frame in the base frame), touched by a fingertip
    /// whose frame has orientation `tip_rotation` (base frame) with ball-joint angles
    /// `theta`.
    ///
    /// Errors on non-finite input and at the Euler singularity `|cos θ₂| <` 1e-6.
    pub fn new(
        object_pose: &Isometry3,
        frame: &GaussFrame,
        tip_rotation: &Matrix3,
        theta: &Vector3,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("theta", theta.iter())?;
        all_finite("tip rotation", tip_rotation.iter())?;
        all_finite("object position", object_pose.translation.vector.iter())?;
        check_euler_regular(theta, DEFAULT_EULER_SINGULARITY_TOLERANCE)?;
        let r_o = object_pose.rotation.to_rotation_matrix().into_inner();
        let offset = r_o * frame.point.coords;
        let contact_point = Point3::from(object_pose.translation.vector + offset);
        let grasp_matrix = grasp_matrix(&offset);
        let mut j_xi = Matrix6x2::zeros();
        j_xi.fixed_view_mut::<3, 2>(0, 0)
            .copy_from(&(r_o * frame.dc));
        j_xi.fixed_view_mut::<3, 2>(3, 0)
            .copy_from(&(r_o * frame.curvature));
        let euler_rate = euler_rate_matrix(theta);
        let mut j_theta = Matrix6x3::zeros();
        j_theta
            .fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(tip_rotation * euler_rate));
        let mut j_eta = Matrix6x5::zeros();
        j_eta.fixed_view_mut::<6, 2>(0, 0).copy_from(&(-j_xi));
        j_eta.fixed_view_mut::<6, 3>(0, 2).copy_from(&j_theta);
        Ok(Self {
            contact_point,
            offset,
            contact_rotation: r_o * frame.rotation,
            grasp_matrix,
            j_xi,
            euler_rate,
            j_theta,
            j_eta,
        })
    }

    /// `G_iᵀ v_o`: the twist (base frame, `[linear; angular]`) of the object's material point
    /// at the contact for the object twist `v_o = [ȯ_o; ω_o]`.
    pub fn object_contact_twist(&self, object_twist: &Vector6) -> Vector6 {
        self.grasp_matrix.transpose() * object_twist
    }

    /// The rate of the contact variables `J_η η̇` for `η̇ = [ξ̇; θ̇]`.
    pub fn passive_twist(&self, xi_dot: &Vector2<f64>, theta_dot: &Vector3) -> Vector6 {
        self.j_theta * theta_dot - self.j_xi * xi_dot
    }
}

/// `G(r) = [[I, 0], [S(r), I]]` (6 × 6) for the offset r (base frame) from the object
/// origin to the contact point (eq. (4.5)).
pub fn grasp_matrix(offset: &Vector3) -> Matrix6<f64> {
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(offset));
    g
}

/// The contact frame orientation seen from the finger side: `R_f R_x(θ₁) R_y(θ₂) R_z(θ₃)`
/// (base frame).
pub fn finger_side_contact_rotation(tip_rotation: &Matrix3, theta: &Vector3) -> Matrix3 {
    tip_rotation * xyz_euler_rotation(theta)
}
