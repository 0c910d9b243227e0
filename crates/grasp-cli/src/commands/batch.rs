//! `grasp batch --manifest objects.jsonl --out DIR [--shard I/N]`: plans every object of a
//! manifest (or of one shard of it) into `DIR`, resumably (grasp-dataset's `run_shard`);
//! `grasp batch merge --out DIR [--manifest objects.jsonl]` joins the shards' logs into one
//! result per object (`results.jsonl`, `results.parquet`). Failed objects are results, not
//! errors: the exit code is 0 once the shard is done.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use grasp_dataset::{DatasetError, Shard, merge, run_shard};
use grasp_pipeline::PipelineError;
use grasp_reports::check_writable;

use crate::outcome::Outcome;

/// Arguments of `grasp batch`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BatchArgs {
    #[command(subcommand)]
    action: Option<BatchAction>,
    /// The manifest: JSON Lines, one object per line: `mesh` (relative paths from the
    /// manifest's folder) and optional `fit_size`, `hand`, `fingers`, `kcm`, `approach`,
    /// `feed`, `points`, `id`.
    #[arg(long, required = true)]
    manifest: Option<PathBuf>,
    /// Output folder: `part-shard-I-of-N.jsonl` (one result line per object, resumable),
    /// its `.parquet` table, and `objects/KEY/` (each object's grasp folder).
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Plan shard I of N only (0-based; object k belongs to shard k mod N). Default: from
    /// SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (Slurm array), or JOB_COMPLETION_INDEX /
    /// FLOATGRASP_SHARD_COUNT (Kubernetes Indexed Job), or else the whole manifest.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
}

/// `grasp batch merge`.
#[derive(Debug, Subcommand)]
enum BatchAction {
    /// Join the result logs of `--out` into `results.jsonl` and `results.parquet`, one
    /// result per object in manifest order.
    Merge {
        /// The output folder of the shards.
        #[arg(long)]
        out: PathBuf,
        /// The manifest, to list the objects no shard has planned yet.
        #[arg(long)]
        manifest: Option<PathBuf>,
    },
}

fn dataset_err(e: DatasetError) -> PipelineError {
    PipelineError::Usage {
        message: e.to_string(),
    }
}

/// Runs the shard (or the merge) and prints its summary as JSON.
pub fn run(args: &BatchArgs) -> Result<Outcome, PipelineError> {
    if let Some(BatchAction::Merge { out, manifest }) = &args.action {
        let summary = merge(out, manifest.as_deref()).map_err(dataset_err)?;
        return Outcome::json(&summary);
    }
    let (Some(manifest), Some(out)) = (&args.manifest, &args.out) else {
        return Err(PipelineError::Usage {
            message: "grasp batch needs --manifest FILE and --out DIR".into(),
        });
    };
    let shard = match &args.shard {
        Some(spec) => Shard::parse(spec).map_err(dataset_err)?,
        None => Shard::from_environment(|k| std::env::var(k).ok())
            .map_err(dataset_err)?
            .unwrap_or(Shard::ALL),
    };
    check_writable("--out", out)?;
    let summary = run_shard(manifest, out, shard, |r| {
        tracing::info!("object {} ({}): {}", r.index, r.key, r.status.as_str());
    })
    .map_err(dataset_err)?;
    Outcome::json(&summary)
}
