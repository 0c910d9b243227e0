//! The file helpers every written result shares: I/O errors that name their path (as
//! [`PipelineError::Io`]), text and PNG files, and JSON of the typed reports.

use std::path::Path;

use grasp_pipeline::PipelineError;
use serde::Serialize;

/// The I/O error of `path`, as a [`PipelineError::Io`].
pub fn io_err(path: &Path) -> impl Fn(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<(), PipelineError> {
    std::fs::write(path, text).map_err(io_err(path))
}

/// Creates `path` for writing.
pub fn create_file(path: &Path) -> Result<std::fs::File, PipelineError> {
    std::fs::File::create(path).map_err(io_err(path))
}

/// Saves a picture as PNG (the format follows the extension).
pub fn save_png(img: &image::RgbImage, path: &Path) -> Result<(), PipelineError> {
    img.save(path).map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// `value` as indented JSON (a failure is a [`PipelineError::Internal`]: the reports are
/// plain structs of finite numbers and strings).
pub fn pretty_json(value: &impl Serialize) -> Result<String, PipelineError> {
    serde_json::to_string_pretty(value).map_err(serialisation_error)
}

/// `value` as one line of JSON (errors as [`pretty_json`]).
pub fn compact_json(value: &impl Serialize) -> Result<String, PipelineError> {
    serde_json::to_string(value).map_err(serialisation_error)
}

fn serialisation_error(e: serde_json::Error) -> PipelineError {
    PipelineError::Internal {
        what: format!("serialising a report: {e}"),
    }
}
