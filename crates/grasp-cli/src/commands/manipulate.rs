//! `grasp manipulate --scenario NAME --out DIR`: a CLIK manipulation scenario of Chapter 4
//! (`planar-bimanual`, the case study of Sec. 4.5; `hand-sphere`; `hand-ellipsoid`), run and
//! written by grasp-reports' [`run_manipulation`]; prints the summary and the files.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use grasp_pipeline::PipelineError;
use grasp_reports::{ManipulationScenario, ManipulationSummary, run_manipulation};
use serde::Serialize;

use crate::outcome::Outcome;

/// `--scenario`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
    /// The thesis' case study (Sec. 4.5): two planar grippers and a bar.
    PlanarBimanual,
    /// The DEXMART-like hand holding a sphere.
    HandSphere,
    /// The DEXMART-like hand holding an ellipsoid.
    HandEllipsoid,
}

impl From<ScenarioArg> for ManipulationScenario {
    fn from(s: ScenarioArg) -> Self {
        match s {
            ScenarioArg::PlanarBimanual => ManipulationScenario::PlanarBimanual,
            ScenarioArg::HandSphere => ManipulationScenario::HandSphere,
            ScenarioArg::HandEllipsoid => ManipulationScenario::HandEllipsoid,
        }
    }
}

/// Arguments of `grasp manipulate`.
#[derive(Debug, Args)]
pub struct ManipulateArgs {
    /// The scenario.
    #[arg(long, value_enum)]
    scenario: ScenarioArg,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// What `grasp manipulate` prints.
#[derive(Debug, Serialize)]
struct ManipulateSummary<'a> {
    scenario: &'static str,
    summary: &'a ManipulationSummary,
    files: Vec<String>,
}

/// Runs the scenario and writes its files.
pub fn run(args: &ManipulateArgs) -> Result<Outcome, PipelineError> {
    let scenario = ManipulationScenario::from(args.scenario);
    let report = run_manipulation(scenario, &args.out)?;
    Outcome::json(&ManipulateSummary {
        scenario: scenario.name(),
        summary: &report.summary,
        files: report
            .files
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
    })
}
