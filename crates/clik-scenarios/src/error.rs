//! The crate's error type.

use clik::ClikError;
use contact_kinematics::ContactKinematicsError;
use hand_model::HandError;

/// Errors of the manipulation scenarios.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A scenario parameter was NaN, infinite or out of its admissible range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// A NaN or infinite number appeared in an input or during the integration.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where.
        what: &'static str,
    },
    /// A state vector has the wrong length.
    #[error("dimension mismatch for {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which operand.
        what: &'static str,
        /// The expected size.
        expected: usize,
        /// The size received.
        got: usize,
    },
    /// The re-closure (Newton projection onto the closed-chain constraints) did not converge.
    #[error("re-closure did not converge at t = {t} s: residual {residual:e}")]
    ClosureFailed {
        /// Simulation time (s).
        t: f64,
        /// Final residual norm.
        residual: f64,
    },
    /// A finger of the scenario cannot be used (not in the hand, a coupled joint, …).
    #[error("finger `{finger}`: {reason}")]
    Finger {
        /// The finger's name.
        finger: String,
        /// Why.
        reason: String,
    },
    /// A sliding contact moved off the surface its patches are fitted to: the patch fitted
    /// where the contact now is lies farther than the atlas' surface tolerance from it.
    #[error(
        "finger `{finger}`: its sliding contact left the surface at t = {t} s ({distance:e} m \
         from the patch fitted there)"
    )]
    ContactLeftSurface {
        /// The finger's name.
        finger: String,
        /// Simulation time (s).
        t: f64,
        /// Distance of the contact from the new patch (m; infinite when no foot point exists).
        distance: f64,
    },
    /// The CLIK law, a task or a path failed.
    #[error(transparent)]
    Clik(#[from] ClikError),
    /// The hand model failed (FK, a finger lookup).
    #[error(transparent)]
    Hand(#[from] HandError),
    /// The contact kinematics failed (a chart, a closure, an Euler singularity).
    #[error(transparent)]
    Contact(#[from] ContactKinematicsError),
    /// An I/O error while writing an output (CSV history).
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidParameter {
            name,
            value,
            expected: "finite and >= 0",
        })
    }
}
