//! The force-field rule of the local planner (eq. (3.2), Sec. 3.4.1): one Gauss–Seidel
//! iteration over the fingers, the moves the field wants beyond the palm's reach, and the
//! contour barrier the field sees.

use super::*;

impl<'h> LocalPlanner<'h> {
    /// One iteration of the force-field rule (steps 1–2 of the module doc): at rest when
    /// every ‖f'_i‖ ≤ σ_f, else the Gauss–Seidel moves `(finger, contour index)`; when no
    /// finger can move, `lookahead` receives the moves the field wants from a palm placed
    /// for them.
    pub(super) fn force_field_step(
        &mut self,
        grid: &SurfaceGrid,
        com: Point3,
        tabu: &HashSet<(usize, usize, usize)>,
        info: &mut SnapshotInfo,
        lookahead: &mut Vec<(usize, usize)>,
    ) -> Result<RuleStep, PlannerError> {
        let n = self.fingers.len();
        let unit = 1.0 / self.params.length_unit;
        let positions: Vec<Point3> = self
            .targets
            .iter()
            .map(|&i| grid.points[i] * unit)
            .collect();
        let normals: Vec<Unit<Vector3>> = self.targets.iter().map(|&i| grid.normals[i]).collect();
        for c in &mut self.contour_points {
            for (p, _) in c.iter_mut() {
                *p *= unit;
            }
        }
        let contour_refs: Vec<&[(Point3, Unit<Vector3>)]> =
            self.contour_points.iter().map(|c| c.as_slice()).collect();
        let input = ForceFieldInput {
            positions: &positions,
            normals: &normals,
            center_of_mass: com * unit,
            contours: &contour_refs,
        };
        let barrier = ContourBarrier {
            points: &self.contour_points,
            candidates: &self.candidates,
        };
        let ff =
            evaluate_force_field(&self.params.force_field, &input, &barrier, &mut self.output)?;
        info.residual = ff.residual;
        if ff.residual <= self.params.force_field.sigma_f {
            return Ok(RuleStep::AtRest);
        }
        // Gauss–Seidel over the fingers: candidates in order of alignment
        // with f'_k; the first whose predicted tangential force (the field
        // without barriers at the trial layout plus the finger's current
        // barrier force) is smaller than now is taken. A step longer than the
        // wanted displacement would overshoot and is refused, so fingers do
        // not hop back and forth across the optimum.
        let mut moves = Vec::new();
        let mut trial: Vec<Point3> = positions.clone();
        for k in 0..n {
            let ft = self.output.tangential[k];
            let norm = ft.norm();
            if norm <= self.params.force_field.sigma_f {
                continue;
            }
            let dir = ft / norm;
            let here = grid.points[self.targets[k]];
            let barrier_k = self.output.components[k].barrier;
            let order = aligned_contour(grid, here, &dir, &self.contours[k], |c, j| {
                self.candidates[k][c].reachable
                    && !self.targets.contains(&j)
                    && !moves.iter().any(|&(_, _, jj)| jj == j)
                    && !tabu.contains(&(k, self.targets[k], j))
            });
            for c in order {
                let j = self.contours[k][c];
                let keep = trial[k];
                trial[k] = grid.points[j] * unit;
                let mut trial_normals = normals.clone();
                trial_normals[k] = grid.normals[j];
                if let Some(f) = trial_force(
                    &self.params.force_field,
                    (&trial, &trial_normals, com * unit),
                    k,
                    &mut self.trial_output,
                ) {
                    let f = f + barrier_k;
                    let v = grid.normals[j].into_inner();
                    let ft_new = f - v * f.dot(&v);
                    if ft_new.norm() < norm {
                        moves.push((k, c, j));
                        break;
                    }
                }
                trial[k] = keep;
            }
        }
        if moves.is_empty() {
            *lookahead = self.wanted_moves(grid, com, &positions, &normals);
        }
        Ok(RuleStep::Moves(
            moves.into_iter().map(|(k, c, _)| (k, c)).collect(),
        ))
    }

    /// The moves the force field wants when no reachable one is left from this palm: for
    /// each finger with a barrier-free tangential force ‖f'_i − f'_bi‖ > σ_f, the contour
    /// point best aligned with it whose predicted barrier-free force is smaller (the rule of
    /// the module doc, reachability from the current palm ignored). `(finger, grid index)`.
    pub(super) fn wanted_moves(
        &mut self,
        grid: &SurfaceGrid,
        com: Point3,
        positions: &[Point3],
        normals: &[Unit<Vector3>],
    ) -> Vec<(usize, usize)> {
        let unit = 1.0 / self.params.length_unit;
        let sigma = self.params.force_field.sigma_f;
        let n = self.fingers.len();
        let mut trial: Vec<Point3> = positions.to_vec();
        let mut trial_normals: Vec<Unit<Vector3>> = normals.to_vec();
        let mut wanted: Vec<(usize, usize)> = Vec::new();
        for k in 0..n {
            let v = normals[k].into_inner();
            let f = self.output.forces[k] - self.output.components[k].barrier;
            let ft = f - v * f.dot(&v);
            let norm = ft.norm();
            if norm <= sigma {
                continue;
            }
            let dir = ft / norm;
            let here = grid.points[self.targets[k]];
            let order = aligned_contour(grid, here, &dir, &self.contours[k], |_, j| {
                !self.targets.contains(&j) && !wanted.iter().any(|w| w.1 == j)
            });
            for j in order.into_iter().map(|c| self.contours[k][c]) {
                let keep = (trial[k], trial_normals[k]);
                trial[k] = grid.points[j] * unit;
                trial_normals[k] = grid.normals[j];
                if let Some(f) = trial_force(
                    &self.params.force_field,
                    (&trial, &trial_normals, com * unit),
                    k,
                    &mut self.trial_output,
                ) {
                    let v = grid.normals[j].into_inner();
                    if (f - v * f.dot(&v)).norm() < norm {
                        wanted.push((k, j));
                        break;
                    }
                }
                (trial[k], trial_normals[k]) = keep;
            }
        }
        wanted
    }
}

/// Barrier magnitudes looked up from the contour evaluation (the force field asks for them
/// by point).
pub(super) struct ContourBarrier<'a> {
    points: &'a [Vec<(Point3, Unit<Vector3>)>],
    candidates: &'a [Vec<ReachCandidate>],
}

impl KinematicBarrier for ContourBarrier<'_> {
    fn barrier(&self, finger: usize, point: &Point3, _: &Unit<Vector3>) -> BarrierMagnitudes {
        let (Some(pts), Some(cands)) = (self.points.get(finger), self.candidates.get(finger))
        else {
            return BarrierMagnitudes::ZERO;
        };
        pts.iter()
            .position(|(p, _)| p == point)
            .map_or(BarrierMagnitudes::ZERO, |k| BarrierMagnitudes {
                joint_limit: cands[k].joint_limit,
                singularity: cands[k].singularity,
                collision: cands[k].collision,
            })
    }
}

pub(super) fn finite_or_cap(v: f64, cap: f64) -> f64 {
    if v.is_finite() { v } else { cap }
}

/// The positions in `contour` (grid indices) of the points that `allowed(position, index)`
/// admits and that lie ahead of `here` along the unit direction `dir`, best aligned first
/// (the cosine of the angle; ties by position): the order in which a finger tries its
/// contour (Fig. 3.9).
pub(super) fn aligned_contour(
    grid: &SurfaceGrid,
    here: Point3,
    dir: &Vector3,
    contour: &[usize],
    allowed: impl Fn(usize, usize) -> bool,
) -> Vec<usize> {
    let mut order: Vec<(f64, usize)> = contour
        .iter()
        .enumerate()
        .filter(|&(c, &j)| allowed(c, j))
        .filter_map(|(c, &j)| {
            let d = grid.points[j] - here;
            let len = d.norm();
            (len > 0.0 && d.dot(dir) > 0.0).then(|| (d.dot(dir) / len, c))
        })
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    order.into_iter().map(|(_, c)| c).collect()
}

/// The barrier-free force of eq. (3.2) on finger `k` for a trial layout (positions,
/// normals, centre of mass, all in the field's length unit), or `None` where the field is
/// undefined (e.g. a degenerate layout).
pub(super) fn trial_force(
    field: &ForceFieldParams,
    (positions, normals, center_of_mass): (&[Point3], &[Unit<Vector3>], Point3),
    k: usize,
    out: &mut ForceFieldOutput,
) -> Option<Vector3> {
    let input = ForceFieldInput {
        positions,
        normals,
        center_of_mass,
        contours: &[],
    };
    evaluate_force_field(field, &input, &grasp_quality::NoBarrier, out)
        .ok()
        .map(|_| out.forces[k])
}
