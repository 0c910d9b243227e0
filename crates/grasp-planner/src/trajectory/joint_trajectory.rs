//! Joint trajectories from fingertip paths: all fingers synchronised, fingertip IK warm
//! started along the path, joint-limit and collision checks (thesis Sec. 3.5).
//!
//! **Frames.** Targets and fingertip paths are in `world` (or any frame the caller uses for
//! the object); `T_world_palm` places the hand's `base` (palm) frame in it — the grasp
//! planner chooses it (an ideal arm holds the palm still during the grasp). IK targets are
//! `T_world_palm⁻¹ · p(t)`.
//!
//! **Synchronisation.** Every finger uses the same phase times: the transfer lasts the
//! longest of the fingers' minimum durations ([`FingertipPath::min_transfer_duration`] at
//! [`TrajectoryParams::max_tip_speed`], at least
//! [`TrajectoryParams::min_transfer_duration`]); the approach lasts
//! [`TrajectoryParams::approach_duration`] or longer if the speed limit needs it. Both are
//! rounded up to whole sample periods, so samples fall exactly on the phase boundaries and
//! on the end.
//!
//! **IK.** At each sample every moving finger's fingertip is solved with
//! [`Hand::solve_fingertip_position`], warm-started from the previous sample's joints (the
//! first sample from the start configuration). A residual above
//! [`TrajectoryParams::max_ik_residual`] is an unreachable target:
//! [`PlannerError::IkFailed`] with the finger's name and the time. The IK clamps to the
//! joint limits, so they hold by construction; the smallest normalised limit distance
//! (hand-model's `finger_limit_distance`: 1 mid-range, 0 on a limit) is reported.
//!
//! **Velocities** are central differences of the sampled joint positions (consistent with
//! them, as a ROS controller that interpolates expects), exactly zero at the first and last
//! samples, where the time law is at rest.
//!
//! **Collisions.** At every sample (if enabled) each moving finger's distance to the palm
//! and to every other finger must exceed [`TrajectoryParams::min_clearance`]
//! ([`PlannerError::Collision`] otherwise). Contact with the object at the end is the goal
//! and is not checked; neither is the object along the path, which the δ_f stand-off keeps
//! away.

use grasp_core::{Pose, Vector3};
use hand_model::{Hand, IkWorkspace};
use rayon::prelude::*;

use super::fingertip_path::{FingertipPath, PhaseTiming, SurfaceTarget};
use super::params::TrajectoryParams;
use crate::error::PlannerError;
use grasp_core::Point3;
use grasp_core::QuinticTimeLaw;

/// The intermediate targets of one finger, in visiting order (the last = final contact).
#[derive(Debug, Clone, PartialEq)]
pub struct FingerTargets {
    /// The finger's index in [`Hand::fingers`].
    pub finger: usize,
    /// Surface points with outward normals (`world` frame).
    pub targets: Vec<SurfaceTarget>,
}

/// One finger's Cartesian samples, for plotting and for a Cartesian controller (`world`).
#[derive(Debug, Clone, PartialEq)]
pub struct FingertipTrajectory {
    /// The finger's index in [`Hand::fingers`].
    pub finger: usize,
    /// The finger's name.
    pub name: String,
    /// The geometric path (filtered targets, via points, contact, normal).
    pub path: FingertipPath,
    /// Planned fingertip position at each sample (m).
    pub positions: Vec<Point3>,
    /// Planned fingertip velocity at each sample (m/s).
    pub velocities: Vec<Vector3>,
}

/// What [`plan_trajectory`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryInfo {
    /// Transfer phase duration (s).
    pub transfer_duration: f64,
    /// Approach phase duration (s).
    pub approach_duration: f64,
    /// Number of samples (including both ends).
    pub samples: usize,
    /// Total IK iterations over all samples and fingers.
    pub ik_iterations: usize,
    /// Largest IK residual at a sample (m).
    pub max_ik_residual: f64,
    /// Largest distance between a planned fingertip position and the FK of the final joint
    /// configuration of its sample (m) — the tracking error of the joint trajectory.
    pub max_tracking_error: f64,
    /// Largest planned fingertip speed (m/s).
    pub max_tip_speed: f64,
    /// Smallest normalised joint-limit distance of a moving finger over the trajectory
    /// (1 = mid-range, 0 = on a limit).
    pub min_limit_distance: f64,
    /// Smallest finger–finger distance met by a moving finger (m; `None` if not checked or
    /// no shapes).
    pub min_finger_finger_distance: Option<f64>,
    /// Smallest finger–palm distance of a moving finger (m; `None` if not checked or no
    /// shapes).
    pub min_finger_palm_distance: Option<f64>,
}

/// A sampled joint trajectory of the whole hand with its fingertip paths.
#[derive(Debug, Clone, PartialEq)]
pub struct HandTrajectory {
    /// Names of the full configuration's joints (hand-model's order).
    pub joint_names: Vec<String>,
    /// Sample times from the start (s), `0, dt, …, T`.
    pub times: Vec<f64>,
    /// Full joint configuration at each sample (rad or m).
    pub positions: Vec<Vec<f64>>,
    /// Joint velocities at each sample (rad/s or m/s): central differences, zero at both
    /// ends.
    pub velocities: Vec<Vec<f64>>,
    /// Joint accelerations at each sample (rad/s² or m/s²): second central differences,
    /// zero at both ends (the quintic time law starts and ends at rest with zero
    /// acceleration).
    pub accelerations: Vec<Vec<f64>>,
    /// The moving fingers' Cartesian samples, in the order of the request.
    pub fingertips: Vec<FingertipTrajectory>,
    /// The palm pose used, `T_world_palm`.
    pub world_palm: Pose,
    /// The palm link's name (the `base` frame).
    pub base_frame: String,
    /// Measurements.
    pub info: TrajectoryInfo,
}

/// What the collision check of the samples found: the earliest collision (sample index and
/// error) and the smallest finger–palm and finger–finger distances.
#[derive(Debug, Default)]
struct SampleCollisions {
    first: Option<(usize, PlannerError)>,
    palm: Option<f64>,
    fingers: Option<f64>,
}

impl SampleCollisions {
    fn merge(self, other: Self) -> Self {
        let first = match (self.first, other.first) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        Self {
            first,
            palm: min_opt(self.palm, other.palm),
            fingers: min_opt(self.fingers, other.fingers),
        }
    }
}

/// The finger–palm and finger–finger check of every sample (`positions[k]` at `times[k]`)
/// for the `moving` fingers (hand index, name) against the palm and every other finger,
/// each pair once. Data-parallel over the samples (rayon); each worker starts from the
/// minima `seed` found so far (at earlier samples), keeps its running minima and asks only
/// for distances below them or the clearance ([`Hand::finger_palm_distance_below`]), so the
/// minima and the earliest collision are exactly those of a sequential pass.
fn sample_collisions(
    hand: &Hand,
    positions: &[Vec<f64>],
    times: &[f64],
    moving: &[(usize, &str)],
    clearance: f64,
    seed: (Option<f64>, Option<f64>),
) -> Result<SampleCollisions, PlannerError> {
    let start = || SampleCollisions {
        first: None,
        palm: seed.0,
        fingers: seed.1,
    };
    positions
        .par_iter()
        .enumerate()
        .try_fold(start, |mut acc, (k, q)| {
            if acc.first.is_some() {
                // A worker's samples come in order: later ones cannot be the earliest.
                return Ok(acc);
            }
            let placed = hand.placed_shapes(q)?;
            let collision = |finger: &str, other: String, distance: f64| PlannerError::Collision {
                finger: finger.to_string(),
                other,
                time: times[k],
                distance,
                clearance,
            };
            for &(f, name) in moving {
                let limit = acc.palm.unwrap_or(f64::INFINITY).max(clearance);
                let d = hand.placed_finger_palm_distance_below(&placed, f, limit)?;
                if let Some(d) = d.filter(|d| *d <= clearance) {
                    acc.first = Some((k, collision(name, "palm".into(), d)));
                    return Ok(acc);
                }
                acc.palm = min_opt(acc.palm, d);
                for (g, other) in hand.fingers().iter().enumerate() {
                    // Each pair once: skip g < f when g also moves.
                    if g == f || (moving.iter().any(|m| m.0 == g) && g < f) {
                        continue;
                    }
                    let limit = acc.fingers.unwrap_or(f64::INFINITY).max(clearance);
                    let d = hand.placed_finger_finger_distance_below(&placed, f, g, limit)?;
                    if let Some(d) = d.filter(|d| *d <= clearance) {
                        let other = format!("finger `{}`", other.name);
                        acc.first = Some((k, collision(name, other, d)));
                        return Ok(acc);
                    }
                    acc.fingers = min_opt(acc.fingers, d);
                }
            }
            Ok(acc)
        })
        .try_reduce(start, |a, b| Ok(a.merge(b)))
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Plans the synchronised trajectories of the fingers in `requests` (thesis Sec. 3.5):
/// filter, via points, δ_f-lifted transfer, perpendicular approach, quintic timing, IK,
/// checks. Fingers not in `requests` stay at `q_start`.
///
/// Errors: bad parameters, a finger index out of range or repeated, empty or non-finite
/// targets, a `q_start` of the wrong length or outside the joint limits, an unreachable
/// path point ([`PlannerError::IkFailed`]), a collision ([`PlannerError::Collision`]).
///
/// ```
/// use grasp_core::{Point3, Pose, Vector3};
/// use grasp_planner::trajectory::{plan_trajectory, FingerTargets, SurfaceTarget, TrajectoryParams};
/// use hand_model::{Hand, HandOptions};
///
/// let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
/// let q0 = hand.mid_configuration();
/// let index = hand.finger_index("index").unwrap();
/// let world_palm = Pose::identity();
/// // One target: a contact 2 cm ahead of the index tip (palm +y) on a surface facing it.
/// let tip = Point3::from(hand.fingertip_pose(index, &q0).unwrap().translation.vector);
/// let contact = SurfaceTarget::new(tip + Vector3::new(0.0, 0.02, 0.0), -Vector3::y());
/// let req = [FingerTargets { finger: index, targets: vec![contact] }];
/// let traj = plan_trajectory(&hand, &world_palm, &q0, &req, &TrajectoryParams::default())?;
/// let last = traj.positions.last().unwrap();
/// let reached = hand.fingertip_pose(index, last).unwrap().translation.vector;
/// assert!((reached - contact.position.coords).norm() < 1e-5);
/// assert_eq!(traj.info.approach_duration, 0.5);
/// # Ok::<(), grasp_planner::PlannerError>(())
/// ```
pub fn plan_trajectory(
    hand: &Hand,
    world_palm: &Pose,
    q_start: &[f64],
    requests: &[FingerTargets],
    params: &TrajectoryParams,
) -> Result<HandTrajectory, PlannerError> {
    params.validate()?;
    hand.check_limits(q_start)?;
    let paths = fingertip_paths(hand, world_palm, q_start, requests, params)?;
    let phases = phase_samples(&paths, params)?;
    let samples = phases.samples;
    let mut fingertips: Vec<FingertipTrajectory> = paths
        .into_iter()
        .zip(requests)
        .map(|((name, path), req)| FingertipTrajectory {
            finger: req.finger,
            name,
            path,
            positions: Vec::with_capacity(samples),
            velocities: Vec::with_capacity(samples),
        })
        .collect();
    let mut info = TrajectoryInfo {
        transfer_duration: phases.timing.transfer.duration(),
        approach_duration: phases.timing.approach.duration(),
        samples,
        ik_iterations: 0,
        max_ik_residual: 0.0,
        max_tracking_error: 0.0,
        max_tip_speed: 0.0,
        min_limit_distance: f64::INFINITY,
        min_finger_finger_distance: None,
        min_finger_palm_distance: None,
    };
    // A kinematics failure is reported after the collision check of the samples before
    // it, so the earliest problem is the one reported.
    let (positions, failure) = kinematics_pass(
        hand,
        world_palm,
        q_start,
        &phases,
        &mut fingertips,
        params,
        &mut info,
    );
    if params.check_collisions {
        check_collisions(
            hand,
            &positions,
            &phases.times,
            &fingertips,
            params,
            &mut info,
        )?;
    }
    if let Some(e) = failure {
        return Err(e);
    }
    if fingertips.is_empty() {
        info.min_limit_distance = 1.0_f64.min(
            (0..hand.fingers().len())
                .map(|f| hand.finger_limit_distance(f, q_start))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .fold(f64::INFINITY, f64::min),
        );
    }
    let velocities = central_difference_velocities(&positions, hand.dof(), samples, params);
    let accelerations = central_difference_accelerations(&positions, hand.dof(), samples, params);

    Ok(HandTrajectory {
        joint_names: hand.joint_names().into_iter().map(String::from).collect(),
        times: phases.times,
        positions,
        velocities,
        accelerations,
        fingertips,
        world_palm: *world_palm,
        base_frame: hand.links()[hand.palm_link()].name.clone(),
        info,
    })
}

/// Each request's fingertip path (palm frame, m) from its tip at `q_start`, after checking
/// the request: a finger of the hand, not repeated, with at least one finite target whose
/// normal is not zero.
fn fingertip_paths(
    hand: &Hand,
    world_palm: &Pose,
    q_start: &[f64],
    requests: &[FingerTargets],
    params: &TrajectoryParams,
) -> Result<Vec<(String, FingertipPath)>, PlannerError> {
    let mut paths = Vec::with_capacity(requests.len());
    for (r, req) in requests.iter().enumerate() {
        let finger = hand.finger(req.finger)?;
        let name = finger.name.clone();
        if requests[..r].iter().any(|o| o.finger == req.finger) {
            return Err(PlannerError::DuplicateFinger { finger: name });
        }
        if req.targets.is_empty() {
            return Err(PlannerError::EmptyTargets { finger: name });
        }
        for (index, t) in req.targets.iter().enumerate() {
            let reason = if t.position.iter().any(|v| !v.is_finite()) {
                Some("position is not finite")
            } else if t.normal.iter().any(|v| !v.is_finite()) {
                Some("normal is not finite")
            } else if t.normal.norm() < 1e-12 {
                Some("normal has zero length")
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(PlannerError::InvalidTarget {
                    finger: name,
                    index,
                    reason,
                });
            }
        }
        let start =
            world_palm * Point3::from(hand.fingertip_pose(req.finger, q_start)?.translation.vector);
        paths.push((name, FingertipPath::new(start, &req.targets, params)?));
    }
    Ok(paths)
}

/// The common phase timing of all fingers and its sample times.
struct PhaseSamples {
    /// Transfer and approach laws, each lasting whole sample periods.
    timing: PhaseTiming,
    /// `k · dt`, k = 0 … samples − 1 (s).
    times: Vec<f64>,
    samples: usize,
}

/// The transfer and approach durations every path allows (at most `max_tip_speed`, at
/// least the parameters' minima), rounded up to whole sample periods.
fn phase_samples(
    paths: &[(String, FingertipPath)],
    params: &TrajectoryParams,
) -> Result<PhaseSamples, PlannerError> {
    let dt = params.sample_period;
    let round_up = |t: f64| {
        let n = (t / dt - 1e-9).ceil().max(0.0);
        (n as usize, n * dt)
    };
    let transfer_min = paths
        .iter()
        .map(|(_, p)| p.min_transfer_duration(params.max_tip_speed))
        .fold(params.min_transfer_duration, f64::max);
    let approach_min = paths
        .iter()
        .map(|(_, p)| p.min_approach_duration(params.max_tip_speed))
        .fold(params.approach_duration, f64::max);
    let (n_transfer, t_transfer) = round_up(transfer_min);
    let (n_approach, t_approach) = round_up(approach_min);
    let timing = PhaseTiming {
        transfer: QuinticTimeLaw::new(t_transfer)?,
        approach: QuinticTimeLaw::new(t_approach)?,
    };
    let samples = n_transfer + n_approach + 1;
    let times: Vec<f64> = (0..samples).map(|k| k as f64 * dt).collect();
    Ok(PhaseSamples {
        timing,
        times,
        samples,
    })
}

/// The kinematics, sample by sample: each fingertip's sample, the IK from the previous
/// sample's solution, the joint limits, the tracking error and the limit distance into
/// `info`. Returns the joint samples up to the first failure, and that failure.
fn kinematics_pass(
    hand: &Hand,
    world_palm: &Pose,
    q_start: &[f64],
    phases: &PhaseSamples,
    fingertips: &mut [FingertipTrajectory],
    params: &TrajectoryParams,
    info: &mut TrajectoryInfo,
) -> (Vec<Vec<f64>>, Option<PlannerError>) {
    let PhaseSamples { timing, times, .. } = phases;
    let palm_world = world_palm.inverse();
    let mut ws = IkWorkspace::new(hand);
    let mut q = q_start.to_vec();
    let mut positions = Vec::with_capacity(times.len());
    let mut failure: Option<PlannerError> = None;
    for &t in times {
        let step = (|| -> Result<(), PlannerError> {
            for ft in fingertips.iter_mut() {
                let (p, v) = ft.path.sample(t, timing);
                info.max_tip_speed = info.max_tip_speed.max(v.norm());
                let target = palm_world * p;
                let ik =
                    hand.solve_fingertip_position(ft.finger, &target, &mut q, &params.ik, &mut ws)?;
                info.ik_iterations += ik.iterations;
                info.max_ik_residual = info.max_ik_residual.max(ik.residual);
                if ik.residual > params.max_ik_residual {
                    return Err(PlannerError::IkFailed {
                        finger: ft.name.clone(),
                        time: t,
                        residual: ik.residual,
                        tolerance: params.max_ik_residual,
                    });
                }
                ft.positions.push(p);
                ft.velocities.push(v);
            }
            hand.check_limits(&q)?;
            for ft in fingertips.iter() {
                let tip = world_palm
                    * Point3::from(hand.fingertip_pose(ft.finger, &q)?.translation.vector);
                let planned = ft.positions.last().expect("pushed above");
                info.max_tracking_error = info.max_tracking_error.max((tip - planned).norm());
                info.min_limit_distance = info
                    .min_limit_distance
                    .min(hand.finger_limit_distance(ft.finger, &q)?);
            }
            Ok(())
        })();
        match step {
            Ok(()) => positions.push(q.clone()),
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    (positions, failure)
}

/// The collision check of the joint samples (the moving fingers against each other and
/// the palm, clearance `min_clearance`); the minimum distances into `info`.
fn check_collisions(
    hand: &Hand,
    positions: &[Vec<f64>],
    times: &[f64],
    fingertips: &[FingertipTrajectory],
    params: &TrajectoryParams,
    info: &mut TrajectoryInfo,
) -> Result<(), PlannerError> {
    let moving: Vec<(usize, &str)> = fingertips
        .iter()
        .map(|ft| (ft.finger, ft.name.as_str()))
        .collect();
    // The last sample first (the closed grasp: fingers nearest each other), for its
    // minima only: every query of the pass below is bounded by them, so pairs farther
    // apart cost no parry query. Then in blocks, in time order, each block
    // data-parallel: a path that collides early is rejected without checking the rest.
    const BLOCK: usize = 32;
    let mut found = SampleCollisions::default();
    if let Some(last) = positions.len().checked_sub(1) {
        let last = sample_collisions(
            hand,
            &positions[last..],
            &times[last..=last],
            &moving,
            params.min_clearance,
            (None, None),
        )?;
        found.palm = last.palm;
        found.fingers = last.fingers;
    }
    let mut start = 0;
    while start < positions.len() {
        let end = (start + BLOCK).min(positions.len());
        let here = sample_collisions(
            hand,
            &positions[start..end],
            &times[start..end],
            &moving,
            params.min_clearance,
            (found.palm, found.fingers),
        )?;
        start = end;
        found = found.merge(here);
        if let Some((_, e)) = found.first {
            return Err(e);
        }
    }
    info.min_finger_palm_distance = found.palm;
    info.min_finger_finger_distance = found.fingers;
    Ok(())
}

/// Second-central-difference joint accelerations (rad/s²), zero at both ends.
fn central_difference_accelerations(
    positions: &[Vec<f64>],
    dof: usize,
    samples: usize,
    params: &TrajectoryParams,
) -> Vec<Vec<f64>> {
    let dt2 = params.sample_period * params.sample_period;
    let mut accelerations = vec![vec![0.0; dof]; samples];
    for k in 1..samples.saturating_sub(1) {
        for j in 0..dof {
            accelerations[k][j] =
                (positions[k + 1][j] - 2.0 * positions[k][j] + positions[k - 1][j]) / dt2;
        }
    }
    accelerations
}

/// Central-difference joint velocities (rad/s), zero at both ends (the law is at rest
/// there).
fn central_difference_velocities(
    positions: &[Vec<f64>],
    dof: usize,
    samples: usize,
    params: &TrajectoryParams,
) -> Vec<Vec<f64>> {
    let dt = params.sample_period;
    let mut velocities = vec![vec![0.0; dof]; samples];
    for k in 1..samples.saturating_sub(1) {
        for j in 0..dof {
            velocities[k][j] = (positions[k + 1][j] - positions[k - 1][j]) / (2.0 * dt);
        }
    }
    velocities
}
