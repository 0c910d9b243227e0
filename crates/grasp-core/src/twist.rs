//! Spatial velocities.

use crate::math::{Point3, Vector3, Vector6};

/// A twist `v = [ȯ; ω]`: linear velocity `linear` (m/s) of a reference point and angular
/// velocity `angular` (rad/s), both expressed in one frame named where the twist is stored
/// (usually `base`, the hand palm frame). Stacked as a 6-vector it is `[linear; angular]`
/// (thesis eq. (4.1)).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Twist {
    /// Linear velocity of the reference point (m/s).
    pub linear: Vector3,
    /// Angular velocity (rad/s).
    pub angular: Vector3,
}

impl Twist {
    /// A twist from its parts.
    pub fn new(linear: Vector3, angular: Vector3) -> Self {
        Self { linear, angular }
    }

    /// The stacked vector `[linear; angular]`.
    pub fn to_vector(&self) -> Vector6 {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// The inverse of [`Twist::to_vector`].
    pub fn from_vector(v: &Vector6) -> Self {
        Self {
            linear: Vector3::new(v[0], v[1], v[2]),
            angular: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// Moves the reference point of a rigid-body twist from `from` to `to` (same frame):
    /// `ȯ_to = ȯ_from + ω × (to − from)`.
    ///
    /// ```
    /// use grasp_core::{Point3, Twist, Vector3};
    /// let spin = Twist::new(Vector3::zeros(), Vector3::new(0.0, 0.0, 1.0));
    /// let at = spin.shift(&Point3::origin(), &Point3::new(1.0, 0.0, 0.0));
    /// assert!((at.linear - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn shift(&self, from: &Point3, to: &Point3) -> Self {
        Self {
            linear: self.linear + self.angular.cross(&(to - from)),
            angular: self.angular,
        }
    }
}
