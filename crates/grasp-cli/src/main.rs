//! The `grasp` command-line tool: one module per subcommand ([`commands`]), each parsing its
//! arguments with clap and printing a typed, serialisable report (the JSON contracts of
//! docs/conventions.md, File contracts).
//!
//! Exit codes: 0 success; 2 a usage or input error (the message names the fix); 3 a run
//! that found no accepted grasp (`plan`, `run`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod checks;
mod commands;
mod outcome;
mod photo_input;
mod progress_display;

use commands::{batch, bench, hand, manipulate, plan, quality, reconstruct, run, views};
use outcome::{EXIT_INPUT_ERROR, EXIT_NO_GRASP, write_stdout};
use progress_display::{ProgressDisplay, ProgressStyleKind};
use tracing_subscriber::Layer;
use tracing_subscriber::filter::{FilterExt, filter_fn};
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// floatgrasp: visual grasp planning and manipulation with a multi-fingered hand.
#[derive(Debug, Parser)]
#[command(
    name = "grasp",
    version,
    about,
    after_help = "Exit codes: 0 = success (for `plan` and `run`: every grasp accepted, and \
                  for `run` every manipulation done); 2 = usage or input error (the message \
                  names the fix); 3 = the run found no accepted grasp (`grasp.json` has \
                  \"status\": \"failed\" and its \"reasons\"; one line on stderr says why), \
                  or a manipulation failed (`manipulation.json`, likewise)."
)]
struct Cli {
    /// Without a subcommand, `grasp` runs the main job (`grasp run`).
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load a hand and print fingers, joints, limits, fingertip poses and Jacobians as JSON.
    Hand(hand::HandArgs),
    /// Render the acquisition views of a mesh, segment them and preshape the ellipsoid
    /// (thesis Sec. 3.2); writes pictures and `preshape.json` into `--out`.
    Views(views::ViewsArgs),
    /// Render the views of a mesh, preshape, and shrink the elastic reticulum onto the
    /// visual hull (thesis Sec. 3.3); writes `surface.ply`, `surface.obj`, `report.json` and
    /// pictures into `--out`.
    Reconstruct(reconstruct::ReconstructArgs),
    /// The visual grasp of a mesh (thesis Sec. 3.1-3.6): views, preshape, reconstruction and
    /// the local planner in parallel (or the serial global search), trajectories; writes
    /// `grasp.json`, `trajectory.json`, `trajectory.csv`, `fingertips.csv`, `surface.ply`
    /// and `grasp.png` into `--out`.
    Plan(plan::PlanArgs),
    /// The main job on the embedded default scene (a bottle-like object, the DEXMART-like
    /// hand, 13 views): the parallel visual grasp with 3 and 4 fingers; writes a report
    /// folder (`report.json` and one sub-folder per grasp).
    Run(run::RunArgs),
    /// Classic and thesis quality indices of given contacts (the JSON of docs/conventions.md, File contracts); with
    /// `--batch`, JSON Lines in, JSON Lines out.
    Quality(quality::QualityArgs),
    /// CLIK manipulation (thesis Ch. 4): `--grasp DIR --task lift|rotate|lift-and-turn|FILE`
    /// moves the reconstructed object of a planned grasp (writes `manipulation.json`,
    /// `manipulation.csv`, `joint_trajectory.json`, plots and `manipulation.glb`); `--scenario
    /// planar-bimanual|hand-sphere|hand-ellipsoid --out DIR` runs a closed-form scenario
    /// (`history.csv`, `summary.json`, plots).
    Manipulate(manipulate::ManipulateArgs),
    /// Plan every object of a dataset manifest (JSON Lines) into a folder, resumably and by
    /// shard (`--shard I/N`, or a Slurm array's or Kubernetes Indexed Job's environment):
    /// one result line per object (`part-*.jsonl`) and a Parquet table; `grasp batch merge
    /// --out DIR` joins the shards into `results.jsonl` and `results.parquet`.
    Batch(batch::BatchArgs),
    /// Regenerate the benchmark report (used by `cargo xtask bench`).
    #[command(hide = true)]
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    // Colour only on a terminal, and never with NO_COLOR set (https://no-color.org).
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let colour = terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    // Log lines as RUST_LOG says (default: warnings), progress events to the progress display.
    let progress = ProgressDisplay::new(if terminal {
        ProgressStyleKind::Bars
    } else {
        ProgressStyleKind::Lines
    });
    let is_progress = |m: &tracing::Metadata<'_>| m.target() == grasp_pipeline::PROGRESS_TARGET;
    let log_filter =
        tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into());
    tracing_subscriber::registry()
        .with(
            tracing_subscriber::fmt::layer()
                .with_writer(progress.log_writer())
                .with_ansi(colour)
                .with_filter(log_filter.and(filter_fn(move |m| !is_progress(m)))),
        )
        .with(progress.with_filter(filter_fn(is_progress)))
        .init();
    let cli = Cli::parse();
    let default = Command::Run(run::RunArgs {
        out: PathBuf::from("grasp-report"),
    });
    let result = match cli.command.as_ref().unwrap_or(&default) {
        Command::Hand(args) => hand::run(args),
        Command::Views(args) => views::run(args),
        Command::Reconstruct(args) => reconstruct::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Run(args) => run::run(args),
        Command::Quality(args) => quality::run(args),
        Command::Batch(args) => batch::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Manipulate(args) => manipulate::run(args),
    };
    match result {
        Ok(outcome) => {
            // A closed pipe (`grasp hand | head -1`) is not an error: the reader has what it
            // wanted.
            if let Err(e) = write_stdout(&outcome.stdout)
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                eprintln!("error: writing the output: {e}");
                return ExitCode::from(EXIT_INPUT_ERROR);
            }
            match outcome.rejected {
                None => ExitCode::SUCCESS,
                Some(why) => {
                    eprintln!("failed: {why}");
                    ExitCode::from(EXIT_NO_GRASP)
                }
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_INPUT_ERROR)
        }
    }
}
