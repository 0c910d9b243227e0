//! The manipulation scenarios of Chapter 4 as files: `history.csv`, `summary.json` and the
//! PNG plots of Figs. 4.5–4.7 (the `grasp manipulate` command and `cargo xtask bench`).
//!
//! **Scenario 1** (`planar-bimanual`, the thesis' case study of Sec. 4.5): the two planar
//! grippers holding the bar, run with and without the three secondary tasks (eq. (4.13)):
//! `history.csv` is the run with the tasks, `history_without_tasks.csv` the run without
//! (columns of [`History::write_csv`]); `summary.json` is clik's [`Summary`]
//! (`with_tasks.{max_pose_error, max_q3, min_tip_1_3_distance, …}`, the same under
//! `without_tasks`, the largest pose-error difference and the DOF counts). Plots (time in s
//! on the horizontal axis, both runs on each):
//! - `pose_error.png`: the mean planar pose error `‖e_o‖` (m and rad combined, Fig. 4.5);
//! - `q3.png`: joint `q₃` (rad) with the bound `π/2` (Fig. 4.6);
//! - `tip_1_3_distance.png`: the signed distance `d₁₃` (m) along the bar with the bound 0.3 m;
//! - `contact_positions.png`: the four contacts along the bar (m, object frame): the
//!   sliding `ξ₁`, `ξ₃` of both runs, the fixed hard-finger `ξ₂`, `ξ₄`, and the midpoint of
//!   contacts 2 and 4 that task (c) draws the sliding ones to (Fig. 4.7 right).
//!
//! **Scenario 2** (`hand-sphere`, `hand-ellipsoid`, beyond the thesis): the DEXMART-like hand
//! holding a 2.5 cm sphere with 3 fingers or a (3.0, 2.5, 2.2) cm ellipsoid with 4, translated
//! and rotated (clik's `hand_object` presets), with joint-limit and manipulability tasks, run
//! with and without them: `history.csv` / `history_without_tasks.csv` (columns of
//! [`HandHistory::write_csv`]), `summary.json` (clik's [`HandScenarioSummary`]: the tracking
//! error and whether the limits held, at the top level for the run with the tasks, and per
//! run), `pose_error.png` (the largest `‖e_oi‖` over the fingers) and `limit_margin.png` (the
//! smallest joint-to-limit distance, rad, with the 0 line).

use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use clik_scenarios::hand_object::{
    HandHistory, HandScenarioParams, HandScenarioRun, HandScenarioSummary, run_hand_scenario,
};
use clik_scenarios::planar_bimanual::{
    History, PlanarBimanualParams, ScenarioRun, Summary, XI1, XI3, run_planar_bimanual,
};
use serde::Serialize;

use crate::plots::{BLUE_RGB, GREEN_RGB, LineDash, LinePlot, ORANGE_RGB, PlotSeries, RED_RGB};
use grasp_pipeline::PipelineError;

/// Width and height (pixels) of the Chapter 4 plots.
const PLOT_SIZE: (u32, u32) = (900, 500);

/// The bound of secondary task (b), `d₁₃ ≥ 0.3 m` (Sec. 4.5).
const TIP_DISTANCE_BOUND: f64 = 0.3;

/// A manipulation scenario of Chapter 4 (the `--scenario` of `grasp manipulate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ManipulationScenario {
    /// The thesis' case study (Sec. 4.5): two planar grippers and a bar.
    PlanarBimanual,
    /// The DEXMART-like hand holding a sphere (beyond the thesis).
    HandSphere,
    /// The DEXMART-like hand holding an ellipsoid (beyond the thesis).
    HandEllipsoid,
}

impl ManipulationScenario {
    /// Every scenario, in the order of the docs.
    pub const ALL: [ManipulationScenario; 3] = [
        ManipulationScenario::PlanarBimanual,
        ManipulationScenario::HandSphere,
        ManipulationScenario::HandEllipsoid,
    ];

    /// The command-line name (`planar-bimanual`, `hand-sphere`, `hand-ellipsoid`).
    pub fn name(self) -> &'static str {
        match self {
            ManipulationScenario::PlanarBimanual => "planar-bimanual",
            ManipulationScenario::HandSphere => "hand-sphere",
            ManipulationScenario::HandEllipsoid => "hand-ellipsoid",
        }
    }
}

impl fmt::Display for ManipulationScenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ManipulationScenario {
    type Err = PipelineError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| PipelineError::Usage {
                message: format!(
                    "unknown scenario '{s}' (expected one of: planar-bimanual, hand-sphere, \
                     hand-ellipsoid)"
                ),
            })
    }
}

/// The content of `summary.json`: clik's summary of the scenario run (serialised as is).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ManipulationSummary {
    /// Scenario 1: both runs of the planar case study.
    PlanarBimanual(Summary),
    /// Scenario 2: tracking and limit figures of the hand scenario.
    Hand(HandScenarioSummary),
}

/// What [`run_manipulation`] produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ManipulationReport {
    /// The scenario run.
    pub scenario: ManipulationScenario,
    /// The summary written to `summary.json`.
    pub summary: ManipulationSummary,
    /// Every file written, in writing order.
    pub files: Vec<PathBuf>,
}

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn write_csv(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), clik_scenarios::ScenarioError>,
) -> Result<(), PipelineError> {
    let file = fs::File::create(path).map_err(io_err(path))?;
    let mut w = BufWriter::new(file);
    write(&mut w)?;
    std::io::Write::flush(&mut w).map_err(io_err(path))
}

pub(crate) fn write_summary(summary: &impl Serialize, path: &Path) -> Result<(), PipelineError> {
    let json = serde_json::to_string_pretty(summary).map_err(|e| PipelineError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    fs::write(path, json + "\n").map_err(io_err(path))
}

fn series(
    label: &str,
    history: &History,
    rgb: (u8, u8, u8),
    f: impl Fn(usize) -> f64,
) -> PlotSeries {
    PlotSeries {
        label: label.to_string(),
        points: history
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| (r.t, f(i)))
            .collect(),
        rgb,
        dash: LineDash::Solid,
    }
}

/// Writes the four PNGs of Figs. 4.5–4.7 for a scenario-1 run into `dir` (module doc) and
/// returns their paths.
///
/// # Errors
/// [`PipelineError::Io`] when the directory or a file cannot be written.
pub fn write_planar_bimanual_plots(
    run: &ScenarioRun,
    dir: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let (w, wo) = (&run.with_tasks, &run.without_tasks);
    // The run without the tasks first, the run with them dashed on top: where the two are
    // equal (the tasks act in the null space of the pose task) both stay visible.
    let both = |label: &str, f: &dyn Fn(&History, usize) -> f64| {
        vec![
            series(&format!("{label}, without tasks"), wo, ORANGE_RGB, |i| {
                f(wo, i)
            }),
            PlotSeries {
                dash: LineDash::Dashed,
                ..series(&format!("{label}, with tasks (dashed)"), w, BLUE_RGB, |i| {
                    f(w, i)
                })
            },
        ]
    };
    let midpoint = |h: &History, i: usize| {
        let r = &h.rows[i];
        r.x[XI1] - r.contact_offsets[0]
    };
    let mut contacts = both("ξ₁", &|h, i| h.rows[i].x[XI1]);
    contacts.extend([
        series("ξ₃, with tasks", w, GREEN_RGB, |i| w.rows[i].x[XI3]),
        series("ξ₃, without tasks", wo, RED_RGB, |i| wo.rows[i].x[XI3]),
        series("midpoint of contacts 2 and 4", w, (120, 120, 120), |i| {
            midpoint(w, i)
        }),
    ]);
    // The hard-finger contacts 2 and 4 hold the bar from below and do not slide.
    let [xi2, xi4] = run.hard_contacts;
    contacts.extend([
        PlotSeries {
            dash: LineDash::Dashed,
            ..series("ξ₂ (hard finger, fixed)", w, (90, 90, 90), |_| xi2)
        },
        PlotSeries {
            dash: LineDash::Dashed,
            ..series("ξ₄ (hard finger, fixed)", w, (160, 160, 160), |_| xi4)
        },
    ]);
    let plots = [
        (
            "pose_error.png",
            LinePlot {
                title: "Object pose error (Fig. 4.5)".into(),
                x_label: "t (s)".into(),
                y_label: "mean ‖e_o‖ (m, rad)".into(),
                series: both("‖e_o‖", &|h, i| h.rows[i].pose_error),
                reference_lines: vec![],
            },
        ),
        (
            "q3.png",
            LinePlot {
                title: "Joint q3 of gripper A (Fig. 4.6)".into(),
                x_label: "t (s)".into(),
                y_label: "q3 (rad)".into(),
                series: both("q3", &|h, i| h.rows[i].q3),
                reference_lines: vec![(FRAC_PI_2, "bound π/2".into())],
            },
        ),
        (
            "tip_1_3_distance.png",
            LinePlot {
                title: "Signed tip 1 – tip 3 distance along the bar".into(),
                x_label: "t (s)".into(),
                y_label: "d13 (m)".into(),
                series: both("d13", &|h, i| h.rows[i].tip_1_3_distance),
                reference_lines: vec![(TIP_DISTANCE_BOUND, "bound 0.3 m".into())],
            },
        ),
        (
            "contact_positions.png",
            LinePlot {
                title: "Sliding contacts along the bar (Fig. 4.7)".into(),
                x_label: "t (s)".into(),
                y_label: "x along the bar (m)".into(),
                series: contacts,
                reference_lines: vec![],
            },
        ),
    ];
    let mut files = Vec::with_capacity(plots.len());
    for (name, plot) in plots {
        let path = dir.join(name);
        plot.write_png(&path, PLOT_SIZE.0, PLOT_SIZE.1)?;
        files.push(path);
    }
    Ok(files)
}

/// Writes a scenario-1 run's histories, summary and plots into `out` (module doc).
///
/// # Errors
/// [`PipelineError::Io`] when a file cannot be written.
pub fn write_planar_bimanual(run: &ScenarioRun, out: &Path) -> Result<Vec<PathBuf>, PipelineError> {
    fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = Vec::new();
    for (name, history) in [
        ("history.csv", &run.with_tasks),
        ("history_without_tasks.csv", &run.without_tasks),
    ] {
        let path = out.join(name);
        write_csv(&path, |w| history.write_csv(w))?;
        files.push(path);
    }
    let path = out.join("summary.json");
    write_summary(&run.summary, &path)?;
    files.push(path);
    files.extend(write_planar_bimanual_plots(run, out)?);
    Ok(files)
}

fn hand_series(
    label: &str,
    h: &HandHistory,
    rgb: (u8, u8, u8),
    f: fn(&clik_scenarios::hand_object::HandHistoryRow) -> f64,
) -> PlotSeries {
    PlotSeries {
        label: label.to_string(),
        points: h.rows.iter().map(|r| (r.t, f(r))).collect(),
        rgb,
        dash: LineDash::Solid,
    }
}

/// Writes a scenario-2 run's histories, summary and plots into `out` (module doc).
///
/// # Errors
/// [`PipelineError::Io`] when a file cannot be written.
pub fn write_hand_scenario(
    run: &HandScenarioRun,
    title: &str,
    out: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = Vec::new();
    for (name, history) in [
        ("history.csv", &run.with_tasks),
        ("history_without_tasks.csv", &run.without_tasks),
    ] {
        let path = out.join(name);
        write_csv(&path, |w| history.write_csv(w))?;
        files.push(path);
    }
    let path = out.join("summary.json");
    write_summary(&run.summary, &path)?;
    files.push(path);
    let (w, wo) = (&run.with_tasks, &run.without_tasks);
    let plots = [
        (
            "pose_error.png",
            LinePlot {
                title: format!("{title}: object pose error"),
                x_label: "t (s)".into(),
                y_label: "max ‖e_oi‖ (m, rad)".into(),
                series: vec![
                    hand_series("without tasks", wo, ORANGE_RGB, |r| r.pose_error),
                    PlotSeries {
                        dash: LineDash::Dashed,
                        ..hand_series("with tasks (dashed)", w, BLUE_RGB, |r| r.pose_error)
                    },
                ],
                reference_lines: vec![],
            },
        ),
        (
            "limit_margin.png",
            LinePlot {
                title: format!("{title}: smallest joint-limit margin"),
                x_label: "t (s)".into(),
                y_label: "margin (rad)".into(),
                series: vec![
                    hand_series("with tasks", w, BLUE_RGB, |r| r.min_limit_margin),
                    hand_series("without tasks", wo, ORANGE_RGB, |r| r.min_limit_margin),
                ],
                reference_lines: vec![(0.0, "limit".into())],
            },
        ),
    ];
    for (name, plot) in plots {
        let path = out.join(name);
        plot.write_png(&path, PLOT_SIZE.0, PLOT_SIZE.1)?;
        files.push(path);
    }
    Ok(files)
}

/// Runs scenario `s` with its default parameters and writes its files into `out` (module
/// doc).
///
/// # Errors
/// [`PipelineError::Clik`] when the scenario fails; [`PipelineError::Io`] when a file cannot
/// be written.
pub fn run_manipulation(
    s: ManipulationScenario,
    out: &Path,
) -> Result<ManipulationReport, PipelineError> {
    match s {
        ManipulationScenario::PlanarBimanual => {
            let run = run_planar_bimanual(&PlanarBimanualParams::default())?;
            let files = write_planar_bimanual(&run, out)?;
            Ok(ManipulationReport {
                scenario: s,
                summary: ManipulationSummary::PlanarBimanual(run.summary),
                files,
            })
        }
        ManipulationScenario::HandSphere | ManipulationScenario::HandEllipsoid => {
            let (params, title) = if s == ManipulationScenario::HandSphere {
                (HandScenarioParams::sphere(3), "Sphere, 3 fingers")
            } else {
                (HandScenarioParams::ellipsoid(4), "Ellipsoid, 4 fingers")
            };
            let run = run_hand_scenario(&params)?;
            let files = write_hand_scenario(&run, title, out)?;
            Ok(ManipulationReport {
                scenario: s,
                summary: ManipulationSummary::Hand(run.summary),
                files,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_names_round_trip_and_unknown_names_are_usage_errors() {
        for s in ManipulationScenario::ALL {
            assert_eq!(s.name().parse::<ManipulationScenario>().unwrap(), s);
            assert_eq!(s.to_string(), s.name());
        }
        let e = "planar".parse::<ManipulationScenario>().unwrap_err();
        assert!(
            matches!(e, PipelineError::Usage { ref message } if message.contains("planar-bimanual"))
        );
    }
}
