//! The stages of the visual grasp (thesis Fig. 3.1 and Sec. 3.1): the names under which a
//! threaded run reports its errors, timings and tracing spans.

use std::fmt;

use serde::{Deserialize, Serialize};

/// One stage of the pipeline, in data-flow order: vision → preshape → recon ⇄ plan →
/// trajectories → clik.
///
/// `Display` (and serde) give the lower-case names used in reports and logs: `vision`,
/// `preshape`, `recon`, `plan`, `trajectories`, `clik` — the keys of `timing_ms` in
/// `grasp.json` (docs/conventions.md, File contracts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Silhouettes, bounding boxes and the centre estimate (Sec. 3.2.1–3.2.2).
    Vision,
    /// Bounding-box polyhedron → enlarged ellipsoid → initial grasp (Sec. 3.2.3).
    Preshape,
    /// The elastic reticulum shrinking onto the visual hull (Sec. 3.3).
    Recon,
    /// The grasp planner on the surface snapshots (Sec. 3.4, or 3.6 for the serial approach).
    Plan,
    /// Fingertip and joint trajectories to the grasp (Sec. 3.5).
    Trajectories,
    /// Closed-loop inverse kinematics of the manipulation (Chapter 4).
    Clik,
}

impl Stage {
    /// Every stage, in data-flow order.
    pub const ALL: [Stage; 6] = [
        Stage::Vision,
        Stage::Preshape,
        Stage::Recon,
        Stage::Plan,
        Stage::Trajectories,
        Stage::Clik,
    ];

    /// The stage's report name (`"vision"`, …, `"clik"`).
    pub const fn name(self) -> &'static str {
        match self {
            Stage::Vision => "vision",
            Stage::Preshape => "preshape",
            Stage::Recon => "recon",
            Stage::Plan => "plan",
            Stage::Trajectories => "trajectories",
            Stage::Clik => "clik",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
