//! The final check of a snapshot's grasp: every target reached, floating and touching,
//! from the palm; unreachable targets repaired to their nearest reachable points; the palm
//! re-placed for the floating, then the touching points when that leaves fewer out of reach.

use super::*;

impl<'h> LocalPlanner<'h> {
    /// The final targets from the final palm: floating and touching reached? ([`verify`]).
    /// If not, the palm is re-placed for the floating points, then for the touching points,
    /// and the best of the attempts (fewest unreachable targets) is kept; `info.reachable`
    /// is the verdict.
    ///
    /// [`verify`]: Self::verify
    pub(super) fn verify_from_the_best_palm(
        &mut self,
        grid: &SurfaceGrid,
        snapshot: usize,
        info: &mut SnapshotInfo,
    ) -> Result<(), PlannerError> {
        let before_verify = self.targets.clone();
        let saved_q = self.q.clone();
        let saved_history: Vec<usize> = self.history.iter().map(Vec::len).collect();
        let saved_moves = info.moves;
        let mut best_attempt: Option<VerifyAttempt> = None;
        for attempt in 0..3 {
            if attempt > 0 {
                // Every attempt starts from the targets the moves ended on.
                self.targets.clone_from(&before_verify);
                self.q.clone_from(&saved_q);
                for (h, &len) in self.history.iter_mut().zip(&saved_history) {
                    h.truncate(len);
                }
                info.moves = saved_moves;
                let end = if attempt == 1 {
                    ApproachPoint::Floating
                } else {
                    ApproachPoint::Touching
                };
                let fit = self.place_palm_at_approach(grid, &self.targets, end)?;
                self.palm_pose = fit.palm_pose;
                self.q = fit.q;
            }
            let unreachable = self.verify(grid, snapshot, info)?;
            let history_len: Vec<usize> = self.history.iter().map(Vec::len).collect();
            if best_attempt.as_ref().is_none_or(|b| unreachable < b.0) {
                best_attempt = Some((
                    unreachable,
                    self.palm_pose,
                    self.q.clone(),
                    self.targets.clone(),
                    history_len,
                    info.moves,
                ));
            }
            if unreachable == 0 {
                break;
            }
        }
        if let Some((unreachable, palm, q, targets, history_len, moves)) = best_attempt {
            self.palm_pose = palm;
            self.q = q;
            self.targets = targets;
            info.moves = moves;
            // Repairs of the attempts not kept leave the history.
            for (h, len) in self.history.iter_mut().zip(history_len) {
                h.truncate(len);
            }
            info.reachable = unreachable == 0;
            self.reachable = info.reachable;
        }
        Ok(())
    }

    /// Verifies the current targets from the current palm (`self.palm_pose`, `self.q`):
    /// each reachable, collision-free target's floating solution becomes the finger's joints;
    /// an unreachable or colliding one is repaired by moving the finger to the nearest reachable, collision-free point of
    /// its contour, or of rings up to four times as wide (recorded in the history). Returns the number of fingers left unreachable.
    pub(super) fn verify(
        &mut self,
        grid: &SurfaceGrid,
        snapshot: usize,
        info: &mut SnapshotInfo,
    ) -> Result<usize, PlannerError> {
        let mut reach = self.hand_reach()?;
        let mut unreachable = 0;
        for k in 0..self.fingers.len() {
            let i = self.targets[k];
            let c = reach.evaluate(k, &grid.points[i], &grid.normals[i])?;
            if c.reachable && c.collision.is_finite() {
                reach.commit(k, &c)?;
                continue;
            }
            // The nearest reachable, collision-free point, in the contour or, failing that, in
            // rings twice and four times as wide.
            let mut nearest: Option<(usize, ReachCandidate)> = None;
            for widen in [1usize, 2, 4] {
                rings_of(
                    grid,
                    i,
                    widen.saturating_mul(self.params.contour_rings),
                    &mut self.contours[k],
                );
                nearest =
                    nearest_reachable(&mut reach, grid, (k, i), &self.contours[k], &self.targets)?;
                if nearest.is_some() {
                    break;
                }
            }
            match nearest {
                Some((j, cj)) => {
                    self.step_finger(&mut reach, grid, snapshot, (k, j, &cj))?;
                    info.moves += 1;
                }
                None => unreachable += 1,
            }
        }
        self.q = reach.configuration().to_vec();
        Ok(unreachable)
    }
}

/// The point of `contour` (grid indices, none of `taken`) nearest to grid point `from` that
/// planner finger `k` reaches without a collision, with its evaluation.
pub(super) fn nearest_reachable(
    reach: &mut HandReach<'_>,
    grid: &SurfaceGrid,
    (k, from): (usize, usize),
    contour: &[usize],
    taken: &[usize],
) -> Result<Option<(usize, ReachCandidate)>, PlannerError> {
    let mut nearest: Option<(f64, usize, ReachCandidate)> = None;
    for &j in contour {
        if taken.contains(&j) {
            continue;
        }
        let cj = reach.evaluate(k, &grid.points[j], &grid.normals[j])?;
        let d = (grid.points[j] - grid.points[from]).norm();
        if cj.reachable && cj.collision.is_finite() && nearest.as_ref().is_none_or(|b| d < b.0) {
            nearest = Some((d, j, cj));
        }
    }
    Ok(nearest.map(|(_, j, cj)| (j, cj)))
}

/// One final-verification attempt: fingers left unreachable, palm, joints, targets, the
/// history lengths and the move count after it.
pub(super) type VerifyAttempt = (usize, Isometry3, Vec<f64>, Vec<usize>, Vec<usize>, usize);
