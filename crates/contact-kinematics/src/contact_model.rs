//! Which contact variables a contact model leaves free (thesis Sec. 4.2, contact models).
//!
//! The contact variables of finger i are `η_i = [ξ_i; θ_i]`: the chart coordinates ξ of the
//! contact point on the object and the Euler angles θ of the ball-and-socket joint between
//! fingertip and contact frame. A contact model says which of them are *passive joints* of
//! the extended finger (vary during manipulation); the others stay constant:
//!
//! | model | 3-D, η = [ξ₁ ξ₂ θ₁ θ₂ θ₃] | planar, η = [ξ θ] |
//! |---|---|---|
//! | point contact without friction | all 5 | ξ, θ (2) |
//! | hard finger (point contact with friction) | θ₁, θ₂, θ₃ (3) | θ (1) |
//! | soft finger | θ₁, θ₂ (2) | θ (1) |
//!
//! In the plane the only rotation is about the plane's normal, which lies in the contact's
//! tangent plane: it is a *swing*, never the twist about the contact normal, so a planar soft
//! finger behaves as a hard finger.

use grasp_core::ContactModel;

/// Indices into `η = [ξ₁, ξ₂, θ₁, θ₂, θ₃]` of the variables `model` leaves free, in
/// increasing order (5, 3 or 2 of them).
pub fn passive_variables(model: &ContactModel) -> &'static [usize] {
    match model {
        ContactModel::Frictionless => &[0, 1, 2, 3, 4],
        ContactModel::HardFinger { .. } => &[2, 3, 4],
        // `ContactModel` is non-exhaustive: any future model is treated as the most
        // constrained one we know, the soft finger.
        _ => &[2, 3],
    }
}

/// Indices into the planar `η = [ξ, θ]` of the variables `model` leaves free (2 or 1).
pub fn planar_passive_variables(model: &ContactModel) -> &'static [usize] {
    match model {
        ContactModel::Frictionless => &[0, 1],
        _ => &[1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_the_thesis() {
        assert_eq!(passive_variables(&ContactModel::Frictionless).len(), 5);
        assert_eq!(
            passive_variables(&ContactModel::HardFinger { friction: 0.5 }).len(),
            3
        );
        assert_eq!(
            passive_variables(&ContactModel::SoftFinger {
                friction: 0.5,
                torsional: 0.01
            }),
            &[2, 3]
        );
        assert_eq!(
            planar_passive_variables(&ContactModel::Frictionless),
            &[0, 1]
        );
        assert_eq!(
            planar_passive_variables(&ContactModel::HardFinger { friction: 0.5 }),
            &[1]
        );
    }
}
