//! The visual grasp (thesis Sec. 3.1, Fig. 3.1): vision → preshape → recon ⇄ planner, each
//! stage on its own thread — the **parallel approach**, where the local planner moves the
//! fingertips on the surface *while* it is being reconstructed — and the **serial approach**
//! it is compared with (the full reconstruction, then the global search of Sec. 3.6).
//!
//! Stages and channels (bounded, crossbeam; [`StageRunner`]):
//! - **vision**: silhouettes of the acquisition views and the least-squares centre, sent to
//!   the preshape; then the visual-hull oracle of the silhouettes ([`SilhouetteHull`]), sent
//!   to recon — it is built while the preshape computes the ellipsoid, off the critical path;
//! - **preshape**: the bounding-box polyhedron, the enlarged ellipsoid and the initial grasp
//!   (Sec. 3.4.1), sent to recon and to the planner;
//! - **recon**: the elastic reticulum, publishing a snapshot every
//!   `ReconParams::snapshot_every` steps and the final surface through a [`snapshot_link`]:
//!   [`FeedMode::FreeRunning`] (the planner takes the newest, the thesis' buffer) or
//!   [`FeedMode::LockStep`] (every snapshot in order: deterministic, byte-identical results);
//! - **plan**: the local planner; it starts on the first snapshot on which the hand reaches
//!   the initial grasp (the early, enlarged surfaces may be out of reach), optimises every
//!   snapshot it receives and ends with the reconstruction's last one.
//!
//! Rendering the synthetic views happens before the clock starts (it stands in for the
//! camera). Errors carry the failing stage's name; a failure or panic anywhere ends the run.

use std::sync::Arc;
use std::time::Instant;

use grasp_core::{
    GraspQualityIndex, Isometry3, Point3, SurfaceGrid, TableClippedHull, Unit, Vector3,
};
use grasp_planner::{
    CandidateCheck, ExecutableGraspIndex, FinalPass, GlobalPlannerParams, GripCentredIndex,
    HandTrajectory, IdleFingerParams, IteratedSearchInfo, LevelClimb, LocalGrasp, LocalPlanner,
    LocalPlannerParams, LocalRule, PairMoves, PlannerError, SubGridInfo, TableIndex, TableQuality,
    TargetVisit, TrajectoryParams, better_climb, climb_level_starts, global_search,
    grasp_trajectory, hold_idle_fingers, table_quality, with_final_contacts,
};
use hand_model::Hand;
use preshape::Preshape;
use recon::{Observers, ReconInfo};
use serde::Serialize;
use triangle_mesh::TriangleMesh;
use vision::SilhouetteHull;

use crate::error::PipelineError;
use crate::grasp_acceptance::contacts_force_closure_3d;
use crate::grasp_acceptance::{AcceptanceParams, GraspAcceptance, accept_grasp};
use crate::visual_preshape::{acquire_views, preshape_from_silhouettes};
use crate::visual_reconstruction::{VisualReconstructionParams, wrapped_reconstruction};
use crate::{
    FeedMode, FeedPoll, SnapshotFeed, SnapshotPublisher, Stage, StageContext, StageRunner,
    StageTimings, snapshot_link, stage_channel,
};

/// The recon stage's work (Sec. 3.3): the reticulum, wrapped around the hull from the
/// preshaped ellipsoid, shrinks onto the visual hull, every snapshot published to the
/// planner (a failed publication ends the stage with its error).
fn shrink_and_publish(
    pre: &PreshapeOut,
    hull: &TableClippedHull<SilhouetteHull>,
    recon_params: &recon::ReconParams,
    publisher: &mut SnapshotPublisher<Arc<SurfaceGrid>>,
) -> Result<ReconOut, PipelineError> {
    let (mut recon, _factor) =
        wrapped_reconstruction(&pre.preshape.ellipsoid, pre.centroid, hull, recon_params)?;
    let mut failure: Option<PipelineError> = None;
    let mut publish = |grid: &Arc<SurfaceGrid>, _step: usize| {
        if failure.is_none()
            && let Err(e) = publisher.publish(Arc::clone(grid))
        {
            failure = Some(e);
        }
    };
    let info = recon.run(
        hull,
        Observers {
            slot: None,
            callback: Some(&mut publish),
        },
    );
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(ReconOut {
        surface: recon.surface_grid(),
        triangles: recon.reticulum().triangles(),
        info,
    })
}

/// The index that drives the parallel planner for `rule` (`None`: the force field).
fn planner_index(rule: &PlannerRule) -> Option<Arc<dyn GraspQualityIndex>> {
    match rule {
        PlannerRule::ForceField => None,
        PlannerRule::MirtichCanny(p) => {
            Some(Arc::new(grasp_quality::MirtichCannyIndex { params: *p }))
        }
        PlannerRule::Table {
            index,
            grip_tolerance: None,
        } => Some(Arc::new(*index)),
        PlannerRule::Table {
            index,
            grip_tolerance: Some(tolerance),
        } => Some(Arc::new(GripCentredIndex {
            inner: *index,
            tolerance: *tolerance,
        })),
        PlannerRule::Index(index) => Some(Arc::clone(index)),
    }
}

/// The plan stage's loop over the reconstruction's snapshots (Sec. 3.4): the planner starts
/// on the first snapshot where the hand reaches the initial grasp and then optimises on each
/// snapshot it receives; returns the planner and the last snapshot (the final surface).
fn plan_on_the_snapshots<'h>(
    ctx: &StageContext,
    feed: &mut SnapshotFeed<Arc<SurfaceGrid>>,
    pre: &PreshapeOut,
    hand: &'h Hand,
    params: &VisualGraspParams,
    feed_mode: FeedMode,
    rule: LocalRule<'_>,
) -> Result<(LocalPlanner<'h>, Arc<SurfaceGrid>), PipelineError> {
    let mut start = PlannerStart {
        indices: None,
        last_unreachable: None,
    };
    let mut planner: Option<LocalPlanner<'h>> = None;
    let mut last: Option<Arc<SurfaceGrid>> = None;
    while let Some(mut grid) = feed.recv()? {
        ctx.check()?;
        ctx.start_work();
        if planner.is_none() {
            planner = start.try_start(hand, &grid, &pre.initial, params)?;
            // Free-running, the planner works on the newest snapshot: the start
            // takes a while, so the targets go on from there on the snapshot
            // published meanwhile, if any (carried over by reticulum index).
            if planner.is_some()
                && feed_mode == FeedMode::FreeRunning
                && let FeedPoll::Ready(newer) = feed.try_recv()?
            {
                grid = newer;
            }
        }
        if let Some(p) = planner.as_mut() {
            p.optimise(&grid, rule)?;
        }
        last = Some(grid);
    }
    let Some(last) = last else {
        return Err(PipelineError::Usage {
            message: "the reconstruction published no surface".into(),
        });
    };
    let Some(p) = planner else {
        return Err(start
            .last_unreachable
            .map(PipelineError::from)
            .unwrap_or_else(|| PipelineError::Usage {
                message: "no snapshot to plan on".into(),
            }));
    };
    Ok((p, last))
}

/// `trial` climbed once more by `r`'s index without the centre-of-grip tolerance; the
/// climb's end when it is reachable at a positive value (an executable grasp off the centre
/// of mass), else `None`.
fn climb_without_grip_tolerance<'h>(
    mut trial: LocalPlanner<'h>,
    last: &SurfaceGrid,
    r: &IndexRefinement,
    approach: Unit<Vector3>,
) -> Result<Option<LocalPlanner<'h>>, PipelineError> {
    let free = IndexRefinement {
        grip_tolerance: None,
        ..*r
    };
    let info = trial.polish_index_with(
        last,
        &RefinementIndex::new(&free, approach),
        r.rings,
        r.pair_moves,
    )?;
    Ok((info.reachable && -info.residual > 0.0).then_some(trial))
}

/// What the planner does on the final surface after the last snapshot: the force field's
/// rest point climbed by the refinement index (and a second climb from a level start on
/// its own thread, the grip-free climb, the 3-D force-closure fallback), or refined between
/// grid points without a refinement; an index rule's wider steps and iterated search.
fn refine_on_the_final_surface<'h>(
    p: &mut LocalPlanner<'h>,
    last: &SurfaceGrid,
    pre_centroid: Point3,
    hand: &'h Hand,
    params: &VisualGraspParams,
    rule: LocalRule<'_>,
) -> Result<(), PipelineError> {
    match rule {
        LocalRule::ForceField if params.refinement.is_some() => {
            if let Some(r) = &params.refinement {
                let approach = params.planner.approach;
                // The climb from the force field's rest point and the climbs from the
                // level starts, half of them side by side on the core the finished
                // reconstruction left idle; the best reachable end is kept.
                let turns = match r.second_climb {
                    SecondClimb::FromLevelStarts { turns } => turns,
                    SecondClimb::None => 0,
                };
                let offsets: Vec<f64> = (0..turns)
                    .map(|t| std::f64::consts::TAU * t as f64 / (turns * params.fingers) as f64)
                    .collect();
                let (spare_turns, main_turns) = offsets.split_at(turns.div_ceil(2));
                let climb = |turns: &[f64]| -> Result<_, PipelineError> {
                    let index = RefinementIndex::new(r, approach);
                    let how = LevelClimb {
                        index: &index,
                        rings: r.rings,
                        pair_moves: r.pair_moves,
                    };
                    let n = params.fingers;
                    Ok(climb_level_starts(
                        hand,
                        n,
                        last,
                        approach,
                        turns,
                        how,
                        params.planner,
                    )?)
                };
                let (main, spare, mine) = std::thread::scope(|scope| {
                    let spare =
                        (!spare_turns.is_empty()).then(|| scope.spawn(|| climb(spare_turns)));
                    let index = RefinementIndex::new(r, approach);
                    let main = p.polish_index_with(last, &index, r.rings, r.pair_moves);
                    let mine = climb(main_turns);
                    let spare = spare.map(|h| {
                        h.join().unwrap_or_else(|_| {
                            Err(PipelineError::Internal {
                                what: "a level-start climb panicked".into(),
                            })
                        })
                    });
                    (main, spare, mine)
                });
                let main = main?;
                // The better of the two threads' level climbs (the spare core's first).
                let level = match (spare.transpose()?.flatten(), mine?) {
                    (Some(a), Some(b)) if better_climb(&b.1, &a.1) => Some(Some(b)),
                    (a, b) => a.or(b).map(Some),
                };
                tracing::debug!(
                    main_value = -main.residual,
                    main_reachable = main.reachable,
                    level_value = ?level.as_ref().and_then(|l| l.as_ref()).map(|(_, i)| -i.residual),
                    level_reachable = ?level.as_ref().and_then(|l| l.as_ref()).map(|(_, i)| i.reachable),
                    "refinement climbs"
                );
                let mut best = -main.residual;
                let mut other = None;
                if let Some(Some((level, alt))) = level
                    && alt.reachable
                {
                    if !main.reachable || -alt.residual > -main.residual {
                        other = Some(std::mem::replace(p, level));
                        best = -alt.residual;
                    } else {
                        other = Some(level);
                    }
                }
                // Both ends outside the centre-of-grip tolerance (negative): one
                // more climb without it, kept if it reaches a positive value — an
                // executable grasp off the centre of mass beats none.
                if best < 0.0 && r.grip_tolerance.is_some() {
                    if let Some(trial) = climb_without_grip_tolerance(p.clone(), last, r, approach)?
                    {
                        *p = trial;
                    }
                }
                // The climbs rank by the planar index; the acceptance test also
                // asks for 3-D force closure, which a low planar margin with
                // tilted normals can miss. Then the other climb's end, and each
                // end climbed without the grip tolerance, are tried: the first
                // force-closure one, in that order, is kept.
                let com = last.centroid().unwrap_or(pre_centroid);
                let friction = params.acceptance.friction;
                if !contacts_force_closure_3d(&p.grasp().contacts, com, friction)? {
                    let mut tries: Vec<LocalPlanner<'_>> = other.into_iter().collect();
                    let starts = [Some(p.clone()), tries.first().cloned()];
                    for start in starts.into_iter().flatten() {
                        if let Some(trial) = climb_without_grip_tolerance(start, last, r, approach)?
                        {
                            tries.push(trial);
                        }
                    }
                    for trial in tries {
                        let g = trial.grasp();
                        if g.reachable && contacts_force_closure_3d(&g.contacts, com, friction)? {
                            *p = trial;
                            break;
                        }
                    }
                }
            }
        }
        LocalRule::ForceField => {
            // Between the grid points of the final surface (beyond the thesis). It
            // only polishes a valid grasp: a failure keeps the grid contacts.
            if let Err(e) = p.refine_sub_grid(last) {
                tracing::warn!("sub-grid refinement failed, keeping the grid contacts: {e}");
            }
        }
        LocalRule::Index(_) if params.planner.final_pass == FinalPass::Off => {}
        LocalRule::Index(index) => {
            // Wider steps on the final surface (beyond the thesis).
            p.polish_index(last, index, 2 * params.planner.contour_rings)?;
            // Kicks and re-climbs from that maximum (beyond the thesis).
            if let Some(search) = &params.planner.iterated_search {
                p.iterate_index(last, index, search)?;
            }
        }
    }
    Ok(())
}

/// How the grasp is planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "approach")]
pub enum GraspApproach {
    /// The thesis' parallel approach: recon ⇄ local planner on their own threads.
    Parallel {
        /// How snapshots reach the planner.
        feed: FeedMode,
    },
    /// The serial approach: the full reconstruction, then the global search (Sec. 3.6) for
    /// the Table 3.1 index given.
    Serial {
        /// The index the global search maximises.
        index: TableIndex,
    },
}

/// What moves the local planner's fingertips.
#[derive(Clone)]
pub enum PlannerRule {
    /// The thesis' force field, eq. (3.2) (the default).
    ForceField,
    /// The discretised Mirtich–Canny index of App. A (three fingers), by steepest ascent.
    MirtichCanny(grasp_quality::MirtichCannyParams),
    /// One of the Table 3.1 indices (planar Q1, Q2 or Q3), by steepest ascent: the local
    /// counterpart of the global search for that index. With `grip_tolerance` (m) the
    /// grasp's centre of grip must stay that close to the centre of mass, the k_cm = 1
    /// constraint of the global search ([`grasp_planner::GripCentredIndex`]).
    Table {
        /// The index.
        index: TableIndex,
        /// Largest centre-of-grip to centre-of-mass distance (m), or no constraint.
        grip_tolerance: Option<f64>,
    },
    /// Any [`GraspQualityIndex`] — a user's own included — by steepest ascent over the
    /// contours while the surface shrinks, then wider steps and the iterated local search on
    /// the final surface, exactly as the built-in indices (larger is better; an index that
    /// errors on a candidate leaves that candidate out). The index sees each grasp's contacts
    /// (`world`, outward normals) and the surface's centroid as the centre of mass.
    Index(Arc<dyn GraspQualityIndex>),
}

impl std::fmt::Debug for PlannerRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ForceField => write!(f, "ForceField"),
            Self::MirtichCanny(p) => f.debug_tuple("MirtichCanny").field(p).finish(),
            Self::Table {
                index,
                grip_tolerance,
            } => f
                .debug_struct("Table")
                .field("index", index)
                .field("grip_tolerance", grip_tolerance)
                .finish(),
            Self::Index(i) => write!(f, "Index({})", i.name()),
        }
    }
}

/// Rules are equal when they are the same rule with the same parameters; two `Index` rules
/// when they share one index object.
impl PartialEq for PlannerRule {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::ForceField, Self::ForceField) => true,
            (Self::MirtichCanny(a), Self::MirtichCanny(b)) => a == b,
            (
                Self::Table {
                    index: a,
                    grip_tolerance: ta,
                },
                Self::Table {
                    index: b,
                    grip_tolerance: tb,
                },
            ) => a == b && ta == tb,
            (Self::Index(a), Self::Index(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

/// Parameters of [`visual_grasp`].
#[derive(Debug, Clone)]
pub struct VisualGraspParams {
    /// Views, preshape and reticulum.
    pub reconstruction: VisualReconstructionParams,
    /// Fingers to grasp with (2 ..= the hand's); the subset that reaches the initial grasp
    /// best is chosen (thumb included when the hand has one).
    pub fingers: usize,
    /// The local planner (force field gains incl. k_cm, σ_f, δ_f, barriers).
    pub planner: LocalPlannerParams,
    /// The planner's rule (parallel approach).
    pub rule: PlannerRule,
    /// The global search (serial approach).
    pub global: GlobalPlannerParams,
    /// Parallel or serial.
    pub approach: GraspApproach,
    /// Fingertip trajectories (Sec. 3.5), their link-level collision check on (the pairs
    /// the hand touches at rest skipped, `Hand::rest_contact_pairs`). The IK tolerance along the way is
    /// 1 mm (the via points are approximate by design, Sec. 3.5; the final contact is a
    /// point the planner's IK reached, and the achieved error is reported in
    /// `HandTrajectory::info`). The approach ends with the fingertip's skin on the contact
    /// (tip radius 8.5 mm, the DEXMART-like index; the planner checked that end point).
    pub trajectory: TrajectoryParams,
    /// The force field's rest point refined by an index on the final surface (parallel
    /// approach with the force field; `None`: the thesis' planner alone, with the sub-grid
    /// step). See [`IndexRefinement`].
    pub refinement: Option<IndexRefinement>,
    /// Where the fingers the grasp does not use are held, before the trajectories
    /// ([`hold_idle_fingers`]: open, or bent when open they would reach below the table;
    /// the ground is the table unless set).
    pub idle_fingers: IdleFingerParams,
    /// The acceptance test of the result ([`accept_grasp`]).
    pub acceptance: AcceptanceParams,
    /// What the parallel approach does when its grasp fails the acceptance test or is weak
    /// (default [`FailureFallback::GlobalSearch`] with `weak_q3` 0.35).
    pub fallback: FailureFallback,
}

/// A short index-driven refinement of the force field's rest point on the final surface
/// (beyond the thesis): the force field moves the fingertips while the reticulum shrinks —
/// the parallel approach — and, once the last snapshot has been optimised, the planner's own
/// steepest ascent of a Table 3.1 index ([`LocalPlanner::polish_index`]) climbs from that
/// rest point, with `rings`-wide contours. The force field's rest point is a good
/// *starting* grasp (coplanar, near-equilateral, centred), not a maximum of Q3: on unseen
/// objects its planar Q3 was a median 0.64 of the serial search's; the climb takes every
/// run to a nearby maximum, which also makes free-running runs agree. The climb only takes
/// improving moves, so the refined grasp is never worse by the index than the rest point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexRefinement {
    /// The index climbed (default Q3, the one the acceptance test and the serial approach use).
    pub index: TableIndex,
    /// Largest centre-of-grip to centre-of-mass distance (m) kept during the climb (the
    /// k_cm = 1 constraint of the global search, [`GripCentredIndex`]); `None` = free. When
    /// every climb ends outside it, one more climb without it runs, and its grasp is kept if
    /// it is executable ([`ExecutableGraspIndex`] value > 0).
    pub grip_tolerance: Option<f64>,
    /// Contour width of the climb's steps (rings; default 2, the force field's: on the
    /// unseen objects 4 rings accepted as many runs, spread wider and took ~60 % longer).
    pub rings: usize,
    /// Two-finger moves in the climb (default [`PairMoves::BestSingleMoves`]`(8)`: the full
    /// pair scan took most of the climb's time on the default scene; without pairs the
    /// climb stops short on 3-finger grasps).
    pub pair_moves: PairMoves,
    /// Largest angle (rad) of a contact normal out of the contact plane kept during the
    /// climb (default 0.8 · atan 0.5 ≈ 21°: the μ = 0.5 friction cones reach the plane, so
    /// the planar grasp is also force closure in 3-D; [`ExecutableGraspIndex`]).
    pub max_normal_tilt: f64,
    /// Largest angle (rad) between the contact plane's normal and the approach direction
    /// kept during the climb (default 50°: the palm, standing off along that normal, stays
    /// above the object instead of beside it and through the table).
    pub max_plane_tilt: f64,
    /// Climbs from level grasps beside the one from the rest point: the surface points
    /// farthest from the centre of mass in `n` directions 360°/n apart, at its height, in
    /// the plane normal to the approach; `turns` such starts, each turned by
    /// 360°/(n · turns) from the last ([`grasp_planner::climb_level_starts`]), half of them
    /// on the core the finished reconstruction leaves idle. The best reachable end (by the
    /// climbed index) is kept. Default [`SecondClimb::FromLevelStarts`] with 3 turns: the
    /// force field's rest point depends on which snapshots the free-running planner saw and
    /// may sit in a steep plane the climb cannot leave; the level starts do not depend on
    /// the run. Measured: with one level start the bottle-like shape's 4-finger Q3 ended at
    /// 0.528 or 0.603 from run to run (13 % of the serial search's 0.575) once the hull was
    /// cut at the table; with 3 it ends at 0.568–0.603, and the YCB bottle's at 0.652
    /// every time instead of 0.51–0.52, for about one more climb's time (`docs/bench.md`).
    /// Running the level climb only when the rest point scored below 0.3 was measured too:
    /// the default scene's 4-finger Q3 then spread over 0.52–0.61 in three runs (15 %).
    pub second_climb: SecondClimb,
}

/// The climbs besides the rest point's of an [`IndexRefinement`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SecondClimb {
    /// One climb, from the force field's rest point.
    None,
    /// Also climbs from `turns` level starts ([`IndexRefinement::second_climb`]); `turns:
    /// 1` is the single level start of earlier versions.
    FromLevelStarts {
        /// How many level starts, turned evenly (0: none, as [`SecondClimb::None`]).
        turns: usize,
    },
}

/// The index an [`IndexRefinement`] climbs: the Table 3.1 index restricted to executable
/// grasps ([`ExecutableGraspIndex`]), with the grip centred when asked.
enum RefinementIndex {
    Free(ExecutableGraspIndex<TableIndex>),
    Centred(GripCentredIndex<ExecutableGraspIndex<TableIndex>>),
}

impl RefinementIndex {
    fn new(r: &IndexRefinement, approach: Unit<Vector3>) -> Self {
        let executable = ExecutableGraspIndex {
            inner: r.index,
            max_normal_tilt: r.max_normal_tilt,
            max_plane_tilt: r.max_plane_tilt,
            approach,
        };
        match r.grip_tolerance {
            None => Self::Free(executable),
            Some(tolerance) => Self::Centred(GripCentredIndex {
                inner: executable,
                tolerance,
            }),
        }
    }
}

impl GraspQualityIndex for RefinementIndex {
    fn name(&self) -> &str {
        match self {
            Self::Free(i) => i.name(),
            Self::Centred(i) => i.name(),
        }
    }

    fn evaluate(&self, query: &grasp_core::GraspQuery<'_>) -> Result<f64, grasp_core::CoreError> {
        match self {
            Self::Free(i) => i.evaluate(query),
            Self::Centred(i) => i.evaluate(query),
        }
    }
}

impl Default for IndexRefinement {
    fn default() -> Self {
        Self {
            index: TableIndex::Epsilon,
            grip_tolerance: Some(0.01),
            rings: 2,
            pair_moves: PairMoves::BestSingleMoves(8),
            max_normal_tilt: 0.8 * 0.5f64.atan(),
            max_plane_tilt: 50f64.to_radians(),
            second_climb: SecondClimb::FromLevelStarts { turns: 3 },
        }
    }
}

impl Default for VisualGraspParams {
    fn default() -> Self {
        Self {
            reconstruction: VisualReconstructionParams::default(),
            fingers: 3,
            planner: LocalPlannerParams::default(),
            rule: PlannerRule::ForceField,
            global: GlobalPlannerParams::default(),
            approach: GraspApproach::Parallel {
                feed: FeedMode::FreeRunning,
            },
            trajectory: TrajectoryParams {
                check_collisions: true,
                max_ik_residual: 1e-3,
                tip_radius: 0.0085,
                // The tip centre floats δ_f + r = 2 cm off the surface, as in the planner.
                delta_f: 0.02 - 0.0085,
                ..TrajectoryParams::default()
            },
            refinement: Some(IndexRefinement::default()),
            idle_fingers: IdleFingerParams::default(),
            acceptance: AcceptanceParams::default(),
            fallback: FailureFallback::GlobalSearch { weak_q3: 0.35 },
        }
    }
}

/// Iteration counts of a visual grasp.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct GraspIterations {
    /// Reticulum integration steps.
    pub recon: usize,
    /// Snapshots the planner optimised.
    pub snapshots: usize,
    /// Finger moves.
    pub moves: usize,
    /// Force-field (or index) evaluations; for the serial approach, candidates evaluated.
    pub evaluations: usize,
}

/// The planned grasp and everything that produced it.
#[derive(Debug, Clone)]
pub struct VisualGrasp {
    /// The preshape (ellipsoid, polyhedron).
    pub preshape: Preshape,
    /// The final reconstructed surface.
    pub surface: SurfaceGrid,
    /// Its triangulation.
    pub triangles: Vec<[usize; 3]>,
    /// The reconstruction's info.
    pub recon_info: ReconInfo,
    /// Hand finger indices of the contacts, in polygon order.
    pub fingers: Vec<usize>,
    /// Contact points and outward normals on the final surface (`world`).
    pub contacts: Vec<(Point3, Unit<Vector3>)>,
    /// `T_world_palm` of the final grasp.
    pub palm_pose: Isometry3,
    /// Hand configuration reaching the floating points (δ_f off the contacts).
    pub q: Vec<f64>,
    /// Every target each finger visited (parallel approach; one entry per finger for the
    /// serial approach).
    pub history: Vec<Vec<TargetVisit>>,
    /// Q1–Q3 under the Table 3.1 conventions.
    pub quality: TableQuality,
    /// The fingertip and joint trajectories to the grasp, or why none could be planned (the
    /// grasp itself stands: e.g. the fingertip IK cannot follow the smoothed path within
    /// tolerance when the grasp sits at the edge of the hand's workspace).
    pub trajectory: Result<HandTrajectory, Arc<PipelineError>>,
    /// Wall-clock ms per stage and in total.
    pub timing_ms: StageTimings,
    /// Iteration counts.
    pub iterations: GraspIterations,
    /// Whether the hand reaches every contact's floating and touching points from
    /// `palm_pose` (always, for the serial approach; for the parallel one, as checked on the
    /// last snapshot — a grasp the hand cannot reach is reported, never hidden).
    pub reachable: bool,
    /// The sub-grid refinement of the force field's final rest point (parallel approach
    /// with the force field and `planner.sub_grid` set; `None` otherwise).
    pub sub_grid: Option<SubGridInfo>,
    /// The iterated local search that ended an index-driven plan (parallel approach with an
    /// index rule and `planner.iterated_search` set; `None` otherwise).
    pub iterated_search: Option<IteratedSearchInfo>,
    /// Whether the grasp is accepted, and why not ([`accept_grasp`]).
    pub acceptance: GraspAcceptance,
    /// When the [`FailureFallback::GlobalSearch`] grasp replaced the parallel approach's
    /// own (failed, or accepted below `weak_q3`): why, and the fallback's time. `None`
    /// otherwise.
    pub fallback: Option<FallbackUse>,
}

/// What the parallel approach does when its grasp fails the acceptance test or is weak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureFallback {
    /// Report the parallel grasp as it is (the thesis' parallel approach alone).
    None,
    /// Run the serial approach's global search for Q3 on the final surface, with the same
    /// fingers, when the parallel grasp fails the acceptance test or — with the force field,
    /// the default rule; another rule's grasp is judged by its own index — its planar Q3 is
    /// below `weak_q3`, and keep the search's grasp when the acceptance test accepts it and it is
    /// better (the parallel one failed, or has the lower Q3). The default, with `weak_q3`
    /// 0.35 (70 % of an equilateral planar grasp's 0.5 at μ = 0.5): the force field's rest
    /// point and its climbs can end where no accepted grasp, or only a weak one, is near
    /// (the unseen set's bust; the lying egg, Q3 0.23 against the search's 0.43; the
    /// scorpion's second basin, 0.335 against 0.457).
    GlobalSearch {
        /// Planar Q3 below which an accepted parallel grasp is weak (0 for failures only).
        weak_q3: f64,
    },
}

/// The fallback that replaced a parallel grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FallbackUse {
    /// The acceptance codes of the parallel approach's own grasp (empty when it was
    /// accepted but weak).
    pub rejected: Vec<&'static str>,
    /// Its planar Q3.
    pub rejected_q3: f64,
    /// The fallback's wall-clock time (ms), included in `timing_ms.plan` and `total`.
    pub ms: f64,
}

/// What the plan and trajectory stages hand out: the grasp, each finger's visits with its
/// final contact, and the trajectory (or why there is none).
type PlanOut = (
    LocalGrasp,
    Vec<Vec<TargetVisit>>,
    Result<HandTrajectory, Arc<PipelineError>>,
);

/// What the preshape stage hands on.
struct PreshapeOut {
    preshape: Preshape,
    centroid: Point3,
    initial: Vec<Point3>,
}

/// The final reconstruction.
struct ReconOut {
    surface: SurfaceGrid,
    triangles: Vec<[usize; 3]>,
    info: ReconInfo,
}

/// Starts the planner on the first snapshot where the hand reaches the initial grasp,
/// identified by reticulum index on the first snapshot.
struct PlannerStart {
    indices: Option<Vec<usize>>,
    last_unreachable: Option<PlannerError>,
}

impl PlannerStart {
    fn try_start<'h>(
        &mut self,
        hand: &'h Hand,
        grid: &SurfaceGrid,
        initial: &[Point3],
        params: &VisualGraspParams,
    ) -> Result<Option<LocalPlanner<'h>>, PipelineError> {
        let indices = self.indices.get_or_insert_with(|| {
            initial
                .iter()
                .map(|p| {
                    (0..grid.points.len())
                        .min_by(|&a, &b| {
                            (grid.points[a] - p)
                                .norm_squared()
                                .total_cmp(&(grid.points[b] - p).norm_squared())
                        })
                        .unwrap_or(0)
                })
                .collect()
        });
        let points: Vec<Point3> = indices.iter().map(|&i| grid.points[i]).collect();
        match LocalPlanner::with_best_fingers(hand, params.fingers, grid, &points, params.planner) {
            Ok(p) => Ok(Some(p)),
            Err(e @ PlannerError::Unreachable { .. }) => {
                self.last_unreachable = Some(e);
                Ok(None)
            }
            Err(e) => Err(e.into()),
        }
    }
}

/// 2 ..= the hand's fingers, checked before any view is rendered.
fn check_finger_count(fingers: usize, hand: &Hand) -> Result<(), PipelineError> {
    if fingers < 2 || fingers > hand.fingers().len() {
        return Err(PlannerError::FingerCount {
            requested: fingers,
            available: hand.fingers().len(),
        }
        .into());
    }
    Ok(())
}

/// Runs the visual grasp of `mesh` (table at `z = table_height`) with `hand`, parallel or
/// serial (module doc).
pub fn visual_grasp(
    mesh: &TriangleMesh,
    table_height: f64,
    hand: &Hand,
    params: &VisualGraspParams,
) -> Result<VisualGrasp, PipelineError> {
    check_finger_count(params.fingers, hand)?;
    let acq = acquire_views(mesh, table_height, &params.reconstruction.preshape)?;
    visual_grasp_from_acquisition(&acq, table_height, hand, params)
}

/// The visual grasp from an acquisition already made: rendered views of a mesh
/// ([`acquire_views`]) or real photos ([`crate::acquisition_from_views`]), with the table at
/// `z = table_height`. Everything after the acquisition is [`visual_grasp`]'s.
pub fn visual_grasp_from_acquisition(
    acq: &crate::Acquisition,
    table_height: f64,
    hand: &Hand,
    params: &VisualGraspParams,
) -> Result<VisualGrasp, PipelineError> {
    check_finger_count(params.fingers, hand)?;
    if !table_height.is_finite() {
        return Err(PipelineError::Usage {
            message: format!("the table height must be finite, got {table_height}"),
        });
    }
    // The table is known: the planner's ground-plane barrier keeps the fingertips above it,
    // the palm placements (local and global) keep the palm above it, and the hull and the
    // preshape's containment are cut at it, unless the caller set another ground.
    let mut with_ground = params.clone();
    let g = &mut with_ground;
    for height in [
        &mut g.planner.reach.ground_height,
        &mut g.planner.palm.table_height,
        &mut g.global.reach.ground_height,
        &mut g.global.palm.table_height,
        &mut g.idle_fingers.ground_height,
        &mut g.reconstruction.table_height,
    ] {
        height.get_or_insert(table_height);
    }
    let table = g.reconstruction.table_height;
    let cut = &mut g.reconstruction.preshape.preshape.table_height;
    *cut = cut.or(table);
    let params = &with_ground;
    let mut grasp = match params.approach {
        GraspApproach::Parallel { feed } => parallel(acq, hand, params, feed),
        GraspApproach::Serial { index } => serial(acq, hand, params, index),
    }?;
    grasp.acceptance = accept_grasp(&grasp, hand, table_height, &params.acceptance)?;
    let parallel = matches!(params.approach, GraspApproach::Parallel { .. });
    let first_q3 = grasp.quality.q3_epsilon;
    let failed = !grasp.acceptance.is_ok();
    // Weak by Q3 only for the force field: a grasp another rule climbed is judged by its own
    // index, so only a failed one falls back.
    let judged_by_q3 = matches!(params.rule, PlannerRule::ForceField);
    if let (true, FailureFallback::GlobalSearch { weak_q3 }) = (parallel, params.fallback)
        && (failed || (judged_by_q3 && first_q3 < weak_q3))
    {
        let t = Instant::now();
        let done = FinalSurface {
            preshape: grasp.preshape.clone(),
            surface: grasp.surface.clone(),
            triangles: grasp.triangles.clone(),
            recon_info: grasp.recon_info.clone(),
            centroid: grasp.preshape.ellipsoid.center,
        };
        // A global search that finds no grasp leaves the parallel one, with its verdict.
        if let Ok(mut second) =
            global_grasp(hand, &grasp.fingers, done, TableIndex::Epsilon, params)
        {
            second.acceptance = accept_grasp(&second, hand, table_height, &params.acceptance)?;
            if second.acceptance.is_ok() && (failed || second.quality.q3_epsilon > first_q3) {
                let ms = t.elapsed().as_secs_f64() * 1e3;
                second.fallback = Some(FallbackUse {
                    rejected: grasp
                        .acceptance
                        .reasons
                        .iter()
                        .map(|r| r.code.as_str())
                        .collect(),
                    rejected_q3: grasp.quality.q3_epsilon,
                    ms,
                });
                second.timing_ms = StageTimings {
                    plan: grasp.timing_ms.plan.map(|p| p + ms),
                    total: grasp.timing_ms.total + ms,
                    ..grasp.timing_ms
                };
                second.iterations.snapshots = grasp.iterations.snapshots;
                grasp = second;
            }
        }
    }
    Ok(grasp)
}

/// A placeholder verdict, replaced by [`accept_grasp`] before [`visual_grasp`] returns.
fn pending_acceptance() -> GraspAcceptance {
    GraspAcceptance {
        status: crate::GraspStatus::Failed,
        reasons: Vec::new(),
        checks: crate::AcceptanceChecks {
            q3_epsilon: 0.0,
            force_closure_3d: false,
            max_contact_surface_distance_m: f64::INFINITY,
            min_contact_height_m: f64::NEG_INFINITY,
            min_link_height_m: f64::NEG_INFINITY,
        },
    }
}

fn preshape_stage(
    acq: &crate::Acquisition,
    silhouettes: &[vision::Silhouette],
    centroid: Point3,
    params: &VisualGraspParams,
) -> Result<PreshapeOut, PipelineError> {
    let preshape =
        preshape_from_silhouettes(&acq.cameras, silhouettes, &params.reconstruction.preshape)?;
    let initial = preshape::initial_grasp(&preshape.ellipsoid, params.fingers)?
        .into_iter()
        .map(|(p, _)| p)
        .collect();
    Ok(PreshapeOut {
        preshape,
        centroid,
        initial,
    })
}

fn parallel(
    acq: &crate::Acquisition,
    hand: &Hand,
    params: &VisualGraspParams,
    feed_mode: FeedMode,
) -> Result<VisualGrasp, PipelineError> {
    let runner = StageRunner::new();
    let (vis_tx, vis_rx) = stage_channel(1);
    let (hull_tx, hull_rx) = stage_channel::<TableClippedHull<SilhouetteHull>>(1);
    let (pre_tx, pre_rx) = stage_channel::<Arc<PreshapeOut>>(1);
    let (plan_pre_tx, plan_pre_rx) = stage_channel::<Arc<PreshapeOut>>(1);
    let (publisher, feed) = snapshot_link::<Arc<SurfaceGrid>>(feed_mode, runner.cancellation());
    let mut recon_out: Option<ReconOut> = None;
    let mut plan_out: Option<PlanOut> = None;
    let (traj_tx, traj_rx) = stage_channel::<(LocalGrasp, Arc<SurfaceGrid>)>(1);
    let mut preshape_out: Option<Arc<PreshapeOut>> = None;
    let recon_slot = &mut recon_out;
    let plan_slot = &mut plan_out;
    let pre_slot = &mut preshape_out;
    let recon_params = params.reconstruction.recon.clone();
    let info = runner
        .stage_with(Stage::Vision, (vis_tx, hull_tx), |ctx, (tx, hull_tx)| {
            ctx.start_work();
            let (silhouettes, centroid) = acq.segment(&params.reconstruction.preshape)?;
            let silhouettes = Arc::new(silhouettes);
            ctx.send(tx, (Arc::clone(&silhouettes), centroid))?;
            let hull = TableClippedHull {
                hull: SilhouetteHull::new(&acq.cameras, &silhouettes)?,
                table_height: params.reconstruction.table_height,
            };
            ctx.send(hull_tx, hull)
        })
        .stage_with(
            Stage::Preshape,
            (vis_rx, pre_tx, plan_pre_tx),
            move |ctx, (rx, tx, plan_tx)| {
                let Some((silhouettes, centroid)) = ctx.recv(rx)? else {
                    return Ok(());
                };
                ctx.start_work();
                let out = Arc::new(preshape_stage(acq, &silhouettes, centroid.point, params)?);
                *pre_slot = Some(Arc::clone(&out));
                ctx.send(plan_tx, Arc::clone(&out))?;
                ctx.send(tx, out)
            },
        )
        .stage_with(
            Stage::Recon,
            (pre_rx, hull_rx, publisher),
            move |ctx, (rx, hull_rx, publisher)| {
                let Some(hull) = ctx.recv(hull_rx)? else {
                    return Ok(());
                };
                let Some(pre) = ctx.recv(rx)? else {
                    return Ok(());
                };
                ctx.start_work();
                *recon_slot = Some(shrink_and_publish(&pre, &hull, &recon_params, publisher)?);
                Ok(())
            },
        )
        .stage_with(
            Stage::Plan,
            (plan_pre_rx, feed, traj_tx),
            move |ctx, (rx, feed, tx)| {
                let Some(pre) = ctx.recv(rx)? else {
                    return Ok(());
                };
                let index = planner_index(&params.rule);
                let rule = match &index {
                    Some(index) => LocalRule::Index(index.as_ref()),
                    None => LocalRule::ForceField,
                };
                let (mut p, last) =
                    plan_on_the_snapshots(ctx, feed, &pre, hand, params, feed_mode, rule)?;
                refine_on_the_final_surface(&mut p, &last, pre.centroid, hand, params, rule)?;
                ctx.send(tx, (p.grasp(), last))
            },
        )
        .stage_with(Stage::Trajectories, traj_rx, move |ctx, rx| {
            let Some((mut grasp, last)) = ctx.recv(rx)? else {
                return Ok(());
            };
            grasp.q = hold_idle_fingers(
                hand,
                &grasp.fingers,
                &grasp.palm_pose,
                &grasp.q,
                &last,
                &params.idle_fingers,
            )?
            .q;
            let history = with_final_contacts(&grasp.history, &grasp.targets, &grasp.contacts);
            let trajectory = grasp_trajectory(
                hand,
                &grasp.fingers,
                &history,
                &grasp.palm_pose,
                &grasp.q,
                &params.trajectory,
                params.idle_fingers.ground_height,
            )
            .map_err(|e| Arc::new(e.into()));
            *plan_slot = Some((grasp, history, trajectory));
            Ok(())
        })
        .run()?;
    let recon = recon_out.ok_or_else(|| PipelineError::Internal {
        what: "recon produced nothing".into(),
    })?;
    let (grasp, history, trajectory) = plan_out.ok_or_else(|| PipelineError::Internal {
        what: "plan produced nothing".into(),
    })?;
    let pre = preshape_out.ok_or_else(|| PipelineError::Internal {
        what: "preshape produced nothing".into(),
    })?;
    // The planner's last snapshot is the reconstruction's final surface.
    let com = recon.surface.centroid().unwrap_or(pre.centroid);
    let contacts = grasp.contacts.clone();
    let quality = table_quality(&contacts, com).map_err(PlannerError::from)?;
    let recon_iterations = recon.info.iterations;
    let pre = Arc::try_unwrap(pre).map_err(|_| PipelineError::Internal {
        what: "preshape still shared".into(),
    })?;
    Ok(VisualGrasp {
        preshape: pre.preshape,
        triangles: recon.triangles,
        recon_info: recon.info,
        fingers: grasp.fingers.clone(),
        contacts,
        palm_pose: grasp.palm_pose,
        q: grasp.q.clone(),
        history,
        quality,
        trajectory,
        timing_ms: info.timings,
        iterations: GraspIterations {
            recon: recon_iterations,
            snapshots: grasp.snapshots,
            moves: grasp.moves,
            evaluations: grasp.iterations,
        },
        reachable: grasp.reachable,
        sub_grid: grasp.sub_grid,
        iterated_search: grasp.iterated_search,
        surface: recon.surface,
        acceptance: pending_acceptance(),
        fallback: None,
    })
}

fn serial(
    acq: &crate::Acquisition,
    hand: &Hand,
    params: &VisualGraspParams,
    index: TableIndex,
) -> Result<VisualGrasp, PipelineError> {
    let t_all = Instant::now();
    let stage = |stage: Stage, e: PipelineError| PipelineError::Stage {
        stage,
        source: Box::new(e),
    };
    let t0 = Instant::now();
    let (silhouettes, centroid) = acq
        .segment(&params.reconstruction.preshape)
        .map_err(|e| stage(Stage::Vision, e))?;
    let hull = TableClippedHull {
        hull: SilhouetteHull::new(&acq.cameras, &silhouettes)
            .map_err(|e| stage(Stage::Vision, e.into()))?,
        table_height: params.reconstruction.table_height,
    };
    let vision_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let pre = preshape_stage(acq, &silhouettes, centroid.point, params)
        .map_err(|e| stage(Stage::Preshape, e))?;
    let preshape_ms = t1.elapsed().as_secs_f64() * 1e3;
    let t2 = Instant::now();
    let (mut recon, _) = wrapped_reconstruction(
        &pre.preshape.ellipsoid,
        pre.centroid,
        &hull,
        &params.reconstruction.recon,
    )
    .map_err(|e| stage(Stage::Recon, e))?;
    let recon_info = recon.run(
        &hull,
        Observers {
            slot: None,
            callback: None,
        },
    );
    let surface = recon.surface_grid();
    let triangles = recon.reticulum().triangles();
    let recon_ms = t2.elapsed().as_secs_f64() * 1e3;
    let chosen = grasp_planner::best_fingers_near(
        hand,
        params.fingers,
        &surface,
        &pre.initial,
        params.planner,
    )
    .map_err(|e| stage(Stage::Plan, e.into()))?;
    let mut grasp = global_grasp(
        hand,
        &chosen,
        FinalSurface {
            preshape: pre.preshape,
            surface,
            triangles,
            recon_info,
            centroid: pre.centroid,
        },
        index,
        params,
    )?;
    let (plan, trajectories) = (grasp.timing_ms.plan, grasp.timing_ms.trajectories);
    grasp.timing_ms = StageTimings {
        vision: Some(vision_ms),
        preshape: Some(preshape_ms),
        recon: Some(recon_ms),
        plan,
        trajectories,
        clik: None,
        total: t_all.elapsed().as_secs_f64() * 1e3,
    };
    Ok(grasp)
}

/// The final surface of a reconstruction and what came with it, for [`global_grasp`].
struct FinalSurface {
    preshape: Preshape,
    surface: SurfaceGrid,
    triangles: Vec<[usize; 3]>,
    recon_info: ReconInfo,
    /// Used for the torques when the surface has no centroid.
    centroid: Point3,
}

/// The serial approach's plan on a final surface: the global search for `index` over grasps
/// of `chosen` fingers that the acceptance test's 3-D closure admits, then the
/// trajectories. Its timings hold only `plan` and `trajectories`.
fn global_grasp(
    hand: &Hand,
    chosen: &[usize],
    done: FinalSurface,
    index: TableIndex,
    params: &VisualGraspParams,
) -> Result<VisualGrasp, PipelineError> {
    let stage = |stage: Stage, e: PipelineError| PipelineError::Stage {
        stage,
        source: Box::new(e),
    };
    let FinalSurface {
        preshape,
        surface,
        triangles,
        recon_info,
        centroid,
    } = done;
    let t3 = Instant::now();
    // The best grasp the acceptance test can accept: 3-D closure with its friction too.
    let global = GlobalPlannerParams {
        check: CandidateCheck::Acceptance {
            friction: params.acceptance.friction,
        },
        ..params.global
    };
    let search = global_search(
        hand,
        chosen,
        &surface,
        &[&index],
        &global,
        &|done, total| crate::report_progress("global grasp search", done, total),
    )
    .map_err(|e| stage(Stage::Plan, e.into()))?;
    let best = &search.best[0];
    let com = surface.centroid().unwrap_or(centroid);
    let quality = table_quality(&best.contacts, com)
        .map_err(|e| stage(Stage::Plan, PlannerError::from(e).into()))?;
    let plan_ms = t3.elapsed().as_secs_f64() * 1e3;
    let history: Vec<Vec<TargetVisit>> = best
        .targets
        .iter()
        .map(|&i| {
            vec![TargetVisit {
                snapshot: 0,
                index: i,
                position: surface.points[i],
                normal: surface.normals[i],
            }]
        })
        .collect();
    let polygon = grasp_planner::polygon_order(hand, chosen).map_err(PipelineError::from)?;
    let t4 = Instant::now();
    let q = hold_idle_fingers(
        hand,
        &polygon,
        &best.palm_pose,
        &best.q,
        &surface,
        &params.idle_fingers,
    )
    .map_err(|e| stage(Stage::Trajectories, e.into()))?
    .q;
    let trajectory = grasp_trajectory(
        hand,
        &polygon,
        &history,
        &best.palm_pose,
        &q,
        &params.trajectory,
        params.idle_fingers.ground_height,
    )
    .map_err(|e| Arc::new(e.into()));
    let trajectories_ms = t4.elapsed().as_secs_f64() * 1e3;
    let timing_ms = StageTimings {
        plan: Some(plan_ms),
        trajectories: Some(trajectories_ms),
        total: plan_ms + trajectories_ms,
        ..StageTimings::default()
    };
    Ok(VisualGrasp {
        preshape,
        fingers: polygon,
        trajectory,
        contacts: best.contacts.clone(),
        palm_pose: best.palm_pose,
        q,
        history,
        quality,
        timing_ms,
        iterations: GraspIterations {
            recon: recon_info.iterations,
            snapshots: 1,
            moves: 0,
            evaluations: search.candidates,
        },
        reachable: true,
        sub_grid: None,
        iterated_search: None,
        recon_info,
        surface,
        triangles,
        acceptance: pending_acceptance(),
        fallback: None,
    })
}
