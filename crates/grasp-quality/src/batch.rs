//! Batch evaluation: JSON Lines of [`QualityRequest`] in, JSON Lines of [`QualityReport`]
//! out, in input order, evaluated in parallel (rayon) over chunks of lines.

use std::io::{BufRead, Write};

use rayon::prelude::*;
use serde::Serialize;

use crate::error::QualityError;
use crate::quality_measures::{MeasuredQuality, QualityMeasures};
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

/// Longest input line (bytes, without the line break): 1 MiB holds the largest request
/// [`QualityRequest::validate`] admits many times over. A longer line is answered with a
/// [`BatchError`] and skipped without being held in memory.
pub const MAX_BATCH_LINE_BYTES: usize = 1 << 20;

/// Counts of a finished batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BatchSummary {
    /// Input lines (each got one output line).
    pub requests: usize,
    /// Lines answered with a report.
    pub ok: usize,
    /// Lines answered with a [`BatchError`] (blank, too long, not UTF-8, or a bad request).
    pub errors: usize,
}

/// Reads one JSON [`QualityRequest`] per line from `input` and writes **one JSON line per
/// input line** to `output`, in input order: a [`crate::QualityReport`] or, for a bad line,
/// a [`BatchError`] with its line number (the batch does not abort). A blank line is an
/// error line too ("blank line"), so output line *n* always answers input line *n*; a
/// UTF-8 byte-order mark at the start of the input is skipped; a line longer than
/// [`MAX_BATCH_LINE_BYTES`] or not UTF-8 is answered with an error. Errors only on I/O
/// failure (e.g. a closed output pipe: `ErrorKind::BrokenPipe`).
pub fn evaluate_batch(
    input: impl BufRead,
    output: impl Write,
) -> Result<BatchSummary, QualityError> {
    evaluate_batch_measures(input, output, QualityMeasures::FULL_REPORT)
}

/// [`evaluate_batch`] computing the measures of `measures` only: each report line holds
/// the fields of those measures ([`MeasuredQuality`]; for
/// [`QualityMeasures::FULL_REPORT`] the lines are those of [`evaluate_batch`]). Memory stays
/// bounded whatever the input's length: [`BATCH_CHUNK_LINES`] lines of at most
/// [`MAX_BATCH_LINE_BYTES`] are held at a time, evaluated on every core (rayon) and written
/// in input order before the next chunk is read.
pub fn evaluate_batch_measures(
    mut input: impl BufRead,
    mut output: impl Write,
    measures: QualityMeasures,
) -> Result<BatchSummary, QualityError> {
    let mut summary = BatchSummary::default();
    let mut chunk: Vec<(usize, Line)> = Vec::with_capacity(BATCH_CHUNK_LINES);
    let mut line_no = 0usize;
    let mut buf = Vec::new();
    loop {
        chunk.clear();
        while chunk.len() < BATCH_CHUNK_LINES {
            let Some(line) = read_bounded_line(&mut input, &mut buf, MAX_BATCH_LINE_BYTES)? else {
                break;
            };
            line_no += 1;
            let line = match line {
                Line::Text(t) if line_no == 1 => {
                    Line::Text(t.strip_prefix('\u{feff}').map(str::to_string).unwrap_or(t))
                }
                other => other,
            };
            chunk.push((line_no, line));
        }
        if chunk.is_empty() {
            break;
        }
        let results: Vec<(bool, String)> = chunk
            .par_iter()
            .map_init(QualityWorkspace::new, |ws, (line_no, line)| match line {
                Line::Text(text) if text.trim().is_empty() => {
                    error_line(*line_no, "blank line: no request".into())
                }
                Line::Text(text) => evaluate_line(*line_no, text, measures, ws),
                Line::TooLong(bytes) => error_line(
                    *line_no,
                    format!(
                        "line of {bytes} bytes or more is longer than {MAX_BATCH_LINE_BYTES} \
                         (MAX_BATCH_LINE_BYTES)"
                    ),
                ),
                Line::NotUtf8 => error_line(*line_no, "line is not valid UTF-8".into()),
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
        output.flush()?;
    }
    output.flush()?;
    Ok(summary)
}

/// One input line as read by [`read_bounded_line`].
enum Line {
    /// The line's text, without its line break (`\n` or `\r\n`).
    Text(String),
    /// At least this many bytes: longer than the limit (the rest was skipped).
    TooLong(usize),
    /// Not UTF-8.
    NotUtf8,
}

/// The next line of `input`, holding at most `limit` bytes of it in memory; `None` at the
/// end of the input.
fn read_bounded_line(
    input: &mut impl BufRead,
    buf: &mut Vec<u8>,
    limit: usize,
) -> std::io::Result<Option<Line>> {
    buf.clear();
    let mut seen = 0usize;
    let mut any = false;
    loop {
        let available = match input.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if available.is_empty() {
            break;
        }
        any = true;
        let (part, done) = match available.iter().position(|&b| b == b'\n') {
            Some(i) => (&available[..i], Some(i + 1)),
            None => (available, None),
        };
        seen += part.len();
        if buf.len() <= limit {
            let room = (limit + 1).saturating_sub(buf.len());
            buf.extend_from_slice(&part[..part.len().min(room)]);
        }
        let used = done.unwrap_or(available.len());
        input.consume(used);
        if done.is_some() {
            break;
        }
    }
    if !any {
        return Ok(None);
    }
    if buf.last() == Some(&b'\r') && seen <= limit + 1 {
        buf.pop();
        seen -= 1;
    }
    if seen > limit {
        return Ok(Some(Line::TooLong(seen)));
    }
    Ok(Some(match String::from_utf8(std::mem::take(buf)) {
        Ok(t) => Line::Text(t),
        Err(_) => Line::NotUtf8,
    }))
}

fn error_line(line: usize, error: String) -> (bool, String) {
    (
        false,
        serde_json::to_string(&BatchError { line, error }).unwrap_or_else(|e| {
            format!("{{\"line\":{line},\"error\":\"unserialisable error: {e}\"}}")
        }),
    )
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

/// [`evaluate_requests`] computing the measures of `measures` only
/// ([`QualityRequest::evaluate_measures`]): one result per request, in input order, in
/// parallel (rayon) — the library form of [`evaluate_batch_measures`].
pub fn evaluate_requests_measures(
    requests: &[QualityRequest],
    measures: QualityMeasures,
) -> Vec<Result<MeasuredQuality, QualityError>> {
    requests
        .par_iter()
        .map_init(QualityWorkspace::new, |ws, r| {
            r.evaluate_measures(measures, ws)
        })
        .collect()
}

fn evaluate_line(
    line: usize,
    text: &str,
    measures: QualityMeasures,
    ws: &mut QualityWorkspace,
) -> (bool, String) {
    let result = QualityRequest::from_json(text).and_then(|r| r.evaluate_measures(measures, ws));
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
