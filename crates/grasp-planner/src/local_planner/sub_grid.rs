//! The force field's rest point refined between the grid points of the final surface
//! (beyond the thesis; `sub_grid_refinement`), guarded against losing force closure.

use super::*;
use crate::sub_grid_refinement::SubGridGrasp;

impl<'h> LocalPlanner<'h> {
    /// Refines the force field's rest point on `grid` (the last snapshot, already
    /// optimised) below the grid: [`refine_force_field`] with
    /// [`LocalPlannerParams::sub_grid`] (`None`: nothing happens, `Ok(None)`). The refinement
    /// does not see the barriers, so the refined contacts are checked from the current palm:
    /// floating and touching points reached, no fingertip collision, and barrier magnitudes
    /// (f_j + f_s + f_c) at most 10 % + 0.01 N above the finger's at its grid point. If a
    /// finger fails, the refinement is repeated with half the trust region; a finger that
    /// fails again is kept at its grid point and the others are refined again. A refinement
    /// that loses the planar force closure the grid contacts had (Table 3.1's Q3 > 0) is
    /// discarded ([`SubGridStop::LostForceClosure`]). The refined contacts become the
    /// grasp's contacts (recorded in the history), each target the grid point whose patch
    /// holds its contact, and the joints the ones reaching them.
    ///
    /// Errors: a grid of another size than the planner's, before any
    /// [`optimise`](Self::optimise), and the errors of [`refine_force_field`].
    pub fn refine_sub_grid(
        &mut self,
        grid: &SurfaceGrid,
    ) -> Result<Option<SubGridInfo>, PlannerError> {
        let Some(params) = self.params.sub_grid else {
            return Ok(None);
        };
        if grid.points.len() != self.grid_len || self.snapshots == 0 {
            return Err(PlannerError::Surface {
                reason: format!(
                    "sub-grid refinement needs the optimised snapshot ({} points, {} optimised); got {} points",
                    self.grid_len,
                    self.snapshots,
                    grid.points.len()
                ),
            });
        }
        let com = grid.centroid().ok_or(PlannerError::Surface {
            reason: "empty snapshot".into(),
        })?;
        let n = self.fingers.len();
        let mut frozen = vec![false; n];
        let run = |targets: &[usize], frozen: &[bool], trust_scale: f64| {
            let attempt = SubGridParams {
                trust_steps: params.trust_steps * trust_scale,
                ..params
            };
            refine_force_field(
                grid,
                targets,
                frozen,
                com,
                &self.params.force_field,
                self.params.length_unit,
                &attempt,
            )
        };
        // The barrier magnitudes at the grid points, the bar a refined contact must keep.
        let at_grid = self.barriers_at_grid_points(grid)?;
        // Trust regions of the full and half radius; then the fingers still missed are
        // frozen and the sequence starts again (at most n_f + 1 times).
        loop {
            let mut missed = vec![false; n];
            for scale in [1.0, 0.5] {
                let refined = run(&self.targets, &frozen, scale)?;
                let reach =
                    self.check_refined_contacts(&refined, &frozen, &at_grid, &mut missed)?;
                if missed.iter().any(|&m| m) {
                    continue;
                }
                // The polish must not cost the grasp its force closure.
                let grid_contacts: Vec<(Point3, Unit<Vector3>)> = self
                    .targets
                    .iter()
                    .map(|&t| (grid.points[t], grid.normals[t]))
                    .collect();
                if loses_force_closure(&grid_contacts, &refined.contacts, com) {
                    let info = SubGridInfo {
                        stop: SubGridStop::LostForceClosure,
                        residual: refined.info.residual_before,
                        ..refined.info
                    };
                    self.sub_grid = Some(info);
                    return Ok(Some(info));
                }
                self.adopt_refinement(grid, &refined, &frozen, reach.configuration());
                self.sub_grid = Some(refined.info);
                return Ok(Some(refined.info));
            }
            for (f, m) in frozen.iter_mut().zip(&missed) {
                *f |= *m;
            }
            if frozen.iter().all(|&f| f) {
                // No finger reaches a refined contact: the grid points stay (a run with every
                // finger frozen reports their residual).
                let info = run(&self.targets, &frozen, 1.0)?.info;
                self.sub_grid = Some(info);
                return Ok(Some(info));
            }
        }
    }

    /// Each finger's barrier magnitude (f_j + f_s + f_c) at its grid point.
    fn barriers_at_grid_points(&self, grid: &SurfaceGrid) -> Result<Vec<f64>, PlannerError> {
        let mut reach = self.hand_reach()?;
        let mut at_grid = Vec::with_capacity(self.targets.len());
        for (k, &t) in self.targets.iter().enumerate() {
            at_grid.push(
                reach
                    .evaluate(k, &grid.points[t], &grid.normals[t])?
                    .total(),
            );
        }
        Ok(at_grid)
    }

    /// Marks in `missed` the fingers not `frozen` whose refined contact is not reached,
    /// collides, or comes closer to the hand's limits than its grid point (barrier
    /// magnitudes more than 10 % + 0.01 N above `at_grid`); returns the reach with the
    /// others committed.
    fn check_refined_contacts(
        &self,
        refined: &SubGridGrasp,
        frozen: &[bool],
        at_grid: &[f64],
        missed: &mut [bool],
    ) -> Result<HandReach<'h>, PlannerError> {
        let mut reach = self.hand_reach()?;
        missed.fill(false);
        for (k, (p, nrm)) in refined.contacts.iter().enumerate() {
            if frozen[k] {
                continue;
            }
            let c = reach.evaluate(k, p, nrm)?;
            if c.reachable && c.collision.is_finite() && c.total() <= 1.1 * at_grid[k] + 0.01 {
                reach.commit(k, &c)?;
            } else {
                missed[k] = true;
            }
        }
        Ok(reach)
    }

    /// Makes the refined contacts the grasp's: the joints `q` reaching them, each moved
    /// finger's target the grid point whose patch holds its contact (recorded in the
    /// history on the last snapshot).
    fn adopt_refinement(
        &mut self,
        grid: &SurfaceGrid,
        refined: &SubGridGrasp,
        frozen: &[bool],
        q: &[f64],
    ) {
        self.q = q.to_vec();
        let snapshot = self.snapshots - 1;
        for (k, (&(p, nrm), &anchor)) in refined.contacts.iter().zip(&refined.anchors).enumerate() {
            if frozen[k] || p == grid.points[self.targets[k]] {
                continue;
            }
            self.targets[k] = anchor;
            self.history[k].push(TargetVisit {
                snapshot,
                index: anchor,
                position: p,
                normal: nrm,
            });
        }
        self.last_contacts = refined.contacts.clone();
    }
}

pub(super) fn loses_force_closure(
    before: &[(Point3, Unit<Vector3>)],
    after: &[(Point3, Unit<Vector3>)],
    com: Point3,
) -> bool {
    let closure = |contacts: &[(Point3, Unit<Vector3>)]| {
        crate::table_quality::table_quality(contacts, com).is_ok_and(|q| q.q3_epsilon > 0.0)
    };
    closure(before) && !closure(after)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contacts on the circle of radius 3 cm about the origin in the z = 0 plane, at the
    /// given angles (degrees), normals pointing outward.
    fn on_circle(angles: &[f64]) -> Vec<(Point3, Unit<Vector3>)> {
        angles
            .iter()
            .map(|a| {
                let (s, c) = a.to_radians().sin_cos();
                let n = Vector3::new(c, s, 0.0);
                (Point3::from(n * 0.03), Unit::new_normalize(n))
            })
            .collect()
    }

    #[test]
    fn the_sub_grid_guard_flags_exactly_a_lost_force_closure() {
        let com = Point3::origin();
        // Three fingers 120° apart hold the disc (μ = 0.5); bunched within 40° they do not.
        let spread = on_circle(&[0.0, 120.0, 240.0]);
        let bunched = on_circle(&[0.0, 20.0, 40.0]);
        let q = |c: &[(Point3, Unit<Vector3>)]| {
            crate::table_quality::table_quality(c, com)
                .unwrap()
                .q3_epsilon
        };
        assert!(q(&spread) > 0.1, "{}", q(&spread));
        assert_eq!(q(&bunched), 0.0);
        assert!(loses_force_closure(&spread, &bunched, com));
        // Kept, never had, or regained: not a loss.
        assert!(!loses_force_closure(
            &spread,
            &on_circle(&[5.0, 125.0, 245.0]),
            com
        ));
        assert!(!loses_force_closure(
            &bunched,
            &on_circle(&[0.0, 25.0, 40.0]),
            com
        ));
        assert!(!loses_force_closure(&bunched, &spread, com));
        // A layout whose quality is undefined (coincident contacts) counts as no closure.
        let degenerate = on_circle(&[0.0, 0.0, 0.0]);
        assert!(loses_force_closure(&spread, &degenerate, com));
    }
}
