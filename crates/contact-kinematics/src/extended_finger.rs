//! The extended-finger Jacobian `J̃_i = [J_i  J_ηi]` (thesis eq. (4.9)): the finger's active
//! joints q_i followed by the contact variables its contact model leaves free as passive
//! joints — one type over the two contact spaces, 3-D ([`ExtendedFingerJacobian`], 6 rows)
//! and the plane ([`PlanarExtendedFingerJacobian`], 3 rows).

use std::marker::PhantomData;

use nalgebra::{DefaultAllocator, DimName, Dyn, Matrix3x2, OMatrix, U3, U6, allocator::Allocator};

use grasp_core::ContactModel;

use crate::contact_jacobians::{ContactJacobians, Matrix6x5};
use crate::contact_model::{passive_variables, planar_passive_variables};
use crate::error::ContactKinematicsError;
use crate::planar::jacobians::PlanarContactJacobians;

/// The space a grasp's contacts live in: its twist rows, its contact Jacobians and which
/// contact variables each contact model leaves free.
pub trait ContactSpace: std::fmt::Debug + Clone + PartialEq {
    /// Rows of a twist or wrench: 6 in 3-D (`[linear; angular]`), 3 in the plane
    /// (`[ẋ, ẏ, ω]`).
    type Rows: DimName;
    /// Columns of the contact Jacobian `J_η`: all contact variables η.
    type Variables: DimName;
    /// The contact Jacobians of one contact.
    type ContactJacobians;
    /// How a dimension error names the finger Jacobian.
    const FINGER_JACOBIAN: &'static str;
    /// Indices into η of the variables `model` leaves free, in column order.
    fn passive_variables(model: &ContactModel) -> &'static [usize];
    /// `J_η` of `contact`.
    fn j_eta(contact: &Self::ContactJacobians) -> &OMatrix<f64, Self::Rows, Self::Variables>
    where
        DefaultAllocator: Allocator<Self::Rows, Self::Variables>;
}

/// 3-D contacts (eqs. (4.2)–(4.9)): η = [ξ₁, ξ₂, θ₁, θ₂, θ₃], twists `[linear; angular]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spatial;

/// Planar contacts: η = [ξ, θ], twists `[ẋ, ẏ, ω]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Planar;

impl ContactSpace for Spatial {
    type Rows = U6;
    type Variables = nalgebra::U5;
    type ContactJacobians = ContactJacobians;
    const FINGER_JACOBIAN: &'static str = "finger Jacobian columns";
    fn passive_variables(model: &ContactModel) -> &'static [usize] {
        passive_variables(model)
    }
    fn j_eta(contact: &ContactJacobians) -> &Matrix6x5 {
        &contact.j_eta
    }
}

impl ContactSpace for Planar {
    type Rows = U3;
    type Variables = nalgebra::U2;
    type ContactJacobians = PlanarContactJacobians;
    const FINGER_JACOBIAN: &'static str = "planar finger Jacobian columns";
    fn passive_variables(model: &ContactModel) -> &'static [usize] {
        planar_passive_variables(model)
    }
    fn j_eta(contact: &PlanarContactJacobians) -> &Matrix3x2<f64> {
        &contact.j_eta
    }
}

/// `J̃_i = [J_i  J_ηi]` in the contact space `S` (`rows × (n_i + n_c)`, base frame): the
/// finger Jacobian `J_i` (eq. (4.1), `rows × n_i`, e.g. from `hand-model`) followed by the
/// columns of `J_η` the contact model selects. It maps `[q̇_i; η̇_i]` to `G_iᵀ v_o`.
///
/// The matrix is kept between updates: [`update`](Self::update) does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedJacobian<S: ContactSpace>
where
    DefaultAllocator: Allocator<S::Rows, Dyn>,
{
    model: ContactModel,
    n_joints: usize,
    matrix: OMatrix<f64, S::Rows, Dyn>,
    space: PhantomData<S>,
}

/// The 3-D extended-finger Jacobian (6 × (n_i + n_c), rows `[linear; angular]`): the
/// passive columns of `J_η` for a point without friction are ξ₁, ξ₂, θ₁, θ₂, θ₃; for a hard
/// finger θ₁, θ₂, θ₃; for a soft finger θ₁, θ₂.
pub type ExtendedFingerJacobian = ExtendedJacobian<Spatial>;

/// The planar extended-finger Jacobian (3 × (n_i + n_c), rows `[ẋ, ẏ, ω]` of the fingertip):
/// ξ then θ for a frictionless point, θ only for a hard or soft finger.
pub type PlanarExtendedFingerJacobian = ExtendedJacobian<Planar>;

impl<S: ContactSpace> ExtendedJacobian<S>
where
    DefaultAllocator: Allocator<S::Rows, Dyn> + Allocator<S::Rows, S::Variables>,
{
    /// An all-zero `rows × (n_joints + n_c)` Jacobian for a finger of `n_joints` joints with
    /// a `model` contact.
    pub fn new(n_joints: usize, model: ContactModel) -> Self {
        let n_c = S::passive_variables(&model).len();
        Self {
            model,
            n_joints,
            matrix: OMatrix::<f64, S::Rows, Dyn>::zeros(n_joints + n_c),
            space: PhantomData,
        }
    }

    /// Fills the matrix from the finger Jacobian `j_finger` (`rows × n_joints`) and the
    /// contact Jacobians. Errors if `j_finger` has the wrong number of columns.
    pub fn update(
        &mut self,
        j_finger: &OMatrix<f64, S::Rows, Dyn>,
        contact: &S::ContactJacobians,
    ) -> Result<(), ContactKinematicsError> {
        if j_finger.ncols() != self.n_joints {
            return Err(ContactKinematicsError::DimensionMismatch {
                what: S::FINGER_JACOBIAN,
                expected: self.n_joints,
                found: j_finger.ncols(),
            });
        }
        self.matrix
            .columns_mut(0, self.n_joints)
            .copy_from(j_finger);
        let j_eta = S::j_eta(contact);
        for (k, &var) in S::passive_variables(&self.model).iter().enumerate() {
            self.matrix
                .set_column(self.n_joints + k, &j_eta.column(var));
        }
        Ok(())
    }

    /// `J̃_i` (`rows × (n_i + n_c)`).
    pub fn matrix(&self) -> &OMatrix<f64, S::Rows, Dyn> {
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

    /// Indices into η of the passive columns, in column order.
    pub fn passive_variables(&self) -> &'static [usize] {
        S::passive_variables(&self.model)
    }
}
