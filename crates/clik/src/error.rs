//! The crate's error type.

/// Errors of `clik`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClikError {
    /// A parameter was NaN, infinite or out of its admissible range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// Matrix or vector sizes do not agree.
    #[error("dimension mismatch for {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which operand.
        what: &'static str,
        /// The expected size.
        expected: usize,
        /// The size received.
        got: usize,
    },
    /// A gain matrix is not symmetric positive definite.
    #[error("gain {name} is not symmetric positive definite ({reason})")]
    GainNotPositiveDefinite {
        /// Which gain.
        name: &'static str,
        /// Why (asymmetric, non-positive eigenvalue, non-finite entry).
        reason: &'static str,
    },
    /// A Jacobian lost rank where the algorithm needs full row rank (undamped inverse).
    #[error(
        "{what} is singular: smallest singular value {sigma_min:e} below tolerance {tolerance:e}"
    )]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Its smallest singular value (or an estimate).
        sigma_min: f64,
        /// The tolerance it fell below.
        tolerance: f64,
    },
    /// A NaN or infinite number appeared in an input or during the integration.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where.
        what: &'static str,
    },
    /// The measure of a secondary task (a caller's function of the configuration, such as a
    /// manipulability measure over a hand model) failed; the source says why.
    #[error("task measure failed: {0}")]
    Measure(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// An I/O error while writing an output (CSV history).
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), ClikError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ClikError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<(), ClikError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ClikError::InvalidParameter {
            name,
            value,
            expected: "finite and >= 0",
        })
    }
}
