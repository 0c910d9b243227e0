//! What a subcommand produced, and how it reaches stdout and the exit code.

use grasp_pipeline::PipelineError;
use grasp_reports::pretty_json;
use serde::Serialize;

/// Exit code of a usage or input error (as clap's own usage errors).
pub const EXIT_INPUT_ERROR: u8 = 2;
/// Exit code of a run that found no accepted grasp (`status: failed` in `grasp.json`).
pub const EXIT_NO_GRASP: u8 = 3;

/// A subcommand's stdout text, and — for a run that found no accepted grasp — the one line
/// saying why (exit code 3).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    /// Printed to stdout (nothing when empty).
    pub stdout: String,
    /// Why no grasp was accepted, when none was.
    pub rejected: Option<String>,
}

impl Outcome {
    /// A successful outcome printing `stdout`.
    pub fn done(stdout: String) -> Self {
        Self {
            stdout,
            rejected: None,
        }
    }

    /// A successful outcome printing `report` as pretty JSON.
    pub fn json(report: &impl Serialize) -> Result<Self, PipelineError> {
        Ok(Self::done(pretty_json(report)?))
    }
}

/// Writes `text` and a newline to stdout (nothing for an empty `text`).
pub fn write_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    if text.is_empty() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")?;
    out.flush()
}
