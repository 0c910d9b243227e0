//! `grasp bench [--out DIR] [--quick]` (hidden; run by `cargo xtask bench`): the benchmark
//! report of grasp-bench written as `DIR/bench.md` and `DIR/bench/*.png`.

use std::path::PathBuf;

use clap::Args;
use grasp_bench::{BenchOptions, bench_report};
use grasp_pipeline::PipelineError;
use serde::Serialize;

use grasp_reports::{compact_json, io_err, write_text};

use crate::outcome::Outcome;

/// Arguments of `grasp bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Folder receiving `bench.md` and `bench/` figures.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// A reduced run (for tests).
    #[arg(long)]
    quick: bool,
}

/// What `grasp bench` prints (one line).
#[derive(Debug, Serialize)]
struct Written {
    written: String,
}

/// Computes the report and writes it.
pub fn run(args: &BenchArgs) -> Result<Outcome, PipelineError> {
    // The dataset section runs `grasp batch` processes: this binary.
    let options = BenchOptions {
        quick: args.quick,
        grasp_binary: std::env::current_exe().ok(),
    };
    let markdown = bench_report(&args.out, &options)?;
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;
    let path = args.out.join("bench.md");
    write_text(&path, &markdown)?;
    Ok(Outcome::done(compact_json(&Written {
        written: path.display().to_string(),
    })?))
}
