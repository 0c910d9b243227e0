//! Planar grasp matrix and contact Jacobians: eqs. (4.2)–(4.9) with 3 components (the
//! planar extended-finger Jacobian is `crate::PlanarExtendedFingerJacobian`), `v = [ẋ, ẏ, ω]` in the base (palm) frame.
//!
//! With the object pose `(R_o, o_o)` in the base frame, the contact point `p_c = o_o + r`,
//! `r = R_o c^o(ξ)`, and the contact frame angle `φ_c = φ_o + α(ξ)`:
//!
//! ```text
//! v_c = Gᵀ v_o + J_ξ ξ̇,   Gᵀ = ⎡1 0 −r_y⎤,   J_ξ = ⎡R_o dc^o/dξ⎤        (4.2)–(4.5)
//!                             ⎢0 1  r_x⎥          ⎣   α'(ξ)   ⎦
//!                             ⎣0 0   1 ⎦
//! v_c = J q̇ + J_θ θ̇,     J_θ = [0, 0, 1]ᵀ   (φ_c = φ_f + θ)               (4.6)–(4.8)
//! J q̇ + J_η η̇ = Gᵀ v_o,  η = [ξ, θ],  J_η = [−J_ξ  J_θ]  (3 × 2)          (4.9)
//! ```

use nalgebra::{Isometry2, Matrix3, Matrix3x2, Point2, Vector2, Vector3};

use crate::planar::curve::PlanarContactFrame;

/// The planar contact Jacobians of one contact at one instant, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarContactJacobians {
    /// Contact point `p_c = o_o + R_o c^o(ξ)` (base frame, m).
    pub contact_point: Point2<f64>,
    /// `r = R_o c^o(ξ)`: object origin → contact point (base frame, m).
    pub offset: Vector2<f64>,
    /// Contact frame angle `φ_c = φ_o + α(ξ)` in the base frame (rad).
    pub contact_angle: f64,
    /// The planar grasp matrix `G = [[1, 0, 0], [0, 1, 0], [−r_y, r_x, 1]]` (maps a contact
    /// force `[f_x, f_y, τ]` at p_c to the object wrench about o_o); `Gᵀ v_o` is the
    /// velocity of the object's material point at p_c. Always invertible.
    pub grasp_matrix: Matrix3<f64>,
    /// `J_ξ = [R_o dc^o/dξ; α'(ξ)]` (3 × 1).
    pub j_xi: Vector3<f64>,
    /// `J_θ = [0, 0, 1]ᵀ` (3 × 1).
    pub j_theta: Vector3<f64>,
    /// `J_η = [−J_ξ  J_θ]` (3 × 2), columns in the order of η = [ξ, θ].
    pub j_eta: Matrix3x2<f64>,
}

impl PlanarContactJacobians {
    /// The Jacobians for an object at `object_pose` (the object frame in the base frame)
    /// touched at the contact frame `frame` (from [`PlanarContactFrame::new`]).
    pub fn new(object_pose: &Isometry2<f64>, frame: &PlanarContactFrame) -> Self {
        let rot = object_pose.rotation;
        let offset = rot * frame.point.coords;
        let contact_point = Point2::from(object_pose.translation.vector + offset);
        let grasp_matrix = planar_grasp_matrix(&offset);
        let dc = rot * frame.tangent;
        let j_xi = Vector3::new(dc.x, dc.y, frame.curvature);
        let j_theta = Vector3::new(0.0, 0.0, 1.0);
        let mut j_eta = Matrix3x2::zeros();
        j_eta.set_column(0, &(-j_xi));
        j_eta.set_column(1, &j_theta);
        Self {
            contact_point,
            offset,
            contact_angle: rot.angle() + frame.angle,
            grasp_matrix,
            j_xi,
            j_theta,
            j_eta,
        }
    }

    /// `Gᵀ v_o`: the velocity `[ẋ, ẏ, ω]` (base frame) of the object's material point at
    /// the contact for the object twist `v_o = [ȯ_o; ω_o]`.
    pub fn object_contact_velocity(&self, object_twist: &Vector3<f64>) -> Vector3<f64> {
        self.grasp_matrix.transpose() * object_twist
    }
}

/// The planar grasp matrix `G(r) = [[1, 0, 0], [0, 1, 0], [−r_y, r_x, 1]]` for the offset
/// `r` (base frame) from the object origin to the contact point.
pub fn planar_grasp_matrix(offset: &Vector2<f64>) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -offset.y, offset.x, 1.0)
}
