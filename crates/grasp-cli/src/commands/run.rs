//! `grasp run [--out DIR]` (also `grasp` alone): the main job on the embedded default scene
//! — the bottle-like object on the table, the DEXMART-like hand, 13 views — with 3 and 4
//! fingers; writes `report.json` ([`RunFile`]) and one folder per grasp, prints one table row
//! per grasp. Exit code 3 when a grasp is not accepted.

use std::path::{Path, PathBuf};

use clap::Args;
use grasp_pipeline::{PipelineError, VisualGraspParams};
use serde::Serialize;

use crate::checks::{check_writable, load_hand, write_text};
use crate::outcome::{Outcome, pretty_json};
use crate::written_grasp::{GraspFile, GraspSource, write_grasp};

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
}

const SCENE: &str = "embedded bottle-like object (12 cm, body radius 3 cm) on a table at z = 0; DEXMART-like hand; 13 views";

/// Plans both grasps, writes the report folder and prints the summary table.
pub fn run(args: &RunArgs) -> Result<Outcome, PipelineError> {
    check_writable(&args.out)?;
    let mesh = triangle_mesh::bottle_like_mesh(64, 64)?;
    let hand = load_hand(None)?;
    let mut grasps = Vec::new();
    let mut failed = Vec::new();
    for fingers in [3, 4] {
        let params = VisualGraspParams {
            fingers,
            ..VisualGraspParams::default()
        };
        let out = args.out.join(format!("grasp_{fingers}_fingers"));
        check_writable(&out)?;
        let file = write_grasp(
            GraspSource::Mesh(&mesh),
            &hand,
            &params,
            &out,
            &format!("bottle-like, {fingers} fingers"),
        )?;
        if !file.accepted() {
            failed.push(format!("{fingers} fingers: {}", file.why()));
        }
        grasps.push(file);
    }
    let report = RunFile {
        scene: SCENE,
        grasps,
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
        "grasp  fingers                        Q1       Q2       Q3     status  total ms\n",
    );
    for g in &report.grasps {
        let status = g.status.as_str();
        let row = match &g.planned {
            Some(p) => format!(
                "{:<6} {:<30} {:<8.4} {:<8.4} {:<6.3} {:<7} {:.1}\n",
                format!("{}f", p.fingers.len()),
                p.fingers.join(","),
                p.quality.q1_min_singular_value,
                p.quality.q2_ellipsoid_volume,
                p.quality.q3_epsilon,
                status,
                p.timing_ms.total,
            ),
            None => format!(
                "{:<6} {:<30} {:<8} {:<8} {:<6} {:<7} -\n",
                "0f", "", "-", "-", "-", status
            ),
        };
        text.push_str(&row);
    }
    text.push_str(&format!("full report: {}", path.display()));
    text
}
