//! Wall-clock timings of a threaded run, per [`Stage`] and in total, in the shape of the
//! report's `timing_ms.{vision, preshape, recon, plan, total}` (docs/conventions.md, File contracts).

use serde::{Deserialize, Serialize};

use crate::Stage;

/// Wall-clock milliseconds per stage and for the whole run.
///
/// A stage's time runs from the start of its own work — its first input, see
/// [`StageContext::start_work`](crate::StageContext::start_work); the start of its thread
/// for a source stage — to its return: the wait for the first input is left out (recon
/// does not count vision and preshape), later waits on channels are in (the planner waits
/// for newer snapshots). `total` runs from before the first thread is spawned to after the
/// last is joined, so `total` ≥ every stage.
///
/// A stage that did not run is `None` and absent from the JSON; serialised, a run of the
/// parallel approach reads `{"vision":…,"preshape":…,"recon":…,"plan":…,"total":…}`.
/// Because stages overlap (recon ∥ plan), the stage times add up to more than `total`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimings {
    /// [`Stage::Vision`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vision: Option<f64>,
    /// [`Stage::Preshape`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preshape: Option<f64>,
    /// [`Stage::Recon`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recon: Option<f64>,
    /// [`Stage::Plan`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<f64>,
    /// [`Stage::Trajectories`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectories: Option<f64>,
    /// [`Stage::Clik`], ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clik: Option<f64>,
    /// The whole run, ms.
    pub total: f64,
}

impl StageTimings {
    /// The time of `stage`, ms, if it ran.
    pub fn get(&self, stage: Stage) -> Option<f64> {
        match stage {
            Stage::Vision => self.vision,
            Stage::Preshape => self.preshape,
            Stage::Recon => self.recon,
            Stage::Plan => self.plan,
            Stage::Trajectories => self.trajectories,
            Stage::Clik => self.clik,
        }
    }

    /// Sets the time of `stage`, ms.
    pub fn set(&mut self, stage: Stage, ms: f64) {
        let slot = match stage {
            Stage::Vision => &mut self.vision,
            Stage::Preshape => &mut self.preshape,
            Stage::Recon => &mut self.recon,
            Stage::Plan => &mut self.plan,
            Stage::Trajectories => &mut self.trajectories,
            Stage::Clik => &mut self.clik,
        };
        *slot = Some(ms);
    }

    /// The longest stage time, ms (0 when none ran).
    pub fn max_stage(&self) -> f64 {
        Stage::ALL
            .iter()
            .filter_map(|&s| self.get(s))
            .fold(0.0, f64::max)
    }
}

/// When one stage ran, ms after the start of the run (shows the overlap of the parallel
/// approach: recon and plan side by side). `start_ms ≤ work_start_ms ≤ end_ms`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StageSpan {
    /// The stage.
    pub stage: Stage,
    /// Its thread started, ms.
    pub start_ms: f64,
    /// Its own work started: its first input arrived
    /// ([`StageContext::start_work`](crate::StageContext::start_work)), ms.
    pub work_start_ms: f64,
    /// It returned, ms.
    pub end_ms: f64,
}

impl StageSpan {
    /// The stage's time in [`StageTimings`]: from the start of its work to its return, ms.
    pub fn work_ms(&self) -> f64 {
        self.end_ms - self.work_start_ms
    }
}
