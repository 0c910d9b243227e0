//! The crate's error type.

/// Errors of the pipeline facade.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The vision stage failed.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The reconstruction failed.
    #[error(transparent)]
    Recon(#[from] recon::ReconError),
    /// The preshape failed.
    #[error(transparent)]
    Preshape(#[from] preshape::PreshapeError),
    /// A hand could not be loaded or queried.
    #[error(transparent)]
    Hand(#[from] hand_model::HandError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: std::path::PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A surface-accuracy computation could not run.
    #[error("surface accuracy: {message}")]
    Accuracy {
        /// What is wrong.
        message: String,
    },
    /// The command line asks for something impossible.
    #[error("{message}")]
    Usage {
        /// What is wrong.
        message: String,
    },
    /// A JSON input could not be parsed.
    #[error("{path}: invalid JSON: {message}")]
    Json {
        /// The path.
        path: std::path::PathBuf,
        /// What the parser said.
        message: String,
    },
}
