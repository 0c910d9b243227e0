//! The ideal arm (Sec. 3.4): placing the palm for the targets without losing the grasp,
//! and following the moves a rule wants beyond the current palm's reach.

use super::*;

impl<'h> LocalPlanner<'h> {
    /// Places the palm for the current targets; a placement from which the targets
    /// (floating and touching) are not reached replaces the palm only if the current one does
    /// not reach them either (re-placing must not lose the grasp). Returns whether the new
    /// placement reached them.
    pub(super) fn place_palm_keeping_the_grasp(
        &mut self,
        grid: &SurfaceGrid,
    ) -> Result<bool, PlannerError> {
        let fit = self.place_palm_for(grid, &self.targets)?;
        let old = (self.palm_pose, std::mem::replace(&mut self.q, fit.q));
        self.palm_pose = fit.palm_pose;
        if !self.reaches_all(grid)? {
            let (palm, q) = (self.palm_pose, std::mem::replace(&mut self.q, old.1));
            self.palm_pose = old.0;
            if !self.reaches_all(grid)? {
                self.palm_pose = palm;
                self.q = q;
            }
        }
        Ok(fit.reachable)
    }

    /// The ideal arm's palm placement for grid points `targets` (the middle of each final
    /// approach, [`placement_points`]), from the current joints.
    pub(super) fn place_palm_for(
        &self,
        grid: &SurfaceGrid,
        targets: &[usize],
    ) -> Result<crate::palm_placement::PalmPlacement, PlannerError> {
        let points = placement_points(self.hand, &self.fingers, &self.params.reach, targets, grid);
        self.place_palm_at(&points)
    }

    /// The ideal arm's palm placement for grid points `targets` at point `end` of each
    /// finger's final approach, from the current joints.
    pub(super) fn place_palm_at_approach(
        &self,
        grid: &SurfaceGrid,
        targets: &[usize],
        end: ApproachPoint,
    ) -> Result<crate::palm_placement::PalmPlacement, PlannerError> {
        let points: Vec<Point3> = match end {
            ApproachPoint::Middle => {
                placement_points(self.hand, &self.fingers, &self.params.reach, targets, grid)
            }
            ApproachPoint::Floating | ApproachPoint::Touching => targets
                .iter()
                .zip(&self.fingers)
                .map(|(&i, &f)| {
                    let d = if end == ApproachPoint::Floating {
                        self.params.reach.delta_f
                    } else {
                        crate::hand_reach::tip_radius(self.hand, f)
                    };
                    grid.points[i] + grid.normals[i].into_inner() * d
                })
                .collect(),
        };
        self.place_palm_at(&points)
    }

    /// The ideal arm's palm placement for fingertip points `points` (world, m), from the
    /// current joints.
    pub(super) fn place_palm_at(
        &self,
        points: &[Point3],
    ) -> Result<crate::palm_placement::PalmPlacement, PlannerError> {
        place_palm(
            self.hand,
            &self.fingers,
            points,
            &self.params.approach,
            &self.q,
            &self.params.palm,
        )
    }

    /// The ideal arm follows what a climb wanted beyond this palm's reach (module doc):
    /// the force field's wanted moves when stuck, an index's improving single moves at its
    /// maximum (also with the other fingers stepping to their nearest reachable points).
    /// Returns whether the fingers moved with a palm placed for them.
    pub(super) fn follow_beyond_reach(
        &mut self,
        grid: &SurfaceGrid,
        (com, rule): (Point3, LocalRule<'_>),
        snapshot: usize,
        placed: &[usize],
        wanted: &WantedBeyondReach,
        info: &mut SnapshotInfo,
    ) -> Result<bool, PlannerError> {
        if info.stop == SnapshotStop::Stuck
            && !wanted.lookahead.is_empty()
            && self.follow_with_palm(grid, snapshot, &wanted.lookahead, info)?
        {
            return Ok(true);
        }
        if info.stop == SnapshotStop::AtRest && self.targets == placed {
            let mut followed = false;
            for &m in &wanted.index_wanted {
                if self.follow_with_palm(grid, snapshot, &[m], info)? {
                    followed = true;
                    break;
                }
            }
            // None of them with every other finger where it is: the same moves, the
            // fingers the new palm misses stepping to their nearest reachable points.
            if !followed && let LocalRule::Index(index) = rule {
                let value = self.index_value(grid, com, index, &self.targets)?;
                for &m in &wanted.index_wanted {
                    if self.follow_index_with_palm(grid, snapshot, m, (index, com, value), info)? {
                        followed = true;
                        break;
                    }
                }
            }
            return Ok(followed);
        }
        Ok(false)
    }

    /// Places the palm for the targets after the `moves` (`(finger, grid index)`); if the
    /// fingers reach all of them from there (floating and touching, collision-free), the
    /// palm, joints and targets move (recorded in the history) and `true` is returned;
    /// otherwise nothing changes.
    pub(super) fn follow_with_palm(
        &mut self,
        grid: &SurfaceGrid,
        snapshot: usize,
        moves: &[(usize, usize)],
        info: &mut SnapshotInfo,
    ) -> Result<bool, PlannerError> {
        let mut trial = self.targets.clone();
        for &(k, j) in moves {
            trial[k] = j;
        }
        let fit = self.place_palm_for(grid, &trial)?;
        let old = (self.palm_pose, std::mem::replace(&mut self.q, fit.q));
        self.palm_pose = fit.palm_pose;
        if !self.reaches(grid, &trial)? {
            (self.palm_pose, self.q) = old;
            return Ok(false);
        }
        let mut reach = self.hand_reach()?;
        for &(k, j) in moves {
            let c = reach.evaluate(k, &grid.points[j], &grid.normals[j])?;
            self.step_finger(&mut reach, grid, snapshot, (k, j, &c))?;
            info.moves += 1;
        }
        self.q = reach.configuration().to_vec();
        Ok(true)
    }

    /// [`follow_with_palm`](Self::follow_with_palm) for an index at a maximum for its palm,
    /// move `(finger, grid index)`: the palm is placed for the targets after the move — for
    /// the middles of their final approaches, then (as the final verification does) for the
    /// floating points, then for the touching points; from each placement, a finger other
    /// than the moved one that the palm does not reach (or that collides) steps to the
    /// nearest reachable, collision-free point of its contour. The first placement from
    /// which the moved finger is reached and the index of the resulting targets beats
    /// `value` is taken: palm, joints and targets move (recorded in the history) and `true`
    /// is returned; otherwise nothing changes.
    pub(super) fn follow_index_with_palm(
        &mut self,
        grid: &SurfaceGrid,
        snapshot: usize,
        (moved, to): (usize, usize),
        (index, com, value): (&dyn GraspQualityIndex, Point3, f64),
        info: &mut SnapshotInfo,
    ) -> Result<bool, PlannerError> {
        let mut trial = self.targets.clone();
        trial[moved] = to;
        for end in [
            ApproachPoint::Middle,
            ApproachPoint::Floating,
            ApproachPoint::Touching,
        ] {
            let fit = self.place_palm_at_approach(grid, &trial, end)?;
            if self.follow_from_palm(
                grid,
                snapshot,
                fit,
                &trial,
                moved,
                (index, com, value),
                info,
            )? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// One placement of [`follow_index_with_palm`](Self::follow_index_with_palm): from palm
    /// placement `fit`, targets `trial` (finger `moved` must be reached where it is).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn follow_from_palm(
        &mut self,
        grid: &SurfaceGrid,
        snapshot: usize,
        fit: crate::palm_placement::PalmPlacement,
        trial: &[usize],
        moved: usize,
        (index, com, value): (&dyn GraspQualityIndex, Point3, f64),
        info: &mut SnapshotInfo,
    ) -> Result<bool, PlannerError> {
        let mut trial = trial.to_vec();
        let old = (self.palm_pose, std::mem::replace(&mut self.q, fit.q));
        self.palm_pose = fit.palm_pose;
        // The targets from the new palm, in finger order, each committed before the next.
        let mut reach = self.hand_reach()?;
        let mut contour = Vec::new();
        for k in 0..trial.len() {
            let here = trial[k];
            let c = reach.evaluate(k, &grid.points[here], &grid.normals[here])?;
            let chosen = if c.reachable && c.collision.is_finite() {
                Some((here, c))
            } else if k == moved {
                None
            } else {
                rings_of(grid, here, self.params.contour_rings, &mut contour);
                nearest_reachable(&mut reach, grid, (k, here), &contour, &trial)?
            };
            let Some((j, c)) = chosen else {
                (self.palm_pose, self.q) = old;
                return Ok(false);
            };
            reach.commit(k, &c)?;
            trial[k] = j;
        }
        if !self
            .index_value(grid, com, index, &trial)
            .is_ok_and(|v| raises(v, value))
        {
            (self.palm_pose, self.q) = old;
            return Ok(false);
        }
        for (k, j) in trial.into_iter().enumerate() {
            if self.targets[k] != j {
                self.visit(grid, snapshot, k, j);
                info.moves += 1;
            }
        }
        self.q = reach.configuration().to_vec();
        Ok(true)
    }
}

/// Where on a finger's final approach (Sec. 3.5) the palm is placed for its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ApproachPoint {
    /// Between the floating and the touching point ([`placement_points`]).
    Middle,
    /// The floating point, δ_f off the surface.
    Floating,
    /// The touching point, one tip radius off the surface.
    Touching,
}

/// Where the palm is placed for fingers `fingers` on reticulum points `targets` of `grid`:
/// for each, the middle of the final approach, between the floating point `p + δ_f n` and
/// the touching point `p + r n` (`r` the tip radius), so that both ends stay within reach.
pub(crate) fn placement_points(
    hand: &Hand,
    fingers: &[usize],
    reach: &HandReachParams,
    targets: &[usize],
    grid: &SurfaceGrid,
) -> Vec<Point3> {
    targets
        .iter()
        .zip(fingers)
        .map(|(&i, &f)| {
            let depth = 0.5 * (reach.delta_f + crate::hand_reach::tip_radius(hand, f));
            grid.points[i] + grid.normals[i].into_inner() * depth
        })
        .collect()
}
