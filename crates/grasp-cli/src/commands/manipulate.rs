//! `grasp manipulate`: CLIK manipulation (thesis Ch. 4).
//!
//! - `--grasp DIR --task lift|rotate|lift-and-turn|FILE`: the hand of a planned grasp (a
//!   `grasp plan` output folder, or a `grasp run` grasp folder) moves the reconstructed
//!   object (grasp-reports' [`manipulate_planned_grasp`]); writes `manipulation.json`,
//!   `manipulation.csv`, `joint_trajectory.json` and plots into `--out` (default
//!   `DIR/manipulation`); exit 3 when the task fails.
//! - `--scenario NAME --out DIR`: a closed-form scenario (`planar-bimanual`, the case study
//!   of Sec. 4.5; `hand-sphere`; `hand-ellipsoid`), run and written by grasp-reports'
//!   [`run_manipulation`].

use std::path::{Path, PathBuf};

use clap::{ArgGroup, Args, ValueEnum};
use grasp_pipeline::PipelineError;
use grasp_pipeline::hand_model::Hand;
use grasp_reports::{
    HeldManipulation, HeldManipulationParams, HoldContacts, ManipulationScenario,
    ManipulationSummary, ManipulationTask, PlannedGraspFolder, manipulate_planned_grasp,
    run_manipulation, write_held_manipulation,
};
use serde::Serialize;

use crate::outcome::Outcome;
use grasp_reports::{check_writable, load_hand};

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

/// `--contacts`.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum ContactsArg {
    HardFinger,
    Sliding,
}

/// Arguments of `grasp manipulate`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("what").required(true).args(["scenario", "grasp"])))]
pub struct ManipulateArgs {
    /// A closed-form scenario (needs --out).
    #[arg(long, value_enum)]
    scenario: Option<ScenarioArg>,
    /// A planned grasp's folder (`grasp plan --out`, or `grasp run`'s grasp_N_fingers):
    /// its hand moves the reconstructed object.
    #[arg(long, value_name = "DIR")]
    grasp: Option<PathBuf>,
    /// With --grasp: `lift` (by --height), `rotate` (by --angle-deg about --axis),
    /// `lift-and-turn` (both), or a path file: CSV `t,x,y,z,qw,qx,qy,qz` (s, m, unit
    /// quaternion; world frame, relative to the grasped pose, the first row 0,0,0,0,1,0,0,0)
    /// or the same samples as JSON (`[{"t", "displacement", "rotation_wxyz"}]`).
    #[arg(long, default_value = "lift", value_name = "TASK|FILE")]
    task: String,
    /// Lift height (m). The palm stays where it grasped: the fingers alone move the object
    /// (in-hand manipulation, as in the thesis' Ch. 4), so a few centimetres at most.
    #[arg(long, default_value_t = 0.01)]
    height: f64,
    /// Rotation axis in world: x, y, z or X,Y,Z (through the object's centre of mass).
    #[arg(long, default_value = "z")]
    axis: String,
    /// Rotation angle (degrees).
    #[arg(long, default_value_t = 20.0)]
    angle_deg: f64,
    /// Duration of each motion segment (s).
    #[arg(long, default_value_t = 2.0)]
    segment_duration: f64,
    /// How the fingertips hold the object: `hard-finger` (each contact keeps its point of
    /// the object) or `sliding` (contacts may slide over the reconstructed surface for the
    /// null-space tasks, re-fitted patch by patch, held near their planned points).
    #[arg(long, value_enum, default_value = "hard-finger")]
    contacts: ContactsArg,
    /// The hand's URDF when the grasp was not planned with the built-in DEXMART-like hand.
    #[arg(long)]
    hand: Option<PathBuf>,
    /// Output folder (with --grasp, default DIR/manipulation).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// What `grasp manipulate --scenario` prints.
#[derive(Debug, Serialize)]
struct ManipulateSummary<'a> {
    scenario: &'static str,
    summary: &'a ManipulationSummary,
    files: Vec<String>,
}

/// What `grasp manipulate --grasp` prints.
#[derive(Debug, Serialize)]
struct HeldSummary<'a> {
    task: &'static str,
    status: &'static str,
    reasons: &'a [grasp_reports::ManipulationReason],
    summary: &'a Option<grasp_reports::HeldManipulationSummary>,
    files: Vec<String>,
}

fn usage(message: String) -> PipelineError {
    PipelineError::Usage { message }
}

/// `--axis`: a named axis or three numbers.
fn parse_axis(text: &str) -> Result<[f64; 3], PipelineError> {
    let axis = match text.trim().to_ascii_lowercase().as_str() {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        other => {
            let v: Vec<f64> = other
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    usage(format!(
                        "--axis {text}: give x, y, z or three numbers X,Y,Z"
                    ))
                })?;
            if v.len() != 3 {
                return Err(usage(format!("--axis {text}: give three numbers X,Y,Z")));
            }
            [v[0], v[1], v[2]]
        }
    };
    let n = axis.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(n.is_finite() && n > 1e-9) {
        return Err(usage(format!("--axis {text}: a finite, non-zero axis")));
    }
    Ok(axis)
}

/// The task of the flags: a name, or a path file.
pub fn task_from_args(
    task: &str,
    height: f64,
    axis: &str,
    angle_deg: f64,
) -> Result<ManipulationTask, PipelineError> {
    if !(height.is_finite() && height.abs() <= 0.5) {
        return Err(usage(format!(
            "--height {height}: a lift of at most 0.5 m either way (m, not mm)"
        )));
    }
    if !(angle_deg.is_finite() && angle_deg.abs() <= 180.0) {
        return Err(usage(format!(
            "--angle-deg {angle_deg}: at most 180 degrees either way"
        )));
    }
    let angle = angle_deg.to_radians();
    Ok(match task {
        "lift" => ManipulationTask::Lift { height },
        "rotate" => ManipulationTask::Rotate {
            axis: parse_axis(axis)?,
            angle,
        },
        "lift-and-turn" => ManipulationTask::LiftAndTurn {
            height,
            axis: parse_axis(axis)?,
            angle,
        },
        file => {
            let path = Path::new(file);
            if !path.is_file() {
                return Err(usage(format!(
                    "--task {file}: neither lift, rotate, lift-and-turn nor a path file"
                )));
            }
            ManipulationTask::from_file(path)?
        }
    })
}

/// Runs the scenario, or the task on the planned grasp, and writes the files.
pub fn run(args: &ManipulateArgs) -> Result<Outcome, PipelineError> {
    let Some(dir) = &args.grasp else {
        let scenario = ManipulationScenario::from(args.scenario.expect("clap: one of the group"));
        let out = args
            .out
            .as_ref()
            .ok_or_else(|| usage("--scenario needs --out DIR".into()))?;
        check_writable("--out", out)?;
        let report = run_manipulation(scenario, out)?;
        return Outcome::json(&ManipulateSummary {
            scenario: scenario.name(),
            summary: &report.summary,
            files: report
                .files
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        });
    };
    if !(args.segment_duration.is_finite() && args.segment_duration > 0.0) {
        return Err(usage(format!(
            "--segment-duration {}: must be > 0 s",
            args.segment_duration
        )));
    }
    let task = task_from_args(&args.task, args.height, &args.axis, args.angle_deg)?;
    let out = args.out.clone().unwrap_or_else(|| dir.join("manipulation"));
    check_writable("--out", &out)?;
    let folder = PlannedGraspFolder::load(dir)?;
    let hand = load_hand(args.hand.as_deref())?;
    let params = HeldManipulationParams {
        task,
        segment_duration: args.segment_duration,
        contacts: match args.contacts {
            ContactsArg::HardFinger => HoldContacts::HardFinger,
            ContactsArg::Sliding => HoldContacts::Sliding,
        },
        ..HeldManipulationParams::default()
    };
    let run = manipulate_planned_grasp(&folder, &hand, &params)?;
    held_outcome(&run, &hand, &out)
}

/// Writes a held manipulation into `out` and says how it went (exit 3 when it failed).
pub fn held_outcome(
    run: &HeldManipulation,
    hand: &Hand,
    out: &Path,
) -> Result<Outcome, PipelineError> {
    let files = write_held_manipulation(run, hand, out)?;
    let mut outcome = Outcome::json(&HeldSummary {
        task: run.file.task.name(),
        status: run.file.status.as_str(),
        reasons: &run.file.reasons,
        summary: &run.file.summary,
        files: files.iter().map(|p| p.display().to_string()).collect(),
    })?;
    if !run.accepted() {
        outcome.rejected = Some(format!("manipulation failed: {}", run.why()));
    }
    Ok(outcome)
}
