//! The iterated local search that ends an index-driven plan (beyond the thesis):
//! [`LocalPlanner::iterate_index`], its parameters and its report.
//!
//! Steepest ascent on the 2-ring contour, and the final pass with contours twice as wide
//! ([`LocalPlanner::polish_index`]), stop at the first maximum they meet, and on the
//! bottle the index surface has many shallow ones: which one is met depends on the step
//! size (the step-size table of `docs/bench.md`). An *iterated local search* (Lourenço,
//! Martin and Stützle, "Iterated Local Search", 2003) leaves such a maximum on purpose and
//! climbs again; the steps are listed on [`LocalPlanner::iterate_index`].

use grasp_core::{GraspQualityIndex, SurfaceGrid};

use super::{LocalPlanner, LocalRule, raises};
use crate::contour::rings_of;
use crate::error::PlannerError;

/// Parameters of [`LocalPlanner::iterate_index`]; rings count reticulum neighbour rings
/// (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct IteratedSearchParams {
    /// How far a kick reaches, as a multiple of
    /// [`contour_rings`](super::LocalPlannerParams::contour_rings): a kick moves one finger
    /// to a point more than 2 × and at most `kick_reach` × `contour_rings` rings away
    /// (default 3: 5 or 6 rings on the thesis' 2-ring contour). At least 3.
    pub kick_reach: usize,
    /// Kicks re-climbed per round: those whose kicked grasp scores highest (default 8). At
    /// least 1.
    pub kicks_per_round: usize,
    /// Rounds at most (default 3); a round that raises nothing ends the search. At least 1.
    pub max_rounds: usize,
}

impl Default for IteratedSearchParams {
    fn default() -> Self {
        Self {
            kick_reach: 3,
            kicks_per_round: 8,
            max_rounds: 3,
        }
    }
}

impl IteratedSearchParams {
    /// Checks the bounds stated on each field
    /// ([`PlannerError::InvalidParameter`] naming the field).
    pub fn validate(&self) -> Result<(), PlannerError> {
        let checks = [
            ("kick_reach", self.kick_reach, 3, ">= 3"),
            ("kicks_per_round", self.kicks_per_round, 1, ">= 1"),
            ("max_rounds", self.max_rounds, 1, ">= 1"),
        ];
        for (name, value, min, expected) in checks {
            if value < min {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value: value as f64,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// What one [`LocalPlanner::iterate_index`] did. Index values are those of the index the
/// search was given (larger is better).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IteratedSearchInfo {
    /// Rounds run (a round ranks the kicks and re-climbs from the best ones).
    pub rounds: usize,
    /// Re-climbs run, over all rounds.
    pub climbs: usize,
    /// Re-climbs that ended in an error (e.g. no palm placement for the kicked targets)
    /// and were dropped.
    pub failed_climbs: usize,
    /// Rounds whose best re-climb was accepted.
    pub improvements: usize,
    /// The index of the grasp the search started from.
    pub initial_value: f64,
    /// The index of the final grasp (≥ `initial_value`).
    pub value: f64,
}

impl<'h> LocalPlanner<'h> {
    /// Leaves the current maximum of `index` on `grid` (normally the last snapshot, already
    /// optimised and polished with [`polish_index`](Self::polish_index) at `2 ×
    /// contour_rings`, as the pipeline does) by kicks and climbs again, an iterated local
    /// search (Lourenço, Martin and Stützle 2003). Each round:
    ///
    /// 1. **kick**: every single-finger jump to a reticulum point more than `2 ×
    ///    contour_rings` rings from the finger's target (beyond what the wider final pass
    ///    already searched) and at most `kick_reach × contour_rings` rings from it, ranked by
    ///    the index of the kicked grasp (the hand's reach ignored; non-finite values
    ///    dropped; ties: the first finger, then the lower point index);
    /// 2. **re-climb** from each of the best `kicks_per_round`, as the starting grasp was
    ///    climbed: the planner's own [`optimise`](Self::optimise) on the same surface — the
    ///    palm placed for the kicked targets, out-of-reach targets repaired to their nearest
    ///    reachable points, the steepest ascent with the palm following, the final
    ///    verification — then the final pass with steps `2 × contour_rings` wide
    ///    ([`polish_index`](Self::polish_index)), so each round's kicks again land beyond
    ///    what was searched;
    /// 3. **accept** the best re-climbed grasp if the hand reaches it (floating and
    ///    touching points, no link contact) and it raises the index beyond round-off;
    ///    otherwise the search ends. At most `max_rounds` rounds.
    ///
    /// Only improvements are accepted, so the grasp never gets worse than the one the
    /// search started from, and the search is deterministic. A grasp the hand does not
    /// reach is left as it is (`rounds` 0; the report is still recorded, no pass counted).
    /// The kick itself is a step of the search, not a move: the accepted grasp's re-climb
    /// moves count in [`LocalGrasp::moves`](super::LocalGrasp) and its visits in the
    /// history (a kicked finger the re-climb did not move again gets its target appended),
    /// the evaluations of every re-climb pass that completed (accepted or not) count in
    /// `iterations`, and the search as one more pass in `snapshots`.
    ///
    /// Errors: invalid `params` ([`PlannerError::InvalidParameter`]), a grid of another
    /// size than the planner's or an empty one ([`PlannerError::Surface`]), and the index's
    /// own errors on the current grasp.
    pub fn iterate_index(
        &mut self,
        grid: &SurfaceGrid,
        index: &dyn GraspQualityIndex,
        params: &IteratedSearchParams,
    ) -> Result<IteratedSearchInfo, PlannerError> {
        params.validate()?;
        let com = self.snapshot_center_of_mass(grid)?;
        let initial_value = self.index_value(grid, com, index, &self.targets)?;
        let mut info = IteratedSearchInfo {
            rounds: 0,
            climbs: 0,
            failed_climbs: 0,
            improvements: 0,
            initial_value,
            value: initial_value,
        };
        if !self.reachable {
            self.iterated_search = Some(info);
            return Ok(info);
        }
        let inner_rings = 2 * self.params.contour_rings;
        let outer_rings = params.kick_reach.saturating_mul(self.params.contour_rings);
        let start = (self.snapshots, self.iterations);
        let mut extra_iterations = 0;
        let mut ring = Vec::new();
        let mut inner = Vec::new();
        for _ in 0..params.max_rounds {
            info.rounds += 1;
            // Every kick and the index of the kicked grasp.
            let mut kicks: Vec<(f64, usize, usize)> = Vec::new();
            let mut trial = self.targets.clone();
            for k in 0..self.fingers.len() {
                rings_of(grid, self.targets[k], outer_rings, &mut ring);
                rings_of(grid, self.targets[k], inner_rings, &mut inner);
                for &j in &ring {
                    if inner.binary_search(&j).is_ok() || self.targets.contains(&j) {
                        continue;
                    }
                    trial[k] = j;
                    if let Ok(v) = self.index_value(grid, com, index, &trial)
                        && v.is_finite()
                    {
                        kicks.push((v, k, j));
                    }
                }
                trial[k] = self.targets[k];
            }
            kicks.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let mut best: Option<(f64, LocalPlanner<'h>)> = None;
            for &(_, k, j) in kicks.iter().take(params.kicks_per_round) {
                info.climbs += 1;
                let mut climb = self.clone();
                climb.snapshots = start.0;
                // The kick is a step of the search, not a finger motion: the history
                // records only the points the re-climb visits.
                climb.targets[k] = j;
                // Climbed as the starting grasp was: the steps, then the final pass with
                // steps twice as wide, so the next round's kicks again land beyond it.
                let climbed = climb.optimise(grid, LocalRule::Index(index)).and_then(|_| {
                    climb.snapshots = start.0;
                    climb.polish_index(grid, index, inner_rings)
                });
                extra_iterations += climb.iterations - self.iterations;
                if climbed.is_err() {
                    info.failed_climbs += 1;
                    continue;
                }
                if !climb.reachable {
                    continue;
                }
                let Ok(v) = climb.index_value(grid, com, index, &climb.targets) else {
                    continue;
                };
                if raises(v, best.as_ref().map_or(info.value, |b| b.0)) {
                    best = Some((v, climb));
                }
            }
            let Some((v, climb)) = best else {
                break;
            };
            *self = climb;
            info.value = v;
            info.improvements += 1;
        }
        // A kicked finger the re-climb did not move again has not recorded its target yet.
        self.end_histories_on_targets(grid, start.0);
        self.snapshots = start.0 + 1;
        self.iterations = start.1 + extra_iterations;
        self.iterated_search = Some(info);
        Ok(info)
    }
}
