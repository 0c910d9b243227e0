//! The benchmark report (`grasp bench`, `cargo xtask bench`) in quick mode on a temporary
//! directory, and the Chapter 4 manipulation files.

use std::path::Path;

use grasp_bench::{BenchOptions, bench_report};
use grasp_reports::{ManipulationScenario, ManipulationSummary, run_manipulation};

fn png_size(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (img.width(), img.height())
}

#[test]
fn quick_bench_report_has_every_table_and_writes_the_figures() {
    let dir = std::env::temp_dir().join(format!("grasp_bench_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let md = bench_report(
        &dir,
        &BenchOptions {
            quick: true,
            grasp_binary: None,
        },
    )
    .unwrap();
    for heading in [
        "## Table 3.1",
        "### As the thesis ran it",
        "**Which convention reproduces the thesis' pattern**",
        "**k_cm = 1**",
        "| object | Q1 local | Q1 global | Q2 local | Q2 global | Q3 local | Q3 global |",
        "## App. A.3",
        "| egg-like object |",
        "| prism with smooth lateral corners |",
        "## Reconstruction accuracy",
        "| sphere |",
        "## Batch quality",
        "| `q1,q2,q3,force_closure` |",
        "## Timing",
        "| parallel |",
        "| serial |",
        "## Chapter 4",
        "| with tasks |",
        "| without tasks |",
        "Quick run",
    ] {
        assert!(md.contains(heading), "missing '{heading}' in:\n{md}");
    }
    // Quick mode skips k_cm = 0; the bottle row carries numbers (thesis values in brackets).
    assert!(!md.contains("**k_cm = 0**"));
    let ours = &md[md.find("### Ours").expect("the lattice tables")..];
    let bottle = ours
        .lines()
        .find(|l| l.starts_with("| bottle"))
        .expect("a bottle row");
    assert!(bottle.contains("(0.016)"), "{bottle}");
    for fig in [
        "pose_error.png",
        "q3.png",
        "tip_1_3_distance.png",
        "contact_positions.png",
    ] {
        assert!(md.contains(&format!("](bench/{fig})")), "{fig} not linked");
        assert_eq!(png_size(&dir.join("bench").join(fig)), (900, 500));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn planar_bimanual_writes_histories_summary_and_plots() {
    let dir = std::env::temp_dir().join(format!("grasp_manip_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let report = run_manipulation(ManipulationScenario::PlanarBimanual, &dir).unwrap();
    assert_eq!(report.files.len(), 7);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for run in ["with_tasks", "without_tasks"] {
        for key in ["max_pose_error", "max_q3", "min_tip_1_3_distance"] {
            assert!(summary[run][key].is_f64(), "{run}.{key}");
        }
    }
    // The thesis' claims, read back from the file: with tasks q3 stays under π/2 and d13
    // over 0.3 m; without, q3 exceeds π/2 and the tips cross.
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert!(summary["with_tasks"]["max_q3"].as_f64().unwrap() <= half_pi + 1e-3);
    assert!(summary["without_tasks"]["max_q3"].as_f64().unwrap() > half_pi);
    assert!(
        summary["with_tasks"]["min_tip_1_3_distance"]
            .as_f64()
            .unwrap()
            >= 0.3 - 1e-3
    );
    assert!(
        summary["without_tasks"]["min_tip_1_3_distance"]
            .as_f64()
            .unwrap()
            < 0.0
    );
    for csv in ["history.csv", "history_without_tasks.csv"] {
        let text = std::fs::read_to_string(dir.join(csv)).unwrap();
        let header = text.lines().next().unwrap();
        assert!(header.starts_with("t,pose_error,q_a1"), "{header}");
        assert!(header.contains(",q3,tip_1_3_distance,"), "{header}");
        let ManipulationSummary::PlanarBimanual(summary) = &report.summary else {
            panic!("scenario 1 has the planar summary");
        };
        assert_eq!(text.lines().count(), summary.with_tasks.steps + 2);
    }
    for fig in [
        "pose_error.png",
        "q3.png",
        "tip_1_3_distance.png",
        "contact_positions.png",
    ] {
        assert_eq!(png_size(&dir.join(fig)), (900, 500));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hand_sphere_writes_tracking_and_limit_figures() {
    let dir = std::env::temp_dir().join(format!("grasp_manip_hand_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let report = run_manipulation(ManipulationScenario::HandSphere, &dir).unwrap();
    assert_eq!(report.files.len(), 5);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // Tracking error small and limits held with the tasks, at the top level and per run.
    let max_err = summary["max_pose_error"].as_f64().unwrap();
    assert!(max_err.is_finite() && max_err < 0.01, "{max_err}");
    assert_eq!(summary["joint_limits_held"], serde_json::Value::Bool(true));
    assert_eq!(
        summary["with_tasks"]["max_pose_error"].as_f64(),
        Some(max_err)
    );
    assert!(summary["without_tasks"]["min_limit_margin"].is_f64());
    let header = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let header = header.lines().next().unwrap().to_string();
    assert!(
        header.starts_with("t,pose_error,")
            && header.ends_with(",min_limit_margin,closure_residual"),
        "{header}"
    );
    for fig in ["pose_error.png", "limit_margin.png"] {
        assert_eq!(png_size(&dir.join(fig)), (900, 500));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
