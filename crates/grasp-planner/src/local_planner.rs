//! The local planner (thesis Sec. 3.4): fingertips floating at δ_f above the surface while
//! it is being reconstructed, moved from reticulum point to reticulum point by the force
//! field of eq. (3.2) — or by any [`GraspQualityIndex`] — until a local optimum, snapshot
//! after snapshot.
//!
//! **Per snapshot.** The palm is placed for the current targets — for the middle of each
//! finger's final approach, between the floating point δ_f above the target and the
//! touching point ([`touching_point`](crate::touching_point)) where the approach ends, so
//! both are within reach ([`place_palm`](crate::place_palm)) — and kept fixed while the
//! targets move on this snapshot. A new placement is kept only if it reaches the targets
//! (floating and touching points) or the old one does not either; a target still out of
//! reach is **repaired** — the finger moves to the nearest reachable, collision-free
//! point of its contour (or of wider rings) — before the fingers move and again at the end,
//! where the palm may also be re-placed for the floating, then the touching points. The
//! snapshot's `reachable` is the final verdict. The planner's
//! configuration is always the floating one, and a snapshot's `reachable` says whether the
//! final targets are reached, floating and touching, from the final palm pose. Each finger's *contour* (Fig. 3.9, [`contour_of`](crate::contour_of)) is
//! evaluated by the hand ([`HandReach`]): reachability and the kinematic-barrier magnitudes.
//! Then, with the force field ([`LocalRule::ForceField`]):
//! 1. the field f_i and its tangential part f'_i = f_i − (f_iᵀ v_i) v_i are evaluated
//!    (eq. (3.2); the barriers from the contour);
//! 2. every finger with ‖f'_i‖ > σ_f moves to the reachable contour point whose direction
//!    from the current target is best aligned with f'_i (positive alignment only) — in turn
//!    (Gauss–Seidel), and only if the move lowers the finger's predicted ‖f'_i‖ (the field
//!    at the trial layout plus the finger's current barrier force); otherwise the next best
//!    aligned neighbour is tried. A step longer than the wanted displacement would overshoot
//!    and is refused;
//! 3. repeat until every ‖f'_i‖ ≤ σ_f (**at rest**: the local optimum for this snapshot), no
//!    finger can move (**stuck**), or the move cap. When the fingers are stuck only because
//!    the points the field wants are out of reach *from this palm*, the ideal arm follows:
//!    the palm is placed for the wanted targets (the same rule, reachability and the
//!    barriers of this palm ignored) and, if the hand reaches all of them from there, the
//!    palm and the fingers move together and the optimisation goes on (a palm placement). (Beyond the thesis; [`PalmFollowing::Off`] gives the thesis' planner, whose fingers stop there.) On a discretised surface the force can
//!    stay above σ_f while the wanted displacement is shorter than a grid step, and the
//!    finger hops back and forth: when a configuration repeats, the moves that closed the
//!    cycle become *tabu* for this placement, the other fingers go on, and the best
//!    configuration seen (smallest max ‖f'_i‖) is kept (**cycle**).
//!
//! With a scalar index ([`LocalRule::Index`], e.g. App. A's Mirtich–Canny index), each
//! iteration takes the one single-finger move, over every finger's reachable contour
//! points, that increases the index most (steepest ascent; ties go to the first finger,
//! then the first contour point); when no single finger improves it, the best improving
//! move of two fingers together is taken (coupled contacts: one finger alone may lose
//! what two gain); the snapshot ends when neither improves anything, and the palm is
//! re-placed for the new targets while the index still climbs. At a maximum for the
//! palm placed for the current targets, the ideal arm follows the index as it follows the
//! force field: the improving single-finger moves this palm does not reach are tried, best
//! first (at most [`INDEX_FOLLOW_CANDIDATES`]), each with the palm placed for the targets
//! after it; the first the hand reaches from its palm is taken and the climb goes on.
//! Failing that, each is tried again with the other fingers the new palm misses stepping to
//! their nearest reachable contour points, from the placements for the approaches' middles,
//! floating points and touching points, and taken if the index still improves.
//!
//! (Until 2026-12-13 each finger in turn took its best move, Gauss–Seidel. On Table 3.1's
//! index-driven rows the single best move does better on the bottle with k_cm = 1 — Q2
//! ratio 0.53 → 1.17, Q3 0.91 → 0.97 — and worse with k_cm = 0 — Q1 1.05 → 0.87, Q3
//! 1.10 → 0.98; the koala's ratios stay ≥ 0.83. `cargo xtask bench`.)
//!
//! **Wider steps at the end** (beyond the thesis). After the last snapshot,
//! [`LocalPlanner::polish_index`] runs the index's ascent once more with contours twice as
//! wide, so the final grasp leaves the shallow maxima of the narrow contour.
//!
//! **Kicks and re-climbs at the end** (beyond the thesis). Then
//! [`LocalPlanner::iterate_index`] runs an iterated local search: single-finger jumps beyond the final pass's reach, ranked by the
//! kicked grasp's index, each re-climbed by [`optimise`](LocalPlanner::optimise) and the
//! wider final pass; the best re-climbed grasp the hand reaches replaces the current one if
//! it raises the index. On Table 3.1's index-driven rows this lifts the smallest ratio from
//! 0.83 to 0.99 and the bottle's k_cm = 0 Q1 from 0.87 to 1.11 of the global search
//! (`cargo xtask bench`).
//!
//! **Below the grid** (beyond the thesis). After the last snapshot,
//! [`LocalPlanner::refine_sub_grid`] moves the force field's rest point between the grid
//! points ([`refine_force_field`]: the contacts on local quadric patches of the surface,
//! Levenberg–Marquardt on f'_i = 0), checked against the hand; the reticulum's resolution
//! (≈ 9.5° of longitude with n_s ≈ 1500) no longer limits how equilateral a grasp can be.
//!
//! **Across snapshots.** Targets are carried over by reticulum index (the reticulum's
//! topology never changes); the newest snapshot is optimised from the previous optimum. The
//! planner ends when the caller stops feeding snapshots (the reconstruction's equilibrium).
//! Every move is recorded ([`TargetVisit`]) so the trajectory generator can build the
//! fingertip paths of Sec. 3.5.
//!
//! The centre of mass c_m is the mean of the snapshot's points (the reticulum samples the
//! surface nearly uniformly in area, so this is its area centroid).

mod force_field_rule;
mod index_rule;
mod iterated_search;
mod level_start;
mod palm_following;
mod sub_grid;
mod verification;

use force_field_rule::finite_or_cap;
use index_rule::raises;
use palm_following::ApproachPoint;
pub(crate) use palm_following::placement_points;
use verification::nearest_reachable;

use std::collections::HashSet;

use grasp_core::{
    Contact, ContactModel, GraspQualityIndex, GraspQuery, Isometry3, Point3, SurfaceGrid, Unit,
    Vector3,
};
use grasp_quality::{
    BarrierMagnitudes, ForceFieldInput, ForceFieldOutput, ForceFieldParams, KinematicBarrier,
    evaluate_force_field,
};
use hand_model::Hand;

use crate::contour::{contour_of, rings_of};
use crate::error::PlannerError;
use crate::hand_reach::{HandReach, HandReachParams, ReachCandidate};
use crate::palm_placement::{PalmPlacementParams, place_palm, plane_normal_toward};
use crate::sub_grid_refinement::{SubGridInfo, SubGridParams, SubGridStop, refine_force_field};

pub use iterated_search::{IteratedSearchInfo, IteratedSearchParams};
pub use level_start::{LevelClimb, better_climb, climb_level_starts};

/// How many of the improving moves a palm does not reach ([`LocalRule::Index`] at a local
/// maximum for this palm) are tried with a palm placed for them, best first. Near the edge of
/// the hand's reach most of a contour is out of reach and the best moves are often not the
/// ones a re-placed palm can follow: with 4 the bottle's k_cm = 0 Q2 and Q3 searches stopped
/// at 1.94 and 0.53, with 12 they reach 2.11 and 0.66 (Table 3.1, `cargo xtask bench`).
const INDEX_FOLLOW_CANDIDATES: usize = 12;

/// Parameters of the [`LocalPlanner`]; `Default` gives the thesis' values (k_Π = k_cm =
/// k_e = k_a = 1, σ_f = 0.002 N, δ_f = 0.02 m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPlannerParams {
    /// The force field's gains and threshold σ_f (eq. (3.2)).
    pub force_field: ForceFieldParams,
    /// Reachability and kinematic barriers (δ_f lives here).
    pub reach: HandReachParams,
    /// Palm placement.
    pub palm: PalmPlacementParams,
    /// The side the palm comes from (`world`, unit; default +z, from above).
    pub approach: Unit<Vector3>,
    /// Move cap per palm placement (default 400).
    pub max_moves_per_snapshot: usize,
    /// Palm placements per snapshot (default 3): when the fingers stop short of rest (stuck
    /// or cycling) after moving, the ideal arm re-places the palm for the new targets and
    /// the fingers continue.
    pub max_palm_placements: usize,
    /// Contact model of the contacts handed to a scalar [`LocalRule::Index`]
    /// (default hard finger, μ = 0.5).
    pub contact_model: ContactModel,
    /// The length unit (m) positions are expressed in when the force field is evaluated
    /// (default 1e-3: millimetres). Eq. (3.2) mixes lengths (f_Π, f_cm) with an angle (f_e)
    /// and a unit vector (f_a) under unit gains; in metres the plane and centre-of-mass terms
    /// would be a thousand times weaker than the others and k_Π = k_cm = 1 would have no
    /// visible effect, whereas the thesis reports that k_cm = 1 puts the grasp plane through
    /// the centre of mass. Millimetres reproduce that behaviour; σ_f stays 0.002 N.
    pub length_unit: f64,
    /// Reticulum rings a finger may move across in one step (default 2: the contour of
    /// Fig. 3.9, [`contour_of`](crate::contour_of)). Wider rings (more IK per step) let an
    /// index-driven local search ([`LocalRule::Index`]) step over the shallow optima of the
    /// 2-ring; the force field is meant for the thesis' 2-ring.
    pub contour_rings: usize,
    /// The sub-grid refinement of the force field's final rest point
    /// ([`LocalPlanner::refine_sub_grid`], module [`refine_force_field`]); `None` keeps the
    /// contacts on grid points as in the thesis. Default: on, with its default parameters.
    pub sub_grid: Option<SubGridParams>,
    /// The iterated local search that ends an index-driven plan after the wider final pass
    /// ([`LocalPlanner::iterate_index`]; the pipeline runs it
    /// for [`LocalRule::Index`] rules only). `None` ends the plan with the final pass.
    /// Default: on, with its default parameters.
    pub iterated_search: Option<IteratedSearchParams>,
    /// Whether an index-driven step tries two fingers moving together when no single
    /// finger raises the index (default [`PairMoves::WhenSingleMovesStop`]). The pair scan
    /// costs O(n² C²) index evaluations for n fingers and C contour points — most of an
    /// index pass on 4-ring contours.
    pub pair_moves: PairMoves,
    /// Whether the ideal arm follows the moves a rule wants beyond the current palm's reach
    /// (module doc; default [`PalmFollowing::BeyondReach`]).
    pub palm_following: PalmFollowing,
    /// The moves an index-driven step chooses among (default
    /// [`IndexMoves::SteepestAscent`]).
    pub index_moves: IndexMoves,
    /// The passes that end an index-driven plan on the final surface (default
    /// [`FinalPass::WiderContours`]); the pipeline reads it.
    pub final_pass: FinalPass,
}

/// The moves of an index-driven step ([`LocalPlannerParams::index_moves`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum IndexMoves {
    /// The one best improving single-finger move, else two fingers together
    /// ([`LocalPlannerParams::pair_moves`]).
    #[default]
    SteepestAscent,
    /// App. A's rule as the thesis writes it: every combination of the fingers' contours
    /// (each finger at its current point or one of its reachable contour points, all moving
    /// at once); combinations whose index is below `discard_below` are discarded (the
    /// Mirtich–Canny index is negative exactly when CEI > Φ_CEI or EEGI > Φ_EEGI, so
    /// `Some(0.0)` discards those); the best remaining combination is taken if it raises
    /// the index, and the snapshot ends when it does not or when every combination is
    /// discarded. Costs ∏ (C_k + 1) index evaluations per step for contours of C_k points.
    AllFingersTogether {
        /// The smallest index value of a candidate (`None`: none is discarded).
        discard_below: Option<f64>,
    },
}

/// The passes that end an index-driven plan ([`LocalPlannerParams::final_pass`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FinalPass {
    /// A pass with contours twice as wide ([`LocalPlanner::polish_index`]), then the
    /// iterated local search when [`LocalPlannerParams::iterated_search`] is set (beyond
    /// the thesis).
    #[default]
    WiderContours,
    /// None: the plan ends with the last snapshot (the thesis).
    Off,
}

/// The ideal arm's following ([`LocalPlannerParams::palm_following`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PalmFollowing {
    /// When the fingers stop because the points the rule wants are out of this palm's
    /// reach, the palm is placed for them and the climb goes on (beyond the thesis).
    #[default]
    BeyondReach,
    /// The thesis' planner: the palm is placed for the targets at each placement of a
    /// snapshot and the fingers climb from it; a move out of its reach is not taken.
    Off,
}

/// Two-finger moves of an index-driven step ([`LocalPlannerParams::pair_moves`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PairMoves {
    /// When no single-finger move raises the index, the best improving pair of reachable
    /// contour points is taken (coupled contacts: one finger alone may lose force closure
    /// where two together gain).
    #[default]
    WhenSingleMovesStop,
    /// As [`WhenSingleMovesStop`](Self::WhenSingleMovesStop), over the pairs of each
    /// finger's `m` best single-move candidates only (by the index after the single move):
    /// `n² m²` evaluations instead of `n² C²`.
    BestSingleMoves(usize),
    /// Single-finger moves only.
    Never,
}

impl Default for LocalPlannerParams {
    fn default() -> Self {
        Self {
            force_field: ForceFieldParams::default(),
            reach: HandReachParams::default(),
            palm: PalmPlacementParams::default(),
            approach: Vector3::z_axis(),
            max_moves_per_snapshot: 400,
            max_palm_placements: 3,
            contact_model: ContactModel::HardFinger { friction: 0.5 },
            length_unit: 1e-3,
            contour_rings: 2,
            sub_grid: Some(SubGridParams::default()),
            iterated_search: Some(IteratedSearchParams::default()),
            pair_moves: PairMoves::default(),
            palm_following: PalmFollowing::default(),
            index_moves: IndexMoves::default(),
            final_pass: FinalPass::default(),
        }
    }
}

/// What moves the targets.
#[derive(Clone, Copy)]
pub enum LocalRule<'a> {
    /// The thesis' force field, eq. (3.2), with σ_f as the rest threshold.
    ForceField,
    /// Steepest ascent of any grasp-quality index over the contours (larger is better).
    Index(&'a dyn GraspQualityIndex),
}

impl std::fmt::Debug for LocalRule<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LocalRule::ForceField => write!(f, "ForceField"),
            LocalRule::Index(i) => write!(f, "Index({})", i.name()),
        }
    }
}

/// Why the optimisation of one snapshot stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotStop {
    /// Every tangential force is below σ_f (force field) or no move improves the index.
    AtRest,
    /// Some force is above σ_f but no reachable neighbour in its direction lowers it (the
    /// wanted displacement is shorter than a grid step, or the way is blocked): the discrete
    /// local optimum of this snapshot.
    Stuck,
    /// The discrete moves oscillated: the moves that closed cycles were forbidden and the
    /// rest settled; the best configuration seen is kept.
    Cycle,
    /// The move cap was hit.
    MoveCap,
}

/// What one [`LocalPlanner::optimise`] call did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SnapshotInfo {
    /// Field (or index) evaluations.
    pub iterations: usize,
    /// Finger moves.
    pub moves: usize,
    /// Final residual: max ‖f'_i‖ (N) for the force field (of the configuration the moves
    /// ended in, before a final reach repair); the negated index of the final targets
    /// otherwise.
    pub residual: f64,
    /// Why it stopped.
    pub stop: SnapshotStop,
    /// Whether every finger reaches its final target — floating and touching points — from
    /// the palm of this snapshot (`HandReach`).
    pub reachable: bool,
}

/// One recorded target of one finger.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TargetVisit {
    /// Snapshot counter (0 = the first optimised snapshot).
    pub snapshot: usize,
    /// Reticulum index.
    pub index: usize,
    /// The point (world, m) on that snapshot.
    pub position: Point3,
    /// Its outward unit normal.
    pub normal: Unit<Vector3>,
}

/// The planner's current (or final) grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalGrasp {
    /// Hand finger indices, in polygon order ([`polygon_order`](crate::polygon_order)).
    pub fingers: Vec<usize>,
    /// Reticulum index of each finger's target (after a sub-grid refinement, the grid point
    /// whose quadric patch holds the contact: the nearest one in its anchor's 1-ring).
    pub targets: Vec<usize>,
    /// The contact points and outward normals on the last snapshot (world): the targets'
    /// grid points, or the refined points between them after
    /// [`refine_sub_grid`](LocalPlanner::refine_sub_grid).
    pub contacts: Vec<(Point3, Unit<Vector3>)>,
    /// `T_world_palm` of the last snapshot.
    pub palm_pose: Isometry3,
    /// Full hand configuration reaching the floating points.
    pub q: Vec<f64>,
    /// Every target each finger visited, in order (the last is the final contact).
    pub history: Vec<Vec<TargetVisit>>,
    /// Snapshots optimised.
    pub snapshots: usize,
    /// Total moves.
    pub moves: usize,
    /// Total field (or index) evaluations.
    pub iterations: usize,
    /// Whether the hand reaches every final target, floating and touching, from
    /// `palm_pose` (the last snapshot's [`SnapshotInfo::reachable`]; false before any). A
    /// sub-grid refinement keeps only contacts the hand reaches from the same palm, so the
    /// verdict holds for the refined contacts too.
    pub reachable: bool,
    /// The sub-grid refinement, if one ran after the last snapshot.
    pub sub_grid: Option<SubGridInfo>,
    /// The iterated local search, if one ran after the last snapshot.
    pub iterated_search: Option<IteratedSearchInfo>,
}

/// The local planner's state (module doc).
#[derive(Debug, Clone)]
pub struct LocalPlanner<'h> {
    hand: &'h Hand,
    fingers: Vec<usize>,
    targets: Vec<usize>,
    params: LocalPlannerParams,
    q: Vec<f64>,
    palm_pose: Isometry3,
    history: Vec<Vec<TargetVisit>>,
    snapshots: usize,
    moves: usize,
    iterations: usize,
    reachable: bool,
    grid_len: usize,
    last_contacts: Vec<(Point3, Unit<Vector3>)>,
    sub_grid: Option<SubGridInfo>,
    iterated_search: Option<IteratedSearchInfo>,
    // Scratch, reused across iterations.
    contours: Vec<Vec<usize>>,
    contour_points: Vec<Vec<(Point3, Unit<Vector3>)>>,
    candidates: Vec<Vec<ReachCandidate>>,
    output: ForceFieldOutput,
    trial_output: ForceFieldOutput,
}

impl<'h> LocalPlanner<'h> {
    /// Starts on snapshot `grid` with the fingers `fingers` (hand finger indices, any order:
    /// they are sorted into [`polygon_order`](crate::polygon_order)) at the reticulum points nearest `initial` (e.g. the preshape's initial grasp,
    /// Sec. 3.4.1, in any order: the cyclic assignment to the fingers that the hand reaches
    /// best is taken).
    ///
    /// Errors: fewer than 2 or more fingers than the hand has, a surface with fewer points
    /// than fingers, and [`PlannerError::Unreachable`] when no assignment is reachable.
    pub fn new(
        hand: &'h Hand,
        fingers: &[usize],
        grid: &SurfaceGrid,
        initial: &[Point3],
        params: LocalPlannerParams,
    ) -> Result<Self, PlannerError> {
        check_start(hand, fingers, grid, initial, &params)?;
        let fingers = &crate::palm_placement::polygon_order(hand, fingers)?[..];
        let idx = counter_clockwise_grid_points(grid, initial, &params.approach);
        let n = fingers.len();
        let (targets, palm_pose, q) = best_cyclic_assignment(hand, fingers, grid, &idx, &params)?;
        let history = targets
            .iter()
            .map(|&i| {
                vec![TargetVisit {
                    snapshot: 0,
                    index: i,
                    position: grid.points[i],
                    normal: grid.normals[i],
                }]
            })
            .collect();
        Ok(Self {
            hand,
            fingers: fingers.to_vec(),
            targets,
            params,
            q,
            palm_pose,
            history,
            snapshots: 0,
            moves: 0,
            iterations: 0,
            reachable: false,
            grid_len: grid.points.len(),
            last_contacts: Vec::new(),
            sub_grid: None,
            iterated_search: None,
            contours: vec![Vec::new(); n],
            contour_points: vec![Vec::new(); n],
            candidates: vec![Vec::new(); n],
            output: ForceFieldOutput::with_fingers(n),
            trial_output: ForceFieldOutput::with_fingers(n),
        })
    }

    /// Starts like [`new`](Self::new) with the `n_fingers` fingers of the hand that reach the
    /// initial grasp best: every subset of that size (containing the finger named `thumb`,
    /// when the hand has one) is placed, and the one with the fewest unreachable contour
    /// points (then the smallest barrier sum, then the lowest finger indices) wins.
    /// Errors as [`new`](Self::new); [`PlannerError::Unreachable`] when no subset reaches.
    pub fn with_best_fingers(
        hand: &'h Hand,
        n_fingers: usize,
        grid: &SurfaceGrid,
        initial: &[Point3],
        params: LocalPlannerParams,
    ) -> Result<Self, PlannerError> {
        let total = hand.fingers().len();
        if n_fingers < 2 || n_fingers > total {
            return Err(PlannerError::FingerCount {
                requested: n_fingers,
                available: total,
            });
        }
        let thumb = hand.finger_index("thumb");
        let mut best: Option<((usize, f64), Self)> = None;
        let mut last_err = None;
        for mask in 0u32..(1 << total) {
            if mask.count_ones() as usize != n_fingers
                || thumb.is_some_and(|t| mask & (1 << t) == 0)
            {
                continue;
            }
            let set: Vec<usize> = (0..total).filter(|f| mask & (1 << f) != 0).collect();
            match Self::new(hand, &set, grid, initial, params) {
                Ok(planner) => {
                    // A subset with more unreachable points than the best so far cannot win:
                    // its evaluation stops there.
                    let limit = best.as_ref().map(|(b, _)| b.0);
                    if let Some(score) = planner.reach_score(grid, limit)?
                        && best
                            .as_ref()
                            .is_none_or(|(b, _)| score.0 < b.0 || (score.0 == b.0 && score.1 < b.1))
                    {
                        best = Some((score, planner));
                    }
                }
                Err(e @ PlannerError::Unreachable { .. }) => last_err = Some(e),
                Err(e) => return Err(e),
            }
        }
        match best {
            Some((_, planner)) => Ok(planner),
            None => Err(last_err.unwrap_or(PlannerError::FingerCount {
                requested: n_fingers,
                available: total,
            })),
        }
    }

    /// (unreachable contour points, barrier sum) of the current targets; `None` as soon as
    /// more than `limit` points are unreachable.
    fn reach_score(
        &self,
        grid: &SurfaceGrid,
        limit: Option<usize>,
    ) -> Result<Option<(usize, f64)>, PlannerError> {
        let mut reach = self.hand_reach()?;
        let mut contour = Vec::new();
        let (mut bad, mut sum) = (0, 0.0);
        for (k, &t) in self.targets.iter().enumerate() {
            contour_of(grid, t, &mut contour);
            for &j in &contour {
                let c = reach.evaluate(k, &grid.points[j], &grid.normals[j])?;
                if c.reachable {
                    sum += c.total().min(self.params.reach.unreachable_magnitude * 3.0);
                } else {
                    bad += 1;
                    if limit.is_some_and(|l| bad > l) {
                        return Ok(None);
                    }
                }
            }
        }
        Ok(Some((bad, sum)))
    }

    /// The current targets (reticulum indices, one per finger).
    pub fn targets(&self) -> &[usize] {
        &self.targets
    }

    /// The centre of mass of snapshot `grid` (module doc), checking that it is a snapshot of
    /// the planner's reticulum ([`PlannerError::Surface`] otherwise, or if it is empty).
    fn snapshot_center_of_mass(&self, grid: &SurfaceGrid) -> Result<Point3, PlannerError> {
        if grid.points.len() != self.grid_len {
            return Err(PlannerError::Surface {
                reason: format!(
                    "snapshot has {} points, the planner started on {}",
                    grid.points.len(),
                    self.grid_len
                ),
            });
        }
        grid.centroid().ok_or(PlannerError::Surface {
            reason: "empty snapshot".into(),
        })
    }

    /// Optimises the targets on snapshot `grid` to a local optimum (module doc).
    pub fn optimise(
        &mut self,
        grid: &SurfaceGrid,
        rule: LocalRule<'_>,
    ) -> Result<SnapshotInfo, PlannerError> {
        let com = self.snapshot_center_of_mass(grid)?;
        let mut info = SnapshotInfo {
            iterations: 0,
            moves: 0,
            residual: f64::INFINITY,
            stop: SnapshotStop::MoveCap,
            reachable: false,
        };
        let snapshot = self.snapshots;
        for _ in 0..self.params.max_palm_placements.max(1) {
            let placed = self.targets.clone();
            let fit_reachable = self.place_palm_keeping_the_grasp(grid)?;
            // Targets the palm does not reach are repaired before the fingers move, so the
            // moves start from a grasp the hand holds.
            self.verify(grid, snapshot, &mut info)?;
            info.reachable = fit_reachable;
            let wanted = self.climb_for_this_palm(grid, com, rule, snapshot, &mut info)?;
            if self.params.palm_following == PalmFollowing::BeyondReach
                && self.follow_beyond_reach(
                    grid,
                    (com, rule),
                    snapshot,
                    &placed,
                    &wanted,
                    &mut info,
                )?
            {
                // The fingers moved with a palm placed for them; go on from there.
                continue;
            }
            // The force field at rest is the snapshot's optimum. An index at a local maximum
            // for this palm may climb further once the palm is re-placed for the new targets.
            let index_moved = matches!(rule, LocalRule::Index(_)) && self.targets != placed;
            if (info.stop == SnapshotStop::AtRest && !index_moved) || self.targets == placed {
                break;
            }
        }
        let before_verify = self.targets.clone();
        self.verify_from_the_best_palm(grid, snapshot, &mut info)?;
        if self.targets != before_verify
            && let LocalRule::Index(index) = rule
            && let Ok(v) = self.index_value(grid, com, index, &self.targets)
        {
            info.residual = -v;
        }
        self.snapshots += 1;
        self.moves += info.moves;
        self.iterations += info.iterations;
        self.last_contacts = self
            .targets
            .iter()
            .map(|&i| (grid.points[i], grid.normals[i]))
            .collect();
        Ok(info)
    }

    /// The climb of `rule` from the current palm (its iterations, moves, tabu cycles and the
    /// fall-back to the best configuration of a cycle or the move cap): `info.stop` says how
    /// it ended; the moves it wanted beyond this palm's reach are returned.
    fn climb_for_this_palm(
        &mut self,
        grid: &SurfaceGrid,
        com: Point3,
        rule: LocalRule<'_>,
        snapshot: usize,
        info: &mut SnapshotInfo,
    ) -> Result<WantedBeyondReach, PlannerError> {
        let mut reach = self.hand_reach()?;
        let mut seen: HashSet<Vec<usize>> = HashSet::new();
        seen.insert(self.targets.clone());
        // Moves (finger, from, to) that closed a cycle: forbidden for the rest of this
        // placement, so the other fingers keep going while the oscillation stops.
        let mut tabu: HashSet<(usize, usize, usize)> = HashSet::new();
        // The best configuration seen on this snapshot (residual, targets, joints): a cycle
        // or the move cap falls back to it (the fingers step back, which the history records).
        let mut best: Option<(f64, Vec<usize>, Vec<f64>)> = None;
        // Force field stuck on the reach of this palm: the moves the field wants, for a
        // palm placed for them (below).
        let mut lookahead: Vec<(usize, usize)> = Vec::new();
        // Index at a local maximum for this palm: single moves it would take from a
        // palm placed for them, best first.
        let mut index_wanted: Vec<(usize, usize)> = Vec::new();
        loop {
            info.iterations += 1;
            self.evaluate_contours(grid, &mut reach)?;
            let step = match rule {
                LocalRule::ForceField => {
                    self.force_field_step(grid, com, &tabu, info, &mut lookahead)?
                }
                LocalRule::Index(index) => {
                    self.index_step(grid, com, (index, &reach), info, &mut index_wanted)?
                }
            };
            let RuleStep::Moves(moved) = step else {
                info.stop = SnapshotStop::AtRest;
                break;
            };
            if best.as_ref().is_none_or(|b| info.residual < b.0) {
                best = Some((
                    info.residual,
                    self.targets.clone(),
                    reach.configuration().to_vec(),
                ));
            }
            if moved.is_empty() {
                info.stop = if tabu.is_empty() {
                    SnapshotStop::Stuck
                } else {
                    SnapshotStop::Cycle
                };
                break;
            }
            let mut steps = Vec::with_capacity(moved.len());
            for (k, c) in moved {
                let j = self.contours[k][c];
                steps.push((k, self.targets[k], j));
                let candidate = self.candidates[k][c].clone();
                self.step_finger(&mut reach, grid, snapshot, (k, j, &candidate))?;
                info.moves += 1;
            }
            if !seen.insert(self.targets.clone()) {
                tabu.extend(steps);
            }
            if info.moves >= self.params.max_moves_per_snapshot {
                info.stop = SnapshotStop::MoveCap;
                break;
            }
        }
        if matches!(info.stop, SnapshotStop::Cycle | SnapshotStop::MoveCap)
            && let Some((residual, targets, q)) = best
            && residual < f64::INFINITY
        {
            // Fall back to the best configuration of the cycle; its history ends there.
            info.residual = residual;
            self.targets = targets;
            reach.set_configuration(&q)?;
            self.end_histories_on_targets(grid, snapshot);
        }
        self.q = reach.configuration().to_vec();
        Ok(WantedBeyondReach {
            lookahead,
            index_wanted,
        })
    }

    /// Moves finger `k` to reticulum point `j` with the joints of `candidate` (its
    /// evaluation), recording the visit.
    fn step_finger(
        &mut self,
        reach: &mut HandReach<'_>,
        grid: &SurfaceGrid,
        snapshot: usize,
        (k, j, candidate): (usize, usize, &ReachCandidate),
    ) -> Result<(), PlannerError> {
        reach.commit(k, candidate)?;
        self.visit(grid, snapshot, k, j);
        Ok(())
    }

    /// Appends each finger's target (on `grid`, stamped `snapshot`) to its history where the
    /// history does not already end there, so every history ends on its target.
    fn end_histories_on_targets(&mut self, grid: &SurfaceGrid, snapshot: usize) {
        for (k, h) in self.history.iter_mut().enumerate() {
            let j = self.targets[k];
            if h.last().is_none_or(|v| v.index != j) {
                h.push(TargetVisit {
                    snapshot,
                    index: j,
                    position: grid.points[j],
                    normal: grid.normals[j],
                });
            }
        }
    }

    /// Finger `k`'s target becomes grid point `j` of snapshot `snapshot`, recorded in its
    /// history.
    fn visit(&mut self, grid: &SurfaceGrid, snapshot: usize, k: usize, j: usize) {
        self.targets[k] = j;
        self.history[k].push(TargetVisit {
            snapshot,
            index: j,
            position: grid.points[j],
            normal: grid.normals[j],
        });
    }

    /// The hand at the current palm pose and joints, for evaluating targets.
    fn hand_reach(&self) -> Result<HandReach<'h>, PlannerError> {
        HandReach::new(
            self.hand,
            &self.fingers,
            self.palm_pose,
            self.q.clone(),
            self.params.reach,
        )
    }

    /// Whether every current target is reached (floating and touching), without a fingertip
    /// collision, from the current palm.
    fn reaches_all(&self, grid: &SurfaceGrid) -> Result<bool, PlannerError> {
        self.reaches(grid, &self.targets)
    }

    /// Whether every one of `targets` is reached (floating and touching), without a
    /// fingertip collision, from the current palm.
    fn reaches(&self, grid: &SurfaceGrid, targets: &[usize]) -> Result<bool, PlannerError> {
        let mut reach = self.hand_reach()?;
        for (k, &i) in targets.iter().enumerate() {
            let c = reach.evaluate(k, &grid.points[i], &grid.normals[i])?;
            if !c.reachable || !c.collision.is_finite() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    fn evaluate_contours(
        &mut self,
        grid: &SurfaceGrid,
        reach: &mut HandReach<'_>,
    ) -> Result<(), PlannerError> {
        let cap = self.params.reach.unreachable_magnitude;
        for k in 0..self.fingers.len() {
            rings_of(
                grid,
                self.targets[k],
                self.params.contour_rings,
                &mut self.contours[k],
            );
            self.contour_points[k].clear();
            self.candidates[k].clear();
            for &j in &self.contours[k] {
                let (p, nrm) = (grid.points[j], grid.normals[j]);
                let mut c = reach.evaluate(k, &p, &nrm)?;
                c.joint_limit = finite_or_cap(c.joint_limit, cap);
                c.singularity = finite_or_cap(c.singularity, cap);
                c.collision = finite_or_cap(c.collision, cap);
                self.contour_points[k].push((p, nrm));
                self.candidates[k].push(c);
            }
        }
        Ok(())
    }

    /// The current grasp (after the last [`optimise`](Self::optimise)).
    pub fn grasp(&self) -> LocalGrasp {
        LocalGrasp {
            fingers: self.fingers.clone(),
            targets: self.targets.clone(),
            contacts: self.last_contacts.clone(),
            palm_pose: self.palm_pose,
            q: self.q.clone(),
            history: self.history.clone(),
            snapshots: self.snapshots,
            moves: self.moves,
            iterations: self.iterations,
            reachable: self.reachable,
            sub_grid: self.sub_grid,
            iterated_search: self.iterated_search,
        }
    }
}

/// The moves a climb wanted beyond its palm's reach, for a palm placed for them.
struct WantedBeyondReach {
    /// The force field stuck on this palm's reach: the moves the field wants.
    lookahead: Vec<(usize, usize)>,
    /// An index at a maximum for this palm: its improving single moves, best first.
    index_wanted: Vec<(usize, usize)>,
}

/// What one iteration of a rule decided.
enum RuleStep {
    /// The snapshot's optimum for this palm.
    AtRest,
    /// Moves `(finger, index into its contour)` to take, in order.
    Moves(Vec<(usize, usize)>),
}

/// The checks of [`LocalPlanner::new`]: the parameters, the finger count, one initial point
/// per finger, and a surface with at least two points per finger.
fn check_start(
    hand: &Hand,
    fingers: &[usize],
    grid: &SurfaceGrid,
    initial: &[Point3],
    params: &LocalPlannerParams,
) -> Result<(), PlannerError> {
    params.reach.validate()?;
    if let Some(sub_grid) = &params.sub_grid {
        sub_grid.validate()?;
    }
    if let Some(search) = &params.iterated_search {
        search.validate()?;
    }
    if params.contour_rings == 0 {
        return Err(PlannerError::InvalidParameter {
            name: "contour_rings",
            value: 0.0,
            expected: ">= 1",
        });
    }
    if !(params.length_unit.is_finite() && params.length_unit > 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "length_unit",
            value: params.length_unit,
            expected: "finite and > 0",
        });
    }
    let sigma = params.force_field.sigma_f;
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "sigma_f",
            value: sigma,
            expected: "finite and >= 0",
        });
    }
    if fingers.len() < 2 || fingers.len() > hand.fingers().len() {
        return Err(PlannerError::FingerCount {
            requested: fingers.len(),
            available: hand.fingers().len(),
        });
    }
    if initial.len() != fingers.len() {
        return Err(PlannerError::LengthMismatch {
            what: "initial points per finger",
            expected: fingers.len(),
            found: initial.len(),
        });
    }
    if grid.points.len() < 2 * fingers.len() {
        return Err(PlannerError::Surface {
            reason: format!("{} points for {} fingers", grid.points.len(), fingers.len()),
        });
    }
    Ok(())
}

/// The reticulum points nearest to `initial` (distinct, in order of `initial`), sorted
/// counter-clockwise about their plane's normal toward `approach`.
fn counter_clockwise_grid_points(
    grid: &SurfaceGrid,
    initial: &[Point3],
    approach: &Unit<Vector3>,
) -> Vec<usize> {
    let mut idx: Vec<usize> = Vec::with_capacity(initial.len());
    for p in initial {
        let best = (0..grid.points.len())
            .filter(|i| !idx.contains(i))
            .min_by(|&a, &b| {
                (grid.points[a] - p)
                    .norm_squared()
                    .total_cmp(&(grid.points[b] - p).norm_squared())
            })
            .unwrap_or(0);
        idx.push(best);
    }
    let pts: Vec<Point3> = idx.iter().map(|&i| grid.points[i]).collect();
    let normal = plane_normal_toward(&pts, approach);
    let centre = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / pts.len() as f64;
    let (u, v) = plane_basis(&normal);
    let angle = |p: &Point3| {
        let d = p.coords - centre;
        d.dot(&v).atan2(d.dot(&u))
    };
    idx.sort_by(|&a, &b| angle(&grid.points[a]).total_cmp(&angle(&grid.points[b])));
    idx
}

/// The cyclic assignment of the grid points `idx` to the (polygon-ordered) `fingers` that
/// the hand reaches best (smallest worst palm-placement residual), with its palm pose and
/// configuration. Errors with [`PlannerError::Unreachable`] when even that one is far beyond
/// the barrier's reach.
fn best_cyclic_assignment(
    hand: &Hand,
    fingers: &[usize],
    grid: &SurfaceGrid,
    idx: &[usize],
    params: &LocalPlannerParams,
) -> Result<(Vec<usize>, Isometry3, Vec<f64>), PlannerError> {
    let n = fingers.len();
    let mut best: Option<(f64, Vec<usize>, Isometry3, Vec<f64>)> = None;
    // Idle fingers parked open, out of the grasping fingers' way.
    let q0 = hand.grasp_start_configuration(fingers);
    for shift in 0..n {
        let assigned: Vec<usize> = (0..n).map(|k| idx[(k + shift) % n]).collect();
        let points = placement_points(hand, fingers, &params.reach, &assigned, grid);
        let fit = place_palm(hand, fingers, &points, &params.approach, &q0, &params.palm)?;
        let worst = fit.residuals.iter().copied().fold(0.0, f64::max);
        if best.as_ref().is_none_or(|b| worst < b.0) {
            best = Some((worst, assigned, fit.palm_pose, fit.q));
        }
    }
    let (worst, targets, palm_pose, q) = best.expect("n >= 2 shifts");
    // Far beyond the barrier's reach: the object does not fit the hand.
    let limit = 0.25 * params.reach.delta_f.max(0.01);
    if worst > limit {
        return Err(PlannerError::Unreachable {
            reason: format!(
                "the initial grasp of {n} fingers cannot be reached from any palm placement \
                     (object too big or too small for the hand?)"
            ),
            best_residual_m: worst,
        });
    }
    Ok((targets, palm_pose, q))
}

/// The `n_fingers` fingers the local planner would start with on `surface` for the initial
/// grasp `initial` (each point moved to its nearest surface point):
/// [`LocalPlanner::with_best_fingers`]'s subset, in its order. The serial approach plans with
/// the same fingers as the parallel one.
pub fn best_fingers_near(
    hand: &Hand,
    n_fingers: usize,
    surface: &SurfaceGrid,
    initial: &[Point3],
    params: LocalPlannerParams,
) -> Result<Vec<usize>, PlannerError> {
    let points: Vec<Point3> = initial
        .iter()
        .map(|p| {
            *surface
                .points
                .iter()
                .min_by(|a, b| (*a - p).norm_squared().total_cmp(&(*b - p).norm_squared()))
                .unwrap_or(p)
        })
        .collect();
    let planner = LocalPlanner::with_best_fingers(hand, n_fingers, surface, &points, params)?;
    Ok(planner.grasp().fingers)
}

/// An orthonormal basis (u, v) of the plane with unit normal `n`, with u × v = n.
pub fn plane_basis(n: &Unit<Vector3>) -> (Vector3, Vector3) {
    let a = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = (a - n.into_inner() * n.dot(&a)).normalize();
    let v = n.cross(&u);
    (u, v)
}
