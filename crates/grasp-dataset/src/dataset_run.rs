//! One shard of a dataset planned ([`run_shard`]): the manifest's objects of the shard that
//! no result log of the output folder holds yet, one after the other (each grasp already
//! runs reconstruction and planning on two threads), each result appended to the shard's
//! log as soon as it is known; then the shard's Parquet table. Rerunning a shard plans only
//! what is missing (resumable), and rerunning a finished one plans nothing (idempotent).

use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp_pipeline::report_progress;
use serde::Serialize;

use crate::error::DatasetError;
use crate::manifest::read_manifest;
use crate::object_result::{ResultStatus, plan_entry};
use crate::parquet_table::{FlatRow, write_parquet};
use crate::result_log::{ResultLog, for_each_result, read_keys};
use crate::shard::Shard;

/// What a shard run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShardSummary {
    /// The shard, `I/N`.
    pub shard: String,
    /// Objects of the manifest (its lines; a repeated object counts once per line).
    pub manifest_objects: usize,
    /// Objects of this shard (first lines of their key only).
    pub shard_objects: usize,
    /// Of those, already in a result log (skipped).
    pub already_done: usize,
    /// Planned by this run.
    pub planned: usize,
    /// Of the planned: accepted grasps.
    pub ok: usize,
    /// Of the planned: no accepted grasp.
    pub failed: usize,
    /// Of the planned: could not be planned.
    pub errors: usize,
    /// Lines of this shard that repeat an earlier line's object (planned by that line's
    /// shard, not again).
    pub repeated_lines: usize,
    /// The shard's result log.
    pub results: PathBuf,
    /// The shard's Parquet table (every result of its log).
    pub table: PathBuf,
    /// Wall-clock seconds of this run.
    pub elapsed_s: f64,
}

/// Plans shard `shard` of the manifest at `manifest` into `out` (see the module docs).
/// `on_result` sees each new result line (e.g. to print progress).
pub fn run_shard(
    manifest: &Path,
    out: &Path,
    shard: Shard,
    mut on_result: impl FnMut(&crate::ObjectResult),
) -> Result<ShardSummary, DatasetError> {
    let start = Instant::now();
    let entries = read_manifest(manifest)?;
    let writer = shard.writer_name();
    let (mut log, own) = ResultLog::open(out, &writer)?;
    // Done: any complete result of any log in the folder (a previous run with other shards
    // included); this log's own lines were read under its lock.
    let mut done = read_keys(out)?;
    done.extend(own);
    let in_shard: Vec<_> = entries.iter().filter(|e| shard.contains(e.index)).collect();
    let mine: Vec<_> = in_shard
        .iter()
        .filter(|e| e.first_index == e.index)
        .collect();
    let todo: Vec<_> = mine.iter().filter(|e| !done.contains(&e.key)).collect();
    let mut summary = ShardSummary {
        shard: shard.to_string(),
        manifest_objects: entries.len(),
        shard_objects: mine.len(),
        already_done: mine.len() - todo.len(),
        planned: 0,
        ok: 0,
        failed: 0,
        errors: 0,
        repeated_lines: in_shard.len() - mine.len(),
        results: log.path().to_path_buf(),
        table: out.join(format!("part-{writer}.parquet")),
        elapsed_s: 0.0,
    };
    let task = "batch: objects";
    for (k, entry) in todo.iter().enumerate() {
        report_progress(task, k, todo.len());
        let result = plan_entry(entry, out);
        log.append(&result)?;
        summary.planned += 1;
        match result.status {
            ResultStatus::Ok => summary.ok += 1,
            ResultStatus::Failed => summary.failed += 1,
            ResultStatus::Error => summary.errors += 1,
        }
        on_result(&result);
    }
    report_progress(task, todo.len(), todo.len());
    // The shard's table, from its log read one line at a time, the log still held.
    let mut rows = Vec::new();
    for_each_result(log.path(), |r, _| {
        rows.push(FlatRow::of(&r));
        Ok(())
    })?;
    write_parquet(&rows, &summary.table)?;
    drop(log);
    summary.elapsed_s = start.elapsed().as_secs_f64();
    Ok(summary)
}
