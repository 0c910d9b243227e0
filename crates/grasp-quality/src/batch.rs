//! Batch evaluation: JSON Lines of [`QualityRequest`] in, JSON Lines of [`QualityReport`]
//! out, in input order, evaluated in parallel (rayon) over chunks of lines.

use std::io::{BufRead, Write};

use rayon::prelude::*;
use serde::Serialize;

use crate::error::QualityError;
use crate::request::{QualityReport, QualityRequest};
use crate::workspace::QualityWorkspace;

/// Lines read and evaluated together (the unit of parallel work and of output flushing).
pub const BATCH_CHUNK_LINES: usize = 4096;

/// The output line of a request that failed: its 1-based line number and the error.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchError {
    /// 1-based line number in the input.
    pub line: usize,
    /// The error message (names the offending field).
    pub error: String,
}

/// Counts of a finished batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BatchSummary {
    /// Non-blank input lines.
    pub requests: usize,
    /// Lines answered with a report.
    pub ok: usize,
    /// Lines answered with a [`BatchError`].
    pub errors: usize,
}

/// Reads one JSON [`QualityRequest`] per line from `input` and writes one JSON line per
/// request to `output`, in input order: a [`crate::QualityReport`] or, for a bad line, a
/// [`BatchError`] (the batch does not abort). Blank lines are skipped without output.
/// Errors only on I/O failure.
pub fn evaluate_batch(
    input: impl BufRead,
    mut output: impl Write,
) -> Result<BatchSummary, QualityError> {
    let mut summary = BatchSummary::default();
    let mut chunk: Vec<(usize, String)> = Vec::with_capacity(BATCH_CHUNK_LINES);
    let mut lines = input.lines().enumerate();
    loop {
        chunk.clear();
        for (i, line) in lines.by_ref() {
            let line = line?;
            if line.trim().is_empty() {
                continue;
            }
            chunk.push((i + 1, line));
            if chunk.len() == BATCH_CHUNK_LINES {
                break;
            }
        }
        if chunk.is_empty() {
            break;
        }
        let results: Vec<(bool, String)> = chunk
            .par_iter()
            .map_init(QualityWorkspace::new, |ws, (line_no, text)| {
                evaluate_line(*line_no, text, ws)
            })
            .collect();
        for (ok, text) in &results {
            summary.requests += 1;
            if *ok {
                summary.ok += 1;
            } else {
                summary.errors += 1;
            }
            output.write_all(text.as_bytes())?;
            output.write_all(b"\n")?;
        }
    }
    output.flush()?;
    Ok(summary)
}

/// Evaluates a slice of requests in parallel (rayon, one [`QualityWorkspace`] per worker)
/// and returns one result per request, in input order — the library form of
/// [`evaluate_batch`] (same reports, an `Err` where a line would get a [`BatchError`]).
pub fn evaluate_requests(requests: &[QualityRequest]) -> Vec<Result<QualityReport, QualityError>> {
    requests
        .par_iter()
        .map_init(QualityWorkspace::new, |ws, r| r.evaluate(ws))
        .collect()
}

fn evaluate_line(line: usize, text: &str, ws: &mut QualityWorkspace) -> (bool, String) {
    let result = QualityRequest::from_json(text).and_then(|r| r.evaluate(ws));
    let json = match result {
        Ok(report) => serde_json::to_string(&report).map(|s| (true, s)),
        Err(e) => serde_json::to_string(&BatchError {
            line,
            error: e.to_string(),
        })
        .map(|s| (false, s)),
    };
    // Serialising plain structs of finite numbers cannot fail; keep a fallback anyway.
    json.unwrap_or_else(|e| {
        (
            false,
            format!("{{\"line\":{line},\"error\":\"serialisation failed: {e}\"}}"),
        )
    })
}
