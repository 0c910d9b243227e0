//! Parameters and report of the closure computation (contact variables from poses).

use crate::error::{ContactKinematicsError, positive};
use crate::euler::DEFAULT_EULER_SINGULARITY_TOLERANCE;

/// Parameters of the closure: projecting a fingertip onto a chart (foot point by Newton's
/// method on ξ) and reading θ from the rotations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureParams {
    /// Largest admissible distance from the fingertip to the surface (m). Default 1e-3
    /// (1 mm): re-closure after an integration step corrects drift of that order, anything
    /// larger means the finger is not touching the object.
    pub surface_tolerance: f64,
    /// Convergence threshold on the foot-point stationarity `‖∂c/∂ξᵀ (c − p)‖` (m²).
    /// Default 1e-14.
    pub stationarity_tolerance: f64,
    /// Iteration cap of the foot-point Newton iteration. Default 50.
    pub max_iterations: usize,
    /// Smallest admissible `|cos θ₂|` of the XYZ Euler angles. Default 1e-6.
    pub euler_singularity_tolerance: f64,
}

impl Default for ClosureParams {
    fn default() -> Self {
        Self {
            surface_tolerance: 1e-3,
            stationarity_tolerance: 1e-14,
            max_iterations: 50,
            euler_singularity_tolerance: DEFAULT_EULER_SINGULARITY_TOLERANCE,
        }
    }
}

impl ClosureParams {
    /// Checks that every tolerance is finite and > 0 and that `max_iterations > 0`.
    pub fn validate(&self) -> Result<(), ContactKinematicsError> {
        positive("surface_tolerance", self.surface_tolerance)?;
        positive("stationarity_tolerance", self.stationarity_tolerance)?;
        positive(
            "euler_singularity_tolerance",
            self.euler_singularity_tolerance,
        )?;
        if self.max_iterations == 0 {
            return Err(ContactKinematicsError::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        Ok(())
    }
}

/// What the closure computation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureInfo {
    /// Newton iterations of the foot-point search.
    pub iterations: usize,
    /// Distance from the fingertip to its foot point (m).
    pub distance: f64,
    /// The same, signed: positive outside the object (along the outward normal).
    pub signed_distance: f64,
}
