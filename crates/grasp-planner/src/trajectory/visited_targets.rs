//! The trajectories of a planned grasp from the targets each finger visited while the
//! planner ran (thesis Sec. 3.5): the visits the final palm can still use are the via
//! points, the last visit of each finger its contact.

use grasp_core::{Isometry3, Point3, Unit, Vector3};
use hand_model::{Hand, IkParams, IkWorkspace};

use crate::error::PlannerError;
use crate::local_planner::TargetVisit;
use crate::trajectory::{
    FingerTargets, HandTrajectory, SurfaceTarget, TrajectoryParams, plan_trajectory,
};

/// The trajectories of Sec. 3.5 for a planned grasp: each finger's visited targets (the
/// last is its contact), with the palm at `palm_pose` (the final grasp's). Visits recorded
/// on early, larger snapshots may lie out of reach of the final palm pose (the palm was
/// re-placed as the surface shrank); those via points are dropped — only the last target
/// must be reached exactly (Sec. 3.5). The hand starts from the IK solution for the first
/// kept floating points (from `q`). With a ground plane z = `ground_height` (the table),
/// via points where a link of the finger would reach below it are dropped too (visits on the
/// early snapshots, enlarged ellipsoids, may lie under the table). When the smoothed path between via points still leaves
/// the final palm's reach, the trajectory falls back to the final approach alone (from the
/// planner's floating configuration `q`), with a warning.
pub fn grasp_trajectory(
    hand: &Hand,
    fingers: &[usize],
    history: &[Vec<TargetVisit>],
    palm_pose: &Isometry3,
    q: &[f64],
    params: &TrajectoryParams,
    ground_height: Option<f64>,
) -> Result<HandTrajectory, PlannerError> {
    let mut ws = IkWorkspace::new(hand);
    let inv = palm_pose.inverse();
    let up = inv.rotation * Vector3::z();
    let ik = IkParams::default();
    let mut kept: Vec<Vec<TargetVisit>> = Vec::with_capacity(fingers.len());
    for (k, &f) in fingers.iter().enumerate() {
        let h = history.get(k).map(Vec::as_slice).unwrap_or(&[]);
        let mut keep = Vec::with_capacity(h.len());
        for (i, v) in h.iter().enumerate() {
            let floating =
                v.position + v.normal.into_inner() * (params.delta_f + params.tip_radius);
            let mut qq = q.to_vec();
            let info =
                hand.solve_fingertip_position(f, &(inv * floating), &mut qq, &ik, &mut ws)?;
            let above = match ground_height {
                Some(g) => {
                    hand.finger_lowest_height(&hand.link_poses(&qq)?, f, &up)?
                        + palm_pose.translation.vector.z
                        >= g
                }
                None => true,
            };
            if i + 1 == h.len() || (info.residual <= 1e-5 && above) {
                keep.push(*v);
            }
        }
        kept.push(keep);
    }
    let history = &kept;
    let mut q_start = q.to_vec();
    for (k, &f) in fingers.iter().enumerate() {
        if let Some(first) = history.get(k).and_then(|h| h.first()) {
            let floating =
                first.position + first.normal.into_inner() * (params.delta_f + params.tip_radius);
            hand.solve_fingertip_position(f, &(inv * floating), &mut q_start, &ik, &mut ws)?;
        }
    }
    let requests: Vec<FingerTargets> = fingers
        .iter()
        .zip(history)
        .map(|(&f, h)| FingerTargets {
            finger: f,
            targets: h
                .iter()
                .map(|v| SurfaceTarget {
                    position: v.position,
                    normal: v.normal.into_inner(),
                })
                .collect(),
        })
        .collect();
    match plan_trajectory(hand, palm_pose, &q_start, &requests, params) {
        Ok(t) => Ok(t),
        Err(e @ (PlannerError::IkFailed { .. } | PlannerError::Collision { .. }))
            if history.iter().any(|h| h.len() > 1) =>
        {
            // The fallback: each finger's final target only, from the planner's floating
            // configuration — the final approach along the normal, whose ends the planner
            // checked reachable, from joints it checked collision-free. (The earlier targets
            // were judged from earlier palms: seen from the final one, the path through
            // them may leave the reach or bring two fingers' links together.)
            tracing::warn!(
                "the smoothed path through the visited targets fails from the final palm \
                 ({e}); planning the final approach alone"
            );
            let finals: Vec<FingerTargets> = requests
                .into_iter()
                .map(|r| FingerTargets {
                    finger: r.finger,
                    targets: r.targets.last().copied().into_iter().collect(),
                })
                .collect();
            plan_trajectory(hand, palm_pose, q, &finals, params)
        }
        Err(e) => Err(e),
    }
}

/// Each finger's visits with its final contact on the last surface appended (a finger that
/// stopped moving early was last recorded on an earlier, larger snapshot).
pub fn with_final_contacts(
    history: &[Vec<TargetVisit>],
    targets: &[usize],
    contacts: &[(Point3, Unit<Vector3>)],
) -> Vec<Vec<TargetVisit>> {
    debug_assert!(history.len() == targets.len() && targets.len() == contacts.len());
    history
        .iter()
        .zip(targets)
        .zip(contacts)
        .map(|((h, &t), &(position, normal))| {
            let mut h = h.clone();
            let fin = TargetVisit {
                snapshot: h.last().map_or(0, |v| v.snapshot),
                index: t,
                position,
                normal,
            };
            if h.last().is_none_or(|v| v.position != fin.position) {
                h.push(fin);
            }
            h
        })
        .collect()
}
