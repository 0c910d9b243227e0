//! A calibration error of known size: camera poses as a real hand–eye calibration reports
//! them, a few millimetres and a fraction of a degree off the truth.

use grasp_core::{Pose, Translation3, Unit, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::VisionError;

/// A seeded pose error: every pose is moved by exactly `translation` metres in a random
/// direction and turned by exactly `rotation` radians about a random axis through the
/// camera centre (directions uniform on the sphere, one xoshiro256++ stream per view).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationError {
    /// Translation error (m, ≥ 0).
    pub translation: f64,
    /// Rotation error (rad, ≥ 0).
    pub rotation: f64,
    /// Seed of the error directions.
    pub seed: u64,
}

impl CalibrationError {
    /// `pose` (`T_world_camera`) as reported with this error, for view `view`. Errors on a
    /// negative or non-finite size.
    pub fn apply(&self, pose: &Pose, view: usize) -> Result<Pose, VisionError> {
        for (name, value) in [
            ("CalibrationError::translation", self.translation),
            ("CalibrationError::rotation", self.rotation),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(VisionError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(
            self.seed
                .wrapping_mul(0xD134_2543_DE82_EF95)
                .wrapping_add(view as u64),
        );
        let mut direction = || loop {
            let v = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = v.norm();
            if n > 1e-3 && n <= 1.0 {
                break Unit::new_normalize(v);
            }
        };
        let shift = direction().into_inner() * self.translation;
        let turn = UnitQuaternion::from_axis_angle(&direction(), self.rotation);
        Ok(Pose::from_parts(
            Translation3::from(pose.translation.vector + shift),
            turn * pose.rotation,
        ))
    }
}
