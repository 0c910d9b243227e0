//! `grasp hand [--urdf FILE] [--q FILE | --zero | --mid]`: the hand's JSON report
//! ([`HandReport`], docs/conventions.md, File contracts); without `--urdf` the bundled
//! DEXMART-like hand.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use clap::Args;
use grasp_pipeline::PipelineError;
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_reports::HandReport;

use crate::outcome::Outcome;
use grasp_reports::io_err;

/// Arguments of `grasp hand`.
#[derive(Debug, Args)]
pub struct HandArgs {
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

/// The configuration the report is computed at (one of the three).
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
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let map: HashMap<String, f64> =
        serde_json::from_str(&text).map_err(|e| PipelineError::Json {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(hand.configuration_from_map(&map)?)
}

/// Loads the hand and prints its report; values outside a joint's limits are reported as
/// warnings (the kinematics are still computed).
pub fn run(args: &HandArgs) -> Result<Outcome, PipelineError> {
    let mut packages = HashMap::new();
    for p in &args.packages {
        let (name, dir) = p.split_once('=').ok_or_else(|| PipelineError::Usage {
            message: format!("--package expects NAME=DIR, got `{p}`"),
        })?;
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
    }?;
    let q = match (&args.configuration.q, args.configuration.mid) {
        (Some(path), _) => read_q(&hand, path)?,
        (None, true) => hand.mid_configuration(),
        (None, false) => {
            let mut q = vec![0.0; hand.dof()];
            hand.apply_mimic(&mut q);
            q
        }
    };
    let mut report = HandReport::new(&hand, &q)?;
    for (d, &value) in q.iter().enumerate() {
        let joint = hand.dof_joint(d);
        let l = joint.limits;
        if !(l.lower..=l.upper).contains(&value) {
            let w = format!(
                "joint `{}` = {value} is outside its limits [{}, {}]",
                joint.name, l.lower, l.upper
            );
            tracing::warn!("{w}");
            report.warnings.push(w);
        }
    }
    Outcome::json(&report)
}
