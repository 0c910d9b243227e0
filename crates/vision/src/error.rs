//! The crate's error type.

/// Errors of `vision`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VisionError {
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
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}
