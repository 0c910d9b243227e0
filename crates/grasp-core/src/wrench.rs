//! Forces and torques on a body.

use crate::math::{Point3, Vector3, Vector6};

/// A wrench `[f; τ]`: force `force` (N) and torque `torque` (N·m) about a reference point,
/// both expressed in one frame named where the wrench is stored (usually `object` or
/// `base`). Stacked as a 6-vector it is `[force; torque]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3,
    /// Torque about the reference point (N·m).
    pub torque: Vector3,
}

impl Wrench {
    /// A wrench from its parts.
    pub fn new(force: Vector3, torque: Vector3) -> Self {
        Self { force, torque }
    }

    /// The wrench of a force `force` applied at `point`, taken about `reference`:
    /// `τ = (point − reference) × f`.
    pub fn from_force_at(force: Vector3, point: &Point3, reference: &Point3) -> Self {
        Self {
            force,
            torque: (point - reference).cross(&force),
        }
    }

    /// The stacked vector `[force; torque]`.
    pub fn to_vector(&self) -> Vector6 {
        Vector6::new(
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        )
    }

    /// The inverse of [`Wrench::to_vector`].
    pub fn from_vector(v: &Vector6) -> Self {
        Self {
            force: Vector3::new(v[0], v[1], v[2]),
            torque: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// The power this wrench delivers on a twist taken about the same point and frame,
    /// `fᵀ ȯ + τᵀ ω` (W).
    pub fn power(&self, twist: &crate::Twist) -> f64 {
        self.force.dot(&twist.linear) + self.torque.dot(&twist.angular)
    }
}
