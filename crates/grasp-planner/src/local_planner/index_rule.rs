//! The index rule of the local planner: steepest ascent of any `GraspQualityIndex` over
//! single and paired finger moves, the improving moves beyond the palm's reach, and the
//! wider-step passes on the final surface (`polish_index`).

use super::*;

/// A single-finger move scored by the index: `(index value, finger, contour index)`.
type ScoredMove = (f64, usize, usize);

/// A move of several fingers at once scored by the index: `(index value, [(finger,
/// contour index)])`.
type JointMove = (f64, Vec<(usize, usize)>);

/// Per finger, the index value of each of its evaluable single moves:
/// `(value, contour index)`.
type SingleMoveValues = Vec<Vec<(f64, usize)>>;

impl<'h> LocalPlanner<'h> {
    /// One iteration of an index rule (steepest ascent): the best improving single move,
    /// else the best improving pair; at rest when neither exists, with `index_wanted` the
    /// improving moves this palm does not reach, best first.
    pub(super) fn index_step(
        &mut self,
        grid: &SurfaceGrid,
        com: Point3,
        (index, reach): (&dyn GraspQualityIndex, &HandReach<'_>),
        info: &mut SnapshotInfo,
        index_wanted: &mut Vec<(usize, usize)>,
    ) -> Result<RuleStep, PlannerError> {
        let current = self.index_value(grid, com, index, &self.targets)?;
        info.residual = -current;
        let mut trial = self.targets.clone();
        if let IndexMoves::AllFingersTogether { discard_below } = self.params.index_moves {
            let best = self.best_joint_move(
                grid,
                (com, reach),
                index,
                current,
                discard_below,
                &mut trial,
            )?;
            return Ok(match best {
                Some((v, moves)) => {
                    info.residual = -v;
                    RuleStep::Moves(moves)
                }
                None => {
                    *index_wanted = self.wanted_index_moves(grid, com, index, current);
                    RuleStep::AtRest
                }
            });
        }
        let (single, mut single_values) =
            self.best_single_move(grid, com, index, current, &mut trial);
        let pair_candidates = self.pair_candidates(&mut single_values);
        let mut moves = Vec::new();
        let mut value = current;
        if let Some((v, k, c)) = single {
            value = v;
            moves.push((k, c));
        }
        if moves.is_empty()
            && let Some(pair_candidates) = &pair_candidates
            && let Some((v, a, ca, b, cb)) =
                self.best_pair_move(grid, com, index, value, pair_candidates, &mut trial)
        {
            value = v;
            moves.push((a, ca));
            moves.push((b, cb));
        }
        if moves.is_empty() {
            // A local maximum for this palm: the improving single-finger
            // moves this palm does not reach, best first, for a palm placed
            // for them (below).
            *index_wanted = self.wanted_index_moves(grid, com, index, value);
            return Ok(RuleStep::AtRest);
        }
        info.residual = -value;
        Ok(RuleStep::Moves(moves))
    }

    /// Steepest ascent: over every finger's reachable contour points, the one single move
    /// that raises the index above `current` most, as `(value, finger, contour index)`
    /// (ties: the first finger, then the first contour point); and per finger the values of
    /// all its evaluable single moves, `(value, contour index)`. `trial` holds the current
    /// targets and is restored.
    fn best_single_move(
        &self,
        grid: &SurfaceGrid,
        com: Point3,
        index: &dyn GraspQualityIndex,
        current: f64,
        trial: &mut [usize],
    ) -> (Option<ScoredMove>, SingleMoveValues) {
        let n = self.fingers.len();
        let mut best: Option<ScoredMove> = None;
        let mut single: SingleMoveValues = vec![Vec::new(); n];
        for k in 0..n {
            for (c, &j) in self.contours[k].iter().enumerate() {
                if !self.candidates[k][c].reachable || trial.contains(&j) {
                    continue;
                }
                let keep = trial[k];
                trial[k] = j;
                let v = self.index_value(grid, com, index, trial);
                trial[k] = keep;
                if let Ok(v) = v {
                    single[k].push((v, c));
                    if raises(v, current) && best.is_none_or(|b| v > b.0) {
                        best = Some((v, k, c));
                    }
                }
            }
        }
        (best, single)
    }

    /// App. A's step ([`IndexMoves::AllFingersTogether`]): over every combination of each
    /// finger's current point and reachable, collision-free contour points (distinct points), the best one
    /// whose value is at least `discard_below` (when set) and raises the index above
    /// `current`, as `(value, moves)` — the fingers that change, `(finger, contour index)`
    /// (ties: the first combination in finger-major order). `trial` is restored.
    fn best_joint_move(
        &self,
        grid: &SurfaceGrid,
        (com, reach): (Point3, &HandReach<'_>),
        index: &dyn GraspQualityIndex,
        current: f64,
        discard_below: Option<f64>,
        trial: &mut [usize],
    ) -> Result<Option<JointMove>, PlannerError> {
        // Per finger: `None` (stay) then its reachable contour points clear of the palm, the
        // ground and the other fingers where they are (the barriers' hard limits).
        let cap = self.params.reach.unreachable_magnitude;
        let options: Vec<Vec<Option<usize>>> = (0..self.fingers.len())
            .map(|k| {
                std::iter::once(None)
                    .chain(
                        (0..self.contours[k].len())
                            .filter(|&c| {
                                let cand = &self.candidates[k][c];
                                cand.reachable && cand.collision < cap
                            })
                            .map(Some),
                    )
                    .collect()
            })
            .collect();
        let start = trial.to_vec();
        let mut choice = vec![0usize; options.len()];
        // Every admissible, improving combination: `(value, choice)`.
        let mut better: Vec<(f64, Vec<usize>)> = Vec::new();
        loop {
            for (k, &o) in choice.iter().enumerate() {
                trial[k] = options[k][o].map_or(start[k], |c| self.contours[k][c]);
            }
            let distinct =
                (0..trial.len()).all(|a| (a + 1..trial.len()).all(|b| trial[a] != trial[b]));
            if distinct
                && choice.iter().any(|&o| o != 0)
                && let Ok(v) = self.index_value(grid, com, index, trial)
                && discard_below.is_none_or(|d| v >= d)
                && raises(v, current)
            {
                better.push((v, choice.clone()));
            }
            // The next combination (the last finger fastest).
            let mut k = options.len();
            loop {
                if k == 0 {
                    trial.copy_from_slice(&start);
                    break;
                }
                k -= 1;
                choice[k] += 1;
                if choice[k] < options[k].len() {
                    break;
                }
                choice[k] = 0;
            }
            if choice.iter().all(|&o| o == 0) {
                break;
            }
        }
        // Best first (ties: enumeration order); the first the hand holds with every finger
        // placed together wins.
        better.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (v, choice) in better {
            let moves: Vec<(usize, usize)> = choice
                .iter()
                .enumerate()
                .filter_map(|(k, &o)| options[k][o].map(|c| (k, c)))
                .collect();
            if self.jointly_clear(grid, reach, &moves)? {
                return Ok(Some((v, moves)));
            }
        }
        Ok(None)
    }

    /// Whether the fingers, after `moves` (`(finger, contour index)`) all at once, each
    /// reach their targets clear of the palm, the ground and one another.
    fn jointly_clear(
        &self,
        grid: &SurfaceGrid,
        reach: &HandReach<'_>,
        moves: &[(usize, usize)],
    ) -> Result<bool, PlannerError> {
        let cap = self.params.reach.unreachable_magnitude;
        let mut trial_reach = reach.clone();
        let mut targets = self.targets.clone();
        for &(k, c) in moves {
            trial_reach.commit(k, &self.candidates[k][c])?;
            targets[k] = self.contours[k][c];
        }
        for (k, &j) in targets.iter().enumerate() {
            let cand = trial_reach.evaluate(k, &grid.points[j], &grid.normals[j])?;
            if !cand.reachable || cand.collision >= cap {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The contour points each finger may take in a pair move ([`PairMoves`]): all of
    /// them, the best `m` single moves of `single` (sorted here, best first, ties by
    /// contour order), or none.
    fn pair_candidates(&self, single: &mut [Vec<(f64, usize)>]) -> Option<Vec<Vec<usize>>> {
        match self.params.pair_moves {
            PairMoves::WhenSingleMovesStop => Some(
                (0..self.fingers.len())
                    .map(|k| (0..self.contours[k].len()).collect())
                    .collect(),
            ),
            PairMoves::BestSingleMoves(m) => Some(
                single
                    .iter_mut()
                    .map(|v| {
                        v.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
                        let mut c: Vec<usize> = v.iter().take(m).map(|x| x.1).collect();
                        c.sort_unstable();
                        c
                    })
                    .collect(),
            ),
            PairMoves::Never => None,
        }
    }

    /// No single finger improves the index: the best pair of reachable contour points of
    /// two fingers moving together that raises it above `value`, as
    /// `(value, finger a, contour a, finger b, contour b)`. `trial` is restored.
    fn best_pair_move(
        &self,
        grid: &SurfaceGrid,
        com: Point3,
        index: &dyn GraspQualityIndex,
        value: f64,
        pair_candidates: &[Vec<usize>],
        trial: &mut [usize],
    ) -> Option<(f64, usize, usize, usize, usize)> {
        let n = self.fingers.len();
        let mut best: Option<(f64, usize, usize, usize, usize)> = None;
        for a in 0..n {
            for b in a + 1..n {
                for &ca in &pair_candidates[a] {
                    let ja = self.contours[a][ca];
                    if !self.candidates[a][ca].reachable || trial.contains(&ja) {
                        continue;
                    }
                    for &cb in &pair_candidates[b] {
                        let jb = self.contours[b][cb];
                        if !self.candidates[b][cb].reachable || jb == ja || trial.contains(&jb) {
                            continue;
                        }
                        let (ka, kb) = (trial[a], trial[b]);
                        trial[a] = ja;
                        trial[b] = jb;
                        let v = self.index_value(grid, com, index, trial);
                        trial[a] = ka;
                        trial[b] = kb;
                        if let Ok(v) = v
                            && raises(v, value)
                            && best.is_none_or(|x| v > x.0)
                        {
                            best = Some((v, a, ca, b, cb));
                        }
                    }
                }
            }
        }
        best
    }

    /// The single-finger moves that raise `index` above `value` (the current targets'),
    /// reachability from the current palm ignored: `(finger, grid index)`, best first, at
    /// most [`INDEX_FOLLOW_CANDIDATES`]. Moves whose evaluation fails are skipped.
    pub(super) fn wanted_index_moves(
        &self,
        grid: &SurfaceGrid,
        com: Point3,
        index: &dyn GraspQualityIndex,
        value: f64,
    ) -> Vec<(usize, usize)> {
        let mut trial = self.targets.clone();
        let mut wanted: Vec<(f64, usize, usize)> = Vec::new();
        for k in 0..self.fingers.len() {
            for (c, &j) in self.contours[k].iter().enumerate() {
                if self.candidates[k][c].reachable || trial.contains(&j) {
                    continue;
                }
                let keep = trial[k];
                trial[k] = j;
                if let Ok(v) = self.index_value(grid, com, index, &trial)
                    && raises(v, value)
                {
                    wanted.push((v, k, j));
                }
                trial[k] = keep;
            }
        }
        // Best first; ties by finger and grid index, so the order is deterministic.
        wanted.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        wanted
            .into_iter()
            .take(INDEX_FOLLOW_CANDIDATES)
            .map(|(_, k, j)| (k, j))
            .collect()
    }

    pub(super) fn index_value(
        &self,
        grid: &SurfaceGrid,
        com: Point3,
        index: &dyn GraspQualityIndex,
        targets: &[usize],
    ) -> Result<f64, PlannerError> {
        let contacts: Vec<Contact> = targets
            .iter()
            .map(|&i| Contact {
                position: grid.points[i],
                normal: grid.normals[i],
                model: self.params.contact_model,
            })
            .collect();
        Ok(index.evaluate(&GraspQuery {
            contacts: &contacts,
            center_of_mass: com,
        })?)
    }

    /// One more pass of a scalar index over `grid` (normally the last snapshot, already
    /// optimised) with contours `rings` wide instead of
    /// [`LocalPlannerParams::contour_rings`]: the same steepest ascent as
    /// [`optimise`](Self::optimise) (single and two-finger moves, palm re-placement and
    /// following), across wider steps, so the final grasp leaves the shallow maxima of the
    /// narrow contour. It starts from the current optimum and only takes improving moves (a
    /// target the final palm does not reach is still repaired). It counts as one more pass
    /// in [`LocalGrasp::snapshots`]. Errors: `rings` below the contour's
    /// ([`PlannerError::InvalidParameter`]) and those of [`optimise`](Self::optimise). The
    /// force field is meant for the thesis' 2-ring and has its own final step
    /// ([`refine_sub_grid`](Self::refine_sub_grid)).
    pub fn polish_index(
        &mut self,
        grid: &SurfaceGrid,
        index: &dyn GraspQualityIndex,
        rings: usize,
    ) -> Result<SnapshotInfo, PlannerError> {
        self.polish_index_with(grid, index, rings, self.params.pair_moves)
    }

    /// [`polish_index`](Self::polish_index) with the two-finger moves set for this pass
    /// only (e.g. [`PairMoves::Never`] for a cheaper climb).
    pub fn polish_index_with(
        &mut self,
        grid: &SurfaceGrid,
        index: &dyn GraspQualityIndex,
        rings: usize,
        pair_moves: PairMoves,
    ) -> Result<SnapshotInfo, PlannerError> {
        let pairs = std::mem::replace(&mut self.params.pair_moves, pair_moves);
        let info = self.polish_rings(grid, index, rings);
        self.params.pair_moves = pairs;
        info
    }

    pub(super) fn polish_rings(
        &mut self,
        grid: &SurfaceGrid,
        index: &dyn GraspQualityIndex,
        rings: usize,
    ) -> Result<SnapshotInfo, PlannerError> {
        if rings < self.params.contour_rings {
            return Err(PlannerError::InvalidParameter {
                name: "rings",
                value: rings as f64,
                expected: "at least LocalPlannerParams::contour_rings",
            });
        }
        let narrow = std::mem::replace(&mut self.params.contour_rings, rings);
        let info = self.optimise(grid, LocalRule::Index(index));
        self.params.contour_rings = narrow;
        info
    }
}

/// Whether moving from contacts `before` to `after` (world points, outward normals) loses the
/// planar force closure `before` had (Table 3.1's Q3 > 0 about the centre of mass `com`): the
/// sub-grid refinement's guard. A layout whose quality cannot be computed has no closure.
/// Whether index value `v` raises `value` by more than round-off (a relative 1e-12): the
/// rule every index move and palm following takes a change by.
pub(super) fn raises(v: f64, value: f64) -> bool {
    v > value + 1e-12 * value.abs().max(1e-12)
}
