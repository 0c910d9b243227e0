//! The extended-finger Jacobian `J̃_i = [J_i  J_ηi]` (thesis eq. (4.9)): the finger's active
//! joints q_i followed by the contact variables its contact model leaves free as passive
//! joints.

use nalgebra::Matrix6xX;

use grasp_core::ContactModel;

use crate::contact_jacobians::ContactJacobians;
use crate::contact_model::passive_variables;
use crate::error::ContactKinematicsError;

/// `J̃_i = [J_i  J_ηi]` (6 × (n_i + n_c), base frame, rows `[linear; angular]`): the finger
/// Jacobian `J_i` (eq. (4.1), 6 × n_i, e.g. from `hand-model`) followed by the columns of
/// `J_η` the contact model selects (point without friction: ξ₁, ξ₂, θ₁, θ₂, θ₃; hard
/// finger: θ₁, θ₂, θ₃; soft finger: θ₁, θ₂). It maps `[q̇_i; η̇_i]` to `G_iᵀ v_o`.
///
/// The matrix is kept between updates: [`ExtendedFingerJacobian::update`] does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedFingerJacobian {
    model: ContactModel,
    n_joints: usize,
    matrix: Matrix6xX<f64>,
}

impl ExtendedFingerJacobian {
    /// An all-zero `6 × (n_joints + n_c)` Jacobian for a finger of `n_joints` joints with a
    /// `model` contact.
    pub fn new(n_joints: usize, model: ContactModel) -> Self {
        let n_c = passive_variables(&model).len();
        Self {
            model,
            n_joints,
            matrix: Matrix6xX::zeros(n_joints + n_c),
        }
    }

    /// Fills the matrix from the finger Jacobian `j_finger` (6 × n_joints) and the contact
    /// Jacobians. Errors if `j_finger` has the wrong number of columns.
    pub fn update(
        &mut self,
        j_finger: &Matrix6xX<f64>,
        contact: &ContactJacobians,
    ) -> Result<(), ContactKinematicsError> {
        if j_finger.ncols() != self.n_joints {
            return Err(ContactKinematicsError::DimensionMismatch {
                what: "finger Jacobian columns",
                expected: self.n_joints,
                found: j_finger.ncols(),
            });
        }
        self.matrix
            .columns_mut(0, self.n_joints)
            .copy_from(j_finger);
        for (k, &var) in passive_variables(&self.model).iter().enumerate() {
            self.matrix
                .set_column(self.n_joints + k, &contact.j_eta.column(var));
        }
        Ok(())
    }

    /// `J̃_i` (6 × (n_i + n_c)).
    pub fn matrix(&self) -> &Matrix6xX<f64> {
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

    /// Indices into η = [ξ₁, ξ₂, θ₁, θ₂, θ₃] of the passive columns, in column order.
    pub fn passive_variables(&self) -> &'static [usize] {
        passive_variables(&self.model)
    }
}
