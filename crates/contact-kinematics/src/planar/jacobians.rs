//! Planar grasp matrix, contact Jacobians and extended-finger Jacobian: eqs. (4.2)–(4.9)
//! with 3 components, `v = [ẋ, ẏ, ω]` in the base (palm) frame.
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

use nalgebra::{Isometry2, Matrix3, Matrix3x2, Matrix3xX, Point2, Vector2, Vector3};

use grasp_core::ContactModel;

use crate::contact_model::planar_passive_variables;
use crate::error::ContactKinematicsError;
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

/// The planar extended-finger Jacobian `J̃_i = [J_i  J_ηi]` (eq. (4.9)): the finger's
/// `3 × n_i` Jacobian (rows `[ẋ, ẏ, ω]` of the fingertip, base frame) followed by the columns
/// of `J_η` the contact model leaves free (ξ then θ for a frictionless point, θ only for a
/// hard or soft finger). It maps `[q̇_i; η̇_i]` to `Gᵀ v_o`.
///
/// The matrix is kept between updates: [`PlanarExtendedFingerJacobian::update`] does not
/// allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarExtendedFingerJacobian {
    model: ContactModel,
    n_joints: usize,
    matrix: Matrix3xX<f64>,
}

impl PlanarExtendedFingerJacobian {
    /// An all-zero `3 × (n_joints + n_c)` Jacobian for a finger of `n_joints` joints with a
    /// `model` contact.
    pub fn new(n_joints: usize, model: ContactModel) -> Self {
        let n_c = planar_passive_variables(&model).len();
        Self {
            model,
            n_joints,
            matrix: Matrix3xX::zeros(n_joints + n_c),
        }
    }

    /// Fills the matrix from the finger Jacobian `j_finger` (3 × n_joints) and the contact
    /// Jacobians. Errors if `j_finger` has the wrong number of columns.
    pub fn update(
        &mut self,
        j_finger: &Matrix3xX<f64>,
        contact: &PlanarContactJacobians,
    ) -> Result<(), ContactKinematicsError> {
        if j_finger.ncols() != self.n_joints {
            return Err(ContactKinematicsError::DimensionMismatch {
                what: "planar finger Jacobian columns",
                expected: self.n_joints,
                found: j_finger.ncols(),
            });
        }
        self.matrix
            .columns_mut(0, self.n_joints)
            .copy_from(j_finger);
        for (k, &var) in planar_passive_variables(&self.model).iter().enumerate() {
            self.matrix
                .set_column(self.n_joints + k, &contact.j_eta.column(var));
        }
        Ok(())
    }

    /// `J̃_i` (3 × (n_i + n_c)).
    pub fn matrix(&self) -> &Matrix3xX<f64> {
        &self.matrix
    }

    /// The number of finger joints n_i (the first columns).
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// The contact model.
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// Indices into η = [ξ, θ] of the passive columns, in column order.
    pub fn passive_variables(&self) -> &'static [usize] {
        planar_passive_variables(&self.model)
    }
}
