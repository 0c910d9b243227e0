//! The crate's error type.

use std::path::PathBuf;

/// Errors of loading or using a triangle mesh.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file (or the vertices and triangles given) is not a usable mesh.
    #[error("mesh {path}: {message}")]
    Invalid {
        /// The path (or `<memory>`).
        path: PathBuf,
        /// What is wrong, and the fix where there is one.
        message: String,
    },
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
}
