//! The crate's error type.

/// Errors of `grasp-core` constructors and trait implementations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A parameter was NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter was outside its admissible range.
    #[error("{what} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// A direction vector had (near) zero length and cannot be normalised.
    #[error("{what} has zero length and cannot be normalised")]
    ZeroVector {
        /// Which vector.
        what: &'static str,
    },
    /// Two arrays that must have the same length do not.
    #[error("{what}: expected {expected} entries, found {found}")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A neighbour index points outside the grid.
    #[error("point {point} lists neighbour {neighbour}, but the grid has {len} points")]
    NeighbourOutOfBounds {
        /// The point whose neighbour list is wrong.
        point: usize,
        /// The bad neighbour index.
        neighbour: usize,
        /// The number of points.
        len: usize,
    },
    /// A local surface patch could not be fitted to the grid points given.
    #[error("surface patch cannot be fitted: {reason}")]
    DegenerateSurfacePatch {
        /// Why.
        reason: &'static str,
    },
    /// A grasp-quality index could not be evaluated for these contacts.
    #[error("quality index `{index}` is undefined here: {reason}")]
    QualityUndefined {
        /// The index's name.
        index: String,
        /// Why.
        reason: String,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::NonFinite { what, value })
    }
}
