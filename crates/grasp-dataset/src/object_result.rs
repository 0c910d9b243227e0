//! One object's result line ([`ObjectResult`]): the manifest line's fields as written, its
//! index and key, and what planning gave — `status` (`ok`, `failed`: planned but not
//! accepted, `error`: the object could not be planned, e.g. an unreadable mesh), the
//! `reasons`, the whole `grasp.json` (`grasp`: contacts, quality, timing), the folder the
//! grasp's files are in and the wall-clock time. [`plan_entry`] makes one.

use std::path::Path;
use std::time::Instant;

use grasp_reports::plan_object;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::manifest::ManifestEntry;

/// What became of one object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResultStatus {
    /// A grasp was planned and accepted (`grasp.json` `status: ok`).
    Ok,
    /// Planning ran but no grasp was accepted (`grasp.json` `status: failed`, its reasons).
    Failed,
    /// The object could not be planned (bad input, or an internal error): nothing was
    /// planned; the reason says why.
    Error,
}

impl ResultStatus {
    /// The name in the result line (`ok`, `failed`, `error`).
    pub fn as_str(self) -> &'static str {
        match self {
            ResultStatus::Ok => "ok",
            ResultStatus::Failed => "failed",
            ResultStatus::Error => "error",
        }
    }
}

/// A reason the object's grasp is not `ok`: a code of `grasp.json`'s reasons, or
/// `input_error` / `internal_error` for an object that could not be planned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultReason {
    /// Machine-readable code.
    pub code: String,
    /// What failed, with the measured value or the input's fault and its fix.
    pub message: String,
}

/// One line of a result log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectResult {
    /// The object's index in the manifest.
    pub index: usize,
    /// The object's key ([`ManifestEntry::key`]).
    pub key: String,
    /// The manifest line's fields as written (`mesh`, `fit_size`, …, `id`).
    #[serde(flatten)]
    pub fields: Map<String, Value>,
    /// `ok`, `failed` or `error`.
    pub status: ResultStatus,
    /// Why not `ok` (empty when `ok`).
    pub reasons: Vec<ResultReason>,
    /// The content of the object's `grasp.json` (absent for `error`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasp: Option<Value>,
    /// The grasp's folder, relative to the output folder (`objects/KEY`).
    pub folder: String,
    /// Wall-clock time of the object (ms): checks, planning and files.
    pub elapsed_ms: f64,
}

/// The folder of the object `key` inside the output folder.
pub fn object_folder(key: &str) -> String {
    format!("objects/{key}")
}

/// Plans `entry` and writes its grasp folder under `out` (`objects/KEY`, emptied first), as
/// `grasp plan` would; never fails: an input error or a panic of the planner becomes a result with
/// status `error` and its reason, so a dataset run goes on.
pub fn plan_entry(entry: &ManifestEntry, out: &Path) -> ObjectResult {
    let folder = object_folder(&entry.key);
    let start = Instant::now();
    let dir = out.join(&folder);
    // A folder left by a run killed while planning this object: start it afresh, so its
    // files are all of one planning.
    let cleared = match std::fs::remove_dir_all(&dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    };
    let planned = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        cleared.map_err(|source| grasp_pipeline::PipelineError::Io {
            path: dir.clone(),
            source,
        })?;
        plan_object(&entry.request, &dir)
    }));
    let (status, reasons, grasp) = match planned {
        Ok(Ok(file)) => {
            let status = if file.accepted() {
                ResultStatus::Ok
            } else {
                ResultStatus::Failed
            };
            let reasons = file
                .reasons
                .iter()
                .map(|r| ResultReason {
                    code: r.code.to_string(),
                    message: r.message.clone(),
                })
                .collect();
            (status, reasons, serde_json::to_value(&file).ok())
        }
        Ok(Err(e)) => (ResultStatus::Error, vec![reason("input_error", e)], None),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            let message = format!("the planner stopped on an internal error: {what}");
            (
                ResultStatus::Error,
                vec![reason("internal_error", message)],
                None,
            )
        }
    };
    ObjectResult {
        index: entry.index,
        key: entry.key.clone(),
        fields: entry.fields.clone(),
        status,
        reasons,
        grasp,
        folder,
        elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
    }
}

fn reason(code: &str, message: impl ToString) -> ResultReason {
    ResultReason {
        code: code.into(),
        message: message.to_string(),
    }
}
