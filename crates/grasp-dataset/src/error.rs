//! [`DatasetError`], the one error type of this crate.

use std::path::PathBuf;

/// What went wrong reading a manifest, choosing a shard, or writing or reading results.
/// A single object that cannot be planned is not an error of the dataset: it is recorded as
/// a result with status `error` and the run goes on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DatasetError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A manifest line is not an object request.
    #[error("{}:{line}: {message}", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// The line (1-based).
        line: usize,
        /// What is wrong, naming the field.
        message: String,
    },
    /// The shard given (argument or environment) is not one of `0 ..= count - 1` of `count`.
    #[error("shard {spec}: {reason}")]
    Shard {
        /// The shard as given (`3/8`, or the environment variables read).
        spec: String,
        /// What is wrong and the fix.
        reason: String,
    },
    /// Another run holds this writer's result log.
    #[error(
        "{}: another run is writing these results (its lock is held); wait for it, or give this \
         run another shard",
        path.display()
    )]
    Busy {
        /// The result log.
        path: PathBuf,
    },
    /// A result line could not be written or read back as a result.
    #[error("{}:{line}: not a result line: {message}", path.display())]
    Result {
        /// The result log.
        path: PathBuf,
        /// The line (1-based).
        line: usize,
        /// Why.
        message: String,
    },
    /// The Parquet table could not be written.
    #[error("{}: writing the Parquet table: {message}", path.display())]
    Parquet {
        /// The table file.
        path: PathBuf,
        /// The Arrow or Parquet writer's message.
        message: String,
    },
}

impl DatasetError {
    /// The [`DatasetError::Io`] of `path`.
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> DatasetError {
        let path = path.into();
        move |source| DatasetError::Io { path, source }
    }
}
