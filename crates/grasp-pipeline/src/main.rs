//! The `grasp` command-line tool.
//!
//! `grasp hand [--urdf FILE] [--q FILE | --zero | --mid]` prints the hand's JSON report
//! (design.md §4); without `--urdf` it reports the bundled DEXMART-like hand.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::{HandReport, PipelineError};

/// floatgrasp: visual grasp planning and manipulation with a multi-fingered hand.
#[derive(Debug, Parser)]
#[command(name = "grasp", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load a hand and print fingers, joints, limits, fingertip poses and Jacobians as JSON.
    Hand(HandArgs),
}

#[derive(Debug, Args)]
struct HandArgs {
    /// URDF file (default: the bundled DEXMART-like hand).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Palm link (the base frame); default: the URDF root.
    #[arg(long)]
    palm: Option<String>,
    /// Fingertip links, comma separated; default: found automatically.
    #[arg(long, value_delimiter = ',')]
    tips: Option<Vec<String>>,
    /// `package://NAME` mapping, `NAME=DIR` (repeatable).
    #[arg(long = "package", value_name = "NAME=DIR")]
    packages: Vec<String>,
    #[command(flatten)]
    configuration: ConfigurationArgs,
}

#[derive(Debug, Args)]
#[group(multiple = false)]
struct ConfigurationArgs {
    /// JSON object mapping joint names to values (rad or m); omitted joints are 0, omitted
    /// mimic joints follow their masters.
    #[arg(long, value_name = "FILE")]
    q: Option<PathBuf>,
    /// Every joint at 0 (the default).
    #[arg(long)]
    zero: bool,
    /// Every joint at the middle of its range.
    #[arg(long)]
    mid: bool,
}

fn read_q(hand: &Hand, path: &Path) -> Result<Vec<f64>, PipelineError> {
    let text = std::fs::read_to_string(path).map_err(|source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let map: HashMap<String, f64> =
        serde_json::from_str(&text).map_err(|e| PipelineError::Json {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(hand.configuration_from_map(&map)?)
}

fn hand_command(args: &HandArgs) -> Result<String, String> {
    let mut packages = HashMap::new();
    for p in &args.packages {
        let (name, dir) = p
            .split_once('=')
            .ok_or_else(|| format!("--package expects NAME=DIR, got `{p}`"))?;
        packages.insert(name.to_string(), PathBuf::from(dir));
    }
    let options = HandOptions {
        palm_link: args.palm.clone(),
        tip_links: args.tips.clone(),
        packages,
        base_dir: None,
    };
    let hand = match &args.urdf {
        Some(path) => Hand::from_urdf_file(path, &options),
        None => Hand::from_urdf_str(grasp_pipeline::hand_model::DEXMART_LIKE_URDF, &options),
    }
    .map_err(|e| e.to_string())?;
    let q = match (&args.configuration.q, args.configuration.mid) {
        (Some(path), _) => read_q(&hand, path).map_err(|e| e.to_string())?,
        (None, true) => hand.mid_configuration(),
        (None, false) => {
            let mut q = vec![0.0; hand.dof()];
            hand.apply_mimic(&mut q);
            q
        }
    };
    let report = HandReport::new(&hand, &q).map_err(|e| e.to_string())?;
    serde_json::to_string_pretty(&report).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Hand(args) => hand_command(args),
    };
    match result {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
