//! `grasp run [--out DIR]` (also `grasp` alone): the main job on the embedded default scene
//! — the bottle-like object on the table, the DEXMART-like hand, 13 views — with 3 and 4
//! fingers, each accepted grasp then manipulated (the default task of
//! [`HeldManipulationParams`]: lift by 5 mm with the fingers); writes
//! `report.json` ([`RunFile`]) and one folder per grasp (its `manipulation/` inside), prints
//! one table row per grasp. Exit code 3 when a grasp is not accepted or its manipulation
//! fails.

use std::path::{Path, PathBuf};

use clap::Args;
use grasp_pipeline::{PipelineError, VisualGraspParams};
use grasp_reports::{
    HeldManipulationFile, HeldManipulationParams, PlannedGraspFolder, manipulate_planned_grasp,
    write_held_manipulation,
};
use serde::Serialize;

use grasp_reports::{
    GraspFile, GraspSource, check_writable, load_hand, pretty_json, write_grasp, write_text,
};

use crate::outcome::Outcome;

/// Arguments of `grasp run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Output folder.
    #[arg(long, default_value = "grasp-report")]
    pub out: PathBuf,
}

/// The content of `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunFile {
    scene: &'static str,
    grasps: Vec<GraspFile>,
    /// The manipulation of each grasp, `grasps` order (`null` when the grasp failed).
    manipulations: Vec<Option<HeldManipulationFile>>,
}

const SCENE: &str = "embedded bottle-like object (12 cm, body radius 3 cm) on a table at z = 0; DEXMART-like hand; 13 views";

/// Plans both grasps, writes the report folder and prints the summary table.
pub fn run(args: &RunArgs) -> Result<Outcome, PipelineError> {
    check_writable("--out", &args.out)?;
    let mesh = triangle_mesh::bottle_like_mesh(64, 64)?;
    let hand = load_hand(None)?;
    let mut grasps = Vec::new();
    let mut manipulations = Vec::new();
    let mut failed = Vec::new();
    for fingers in [3, 4] {
        let params = VisualGraspParams {
            fingers,
            ..VisualGraspParams::default()
        };
        let out = args.out.join(format!("grasp_{fingers}_fingers"));
        check_writable("--out", &out)?;
        let file = write_grasp(
            GraspSource::Mesh(&mesh),
            &hand,
            &params,
            &out,
            &format!("bottle-like, {fingers} fingers"),
        )?;
        let manipulation = if file.accepted() {
            let folder = PlannedGraspFolder::load(&out)?;
            let run = manipulate_planned_grasp(&folder, &hand, &HeldManipulationParams::default())?;
            write_held_manipulation(&run, &hand, &out.join("manipulation"))?;
            if !run.accepted() {
                failed.push(format!("{fingers} fingers: manipulation: {}", run.why()));
            }
            Some(run.file)
        } else {
            failed.push(format!("{fingers} fingers: {}", file.why()));
            None
        };
        grasps.push(file);
        manipulations.push(manipulation);
    }
    let report = RunFile {
        scene: SCENE,
        grasps,
        manipulations,
    };
    let path = args.out.join("report.json");
    write_text(&path, &pretty_json(&report)?)?;
    Ok(Outcome {
        stdout: summary_table(&report, &path),
        rejected: (!failed.is_empty()).then(|| failed.join("; ")),
    })
}

/// The human summary: one table row per grasp.
fn summary_table(report: &RunFile, path: &Path) -> String {
    let mut text = String::from(
        "grasp  fingers                        Q1       Q2       Q3     status  total ms  \
         manipulation  max pose error\n",
    );
    for (g, m) in report.grasps.iter().zip(&report.manipulations) {
        let status = g.status.as_str();
        let (m_status, m_error) = match m {
            Some(m) => (
                m.status.as_str(),
                m.summary
                    .map_or("-".to_string(), |s| format!("{:.1e}", s.max_pose_error)),
            ),
            None => ("-", "-".to_string()),
        };
        let row = match &g.planned {
            Some(p) => format!(
                "{:<6} {:<30} {:<8.4} {:<8.4} {:<6.3} {:<7} {:<9.1} {:<13} {}\n",
                format!("{}f", p.fingers.len()),
                p.fingers.join(","),
                p.quality.q1_min_singular_value,
                p.quality.q2_ellipsoid_volume,
                p.quality.q3_epsilon,
                status,
                p.timing_ms.total,
                m_status,
                m_error,
            ),
            None => format!(
                "{:<6} {:<30} {:<8} {:<8} {:<6} {:<7} {:<9} {:<13} -\n",
                "0f", "", "-", "-", "-", status, "-", "-"
            ),
        };
        text.push_str(&row);
    }
    text.push_str(&format!("full report: {}", path.display()));
    text
}
