//! # grasp-dataset
//!
//! floatgrasp over whole object datasets, as `grasp batch` runs it and as the Python
//! bindings expose it to engines such as Ray:
//!
//! - a **manifest** of JSON Lines, one object per line ([`read_manifest`],
//!   [`ManifestEntry`]: an [`grasp_reports::ObjectGraspRequest`] and an optional `id`);
//! - **shards** ([`Shard`]): object `k` belongs to shard `k mod N`; the shard comes from
//!   `--shard I/N` or from the engine's environment (Kubernetes Indexed Job, Slurm array);
//! - **results** as JSON Lines ([`ObjectResult`], one line per object: the manifest line's
//!   fields, the status, the reasons, the whole `grasp.json`), appended to one log per
//!   writer and flushed per object ([`ResultLog`]): a killed run loses at most the object it
//!   was planning, a torn line is never counted, and a rerun plans only what is missing;
//! - the **shard run** ([`run_shard`]), and the **merge** of every log into one result per
//!   object in manifest order ([`merge`]), each with a **Parquet** table of the flat fields
//!   ([`FlatRow`], [`write_parquet`]).
//!
//! Output folder:
//!
//! ```text
//! DIR/part-shard-0000-of-0002.jsonl   one result line per object of shard 0 (resumable)
//! DIR/part-shard-0000-of-0002.parquet its flat table
//! DIR/part-ray.jsonl                  the Ray driver's log (python/examples/ray_plan_dataset.py)
//! DIR/objects/KEY/                    each object's grasp folder (grasp.json, trajectories, …)
//! DIR/results.jsonl, results.parquet  after `grasp batch merge --out DIR`
//! ```
//!
//! ```
//! use grasp_dataset::{Shard, parse_entry};
//! let e = parse_entry(r#"{"mesh": "koala.obj", "fit_size": 0.14}"#, 4, "data".as_ref()).unwrap();
//! assert!(Shard::parse("0/2").unwrap().contains(e.index));
//! assert_eq!(e.request.mesh, std::path::Path::new("data/koala.obj"));
//! ```

mod dataset_run;
mod error;
mod manifest;
mod merge;
mod object_result;
mod parquet_table;
mod result_log;
mod shard;

pub use dataset_run::{ShardSummary, run_shard};
pub use error::DatasetError;
pub use manifest::{
    MAX_MANIFEST_LINE_BYTES, ManifestEntry, parse_entry, read_manifest, request_key,
};
pub use merge::{MergeSummary, merge};
pub use object_result::{ObjectResult, ResultReason, ResultStatus, object_folder, plan_entry};
pub use parquet_table::{FlatRow, ROWS_PER_GROUP, schema, write_parquet};
pub use result_log::{PART_PREFIX, ResultLog, for_each_result, part_path, read_keys, result_logs};
pub use shard::{MAX_SHARDS, Shard};
