//! The shards' results joined ([`merge`]): every complete line of every result log of the
//! output folder, one per object (the first line of a key, in log-name then line order,
//! wins; the dropped duplicates are counted), in manifest order, copied as written into
//! `results.jsonl`, and `results.parquet` (both through temporary files renamed into place).
//! With the manifest, the objects that no log holds are listed.

use std::collections::HashSet;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::DatasetError;
use crate::manifest::read_manifest;
use crate::object_result::{ObjectResult, ResultStatus};
use crate::parquet_table::{FlatRow, write_parquet};
use crate::result_log::{locate_results, result_logs};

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
/// Memory stays small whatever the dataset: a first pass reads each line's index and key
/// only, the second copies the chosen lines one at a time.
pub fn merge(out: &Path, manifest: Option<&Path>) -> Result<MergeSummary, DatasetError> {
    let parts = result_logs(out)?;
    // First pass: where each key's first result is.
    let mut chosen: Vec<(usize, usize, std::ops::Range<u64>)> = Vec::new();
    let mut seen = HashSet::new();
    let mut duplicates = 0;
    for (p, part) in parts.iter().enumerate() {
        for (key, range) in locate_results(part)? {
            if seen.insert(key.key) {
                chosen.push((key.index, p, range));
            } else {
                duplicates += 1;
            }
        }
    }
    chosen.sort_by_key(|(index, p, r)| (*index, *p, r.start));
    let missing = match manifest {
        Some(m) => {
            let entries = read_manifest(m)?;
            Some(
                entries
                    .iter()
                    .filter(|e| e.first_index == e.index && !seen.contains(&e.key))
                    .map(|e| e.key.clone())
                    .collect(),
            )
        }
        None => None,
    };
    // Second pass: the chosen lines, in manifest order, copied as written.
    let path = out.join("results.jsonl");
    let tmp = out.join(format!("results.jsonl.{}.tmp", std::process::id()));
    let mut w =
        std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(DatasetError::io(&tmp))?);
    let mut files = parts
        .iter()
        .map(|p| std::fs::File::open(p).map_err(DatasetError::io(p)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::with_capacity(chosen.len());
    let (mut ok, mut failed, mut errors) = (0, 0, 0);
    let mut line = Vec::new();
    for (_, p, range) in &chosen {
        let file = &mut files[*p];
        line.resize((range.end - range.start) as usize, 0);
        file.seek(SeekFrom::Start(range.start))
            .and_then(|_| file.read_exact(&mut line))
            .map_err(DatasetError::io(&parts[*p]))?;
        let r: ObjectResult = serde_json::from_slice(&line).map_err(|e| DatasetError::Result {
            path: parts[*p].clone(),
            line: 0,
            message: e.to_string(),
        })?;
        match r.status {
            ResultStatus::Ok => ok += 1,
            ResultStatus::Failed => failed += 1,
            ResultStatus::Error => errors += 1,
        }
        rows.push(FlatRow::of(&r));
        w.write_all(&line)
            .and_then(|()| w.write_all(b"\n"))
            .map_err(DatasetError::io(&tmp))?;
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
    write_parquet(&rows, &table)?;
    Ok(MergeSummary {
        parts: parts.len(),
        objects: rows.len(),
        ok,
        failed,
        errors,
        duplicates,
        missing,
        results: path,
        table,
    })
}
