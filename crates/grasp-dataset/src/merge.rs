//! The shards' results joined ([`merge`]): every complete line of every result log of the
//! output folder, one per object (the first line of a key, in log-name then line order,
//! wins; the dropped duplicates are counted), in manifest order, written as
//! `results.jsonl` and `results.parquet` (through temporary files renamed into place).
//! With the manifest, the objects that no log holds are listed.

use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::DatasetError;
use crate::manifest::read_manifest;
use crate::object_result::ResultStatus;
use crate::parquet_table::{FlatRow, write_parquet};
use crate::result_log::read_results;

/// What [`merge`] wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MergeSummary {
    /// Result logs read.
    pub parts: usize,
    /// Objects in the merged results.
    pub objects: usize,
    /// Of those: accepted grasps.
    pub ok: usize,
    /// Of those: no accepted grasp.
    pub failed: usize,
    /// Of those: could not be planned.
    pub errors: usize,
    /// Lines dropped because their object was already merged.
    pub duplicates: usize,
    /// With a manifest: the keys of its objects that no log holds (rerun their shards).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing: Option<Vec<String>>,
    /// `results.jsonl`.
    pub results: PathBuf,
    /// `results.parquet`.
    pub table: PathBuf,
}

/// Merges the result logs of `out` (see the module docs); `manifest` lists what is missing.
pub fn merge(out: &Path, manifest: Option<&Path>) -> Result<MergeSummary, DatasetError> {
    let (mut results, parts) = read_results(out)?;
    let mut seen = HashSet::new();
    let before = results.len();
    results.retain(|r| seen.insert(r.key.clone()));
    let duplicates = before - results.len();
    results.sort_by_key(|r| r.index);
    let missing = match manifest {
        Some(m) => {
            let entries = read_manifest(m)?;
            let mut listed = HashMap::new();
            for e in &entries {
                listed.entry(e.key.clone()).or_insert(e.index);
            }
            let mut missing: Vec<(usize, String)> = listed
                .into_iter()
                .filter(|(k, _)| !seen.contains(k))
                .map(|(k, i)| (i, k))
                .collect();
            missing.sort();
            Some(missing.into_iter().map(|(_, k)| k).collect())
        }
        None => None,
    };
    let path = out.join("results.jsonl");
    let tmp = out.join("results.jsonl.tmp");
    let mut w =
        std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(DatasetError::io(&tmp))?);
    for r in &results {
        let line = serde_json::to_string(r).map_err(|e| DatasetError::Result {
            path: path.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        writeln!(w, "{line}").map_err(DatasetError::io(&tmp))?;
    }
    w.into_inner()
        .map_err(|e| DatasetError::Io {
            path: tmp.clone(),
            source: e.into_error(),
        })?
        .sync_all()
        .map_err(DatasetError::io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(DatasetError::io(&path))?;
    let table = out.join("results.parquet");
    let rows: Vec<FlatRow> = results.iter().map(FlatRow::of).collect();
    write_parquet(&rows, &table)?;
    let count = |s| results.iter().filter(|r| r.status == s).count();
    Ok(MergeSummary {
        parts: parts.len(),
        objects: results.len(),
        ok: count(ResultStatus::Ok),
        failed: count(ResultStatus::Failed),
        errors: count(ResultStatus::Error),
        duplicates,
        missing,
        results: path,
        table,
    })
}
