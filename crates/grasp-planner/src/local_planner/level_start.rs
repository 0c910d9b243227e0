//! Level starts (beyond the thesis): initial grasps on the final surface that do not depend
//! on the run, for index-driven climbs beside the one from the force field's rest point.

use grasp_core::{GraspQualityIndex, Point3, SurfaceGrid, Unit, Vector3};
use hand_model::Hand;

use super::{LocalPlanner, LocalPlannerParams, PairMoves, SnapshotInfo, plane_basis};
use crate::error::PlannerError;

impl<'h> LocalPlanner<'h> {
    /// A planner started on `grid` from a level grasp turned by `turn` (rad) about
    /// `approach`: per finger `k`, the grid point farthest from the surface's centroid along
    /// the direction at angle `turn + 2πk/n` in the plane normal to `approach`, among the
    /// points within 5 mm of that plane through the centroid (10, 20 mm when none is); the
    /// fingers that reach it best ([`with_best_fingers`](Self::with_best_fingers)). `None`
    /// when the grid has no centroid, no such points, two fingers on one point, or the hand
    /// reaches no placement for them.
    pub fn from_level_start(
        hand: &'h Hand,
        n_fingers: usize,
        grid: &SurfaceGrid,
        approach: Unit<Vector3>,
        turn: f64,
        params: LocalPlannerParams,
    ) -> Result<Option<Self>, PlannerError> {
        let Some(com) = grid.centroid() else {
            return Ok(None);
        };
        let (e1, e2) = plane_basis(&approach);
        let mut points: Vec<Point3> = Vec::with_capacity(n_fingers);
        for k in 0..n_fingers {
            let a = turn + std::f64::consts::TAU * k as f64 / n_fingers as f64;
            let dir = e1 * a.cos() + e2 * a.sin();
            let pick = [0.005, 0.01, 0.02].iter().find_map(|&band| {
                grid.points
                    .iter()
                    .filter(|p| (*p - com).dot(&approach).abs() <= band)
                    .max_by(|a, b| (*a - com).dot(&dir).total_cmp(&(*b - com).dot(&dir)))
                    .copied()
            });
            match pick {
                Some(p) if !points.contains(&p) => points.push(p),
                _ => return Ok(None),
            }
        }
        match Self::with_best_fingers(hand, n_fingers, grid, &points, params) {
            Ok(p) => Ok(Some(p)),
            Err(PlannerError::Unreachable { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// How a [`climb_level_starts`] climbs: the index, the contours' width and the pair moves
/// of [`LocalPlanner::polish_index_with`].
#[derive(Clone, Copy)]
pub struct LevelClimb<'i> {
    /// The index climbed.
    pub index: &'i dyn GraspQualityIndex,
    /// Contour width (rings).
    pub rings: usize,
    /// Two-finger moves.
    pub pair_moves: PairMoves,
}

/// Whether climb end `a` beats `b`: reachable first, then the higher index value.
pub fn better_climb(a: &SnapshotInfo, b: &SnapshotInfo) -> bool {
    (a.reachable && !b.reachable) || (a.reachable == b.reachable && -a.residual > -b.residual)
}

/// Climbs from the level starts turned by `turns` (rad, [`LocalPlanner::from_level_start`])
/// on `grid` and keeps the best end ([`better_climb`]; the first of equals), or `None` when
/// no start could be placed. Deterministic: it depends on the grid, not on the run.
pub fn climb_level_starts<'h>(
    hand: &'h Hand,
    n_fingers: usize,
    grid: &SurfaceGrid,
    approach: Unit<Vector3>,
    turns: &[f64],
    climb: LevelClimb<'_>,
    params: LocalPlannerParams,
) -> Result<Option<(LocalPlanner<'h>, SnapshotInfo)>, PlannerError> {
    let mut best: Option<(LocalPlanner<'h>, SnapshotInfo)> = None;
    for &turn in turns {
        let Some(mut p) =
            LocalPlanner::from_level_start(hand, n_fingers, grid, approach, turn, params)?
        else {
            continue;
        };
        let info = p.polish_index_with(grid, climb.index, climb.rings, climb.pair_moves)?;
        if best.as_ref().is_none_or(|(_, b)| better_climb(&info, b)) {
            best = Some((p, info));
        }
    }
    Ok(best)
}
