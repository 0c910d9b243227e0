//! A held grasp: the hand-object CLIK of [`crate::hand_object`] started from a grasp found
//! elsewhere (a planned grasp of a reconstructed object, say) instead of from fingers
//! closed onto a closed-form object.
//!
//! **Inputs.** The hand's configuration at the grasp, the object frame's pose in the hand's
//! base frame (the frame of `hand-model`'s forward kinematics), and for each grasping finger
//! a chart of the object's surface around its contact (object frame; for a reconstructed
//! surface, a `contact_kinematics::QuadricPatch` fitted around the contact point).
//!
//! **Seating.** A planned configuration puts each fingertip near its contact — at the
//! floating point δ_f off the surface where the planner's trajectory ends, or on the contact
//! to the inverse-kinematics residual — but the closed-chain model needs the tip exactly on
//! its chart. Each finger is therefore seated first: minimum-norm Newton steps of its own
//! joints on the signed distance `f = n·(p_f − c(ξ*))` to the chart (`ξ*` the foot point,
//! `n` the outward normal there; steps of at most 0.05 rad, joints kept inside their limits)
//! until `|f| ≤ 1e-10` m; the contact closure then gives `ξ_i` (fixed from then on: a hard
//! finger does not slide, so each contact stays at its material point and its patch is fitted
//! once) and `θ_i`. A tip farther than [`HeldGraspParams::seat_tolerance`] from its chart is
//! an error: the grasp and the surface do not belong together.

use contact_kinematics::{ClosureParams, GaussFrame, SurfaceChart, contact_closure};
use grasp_core::{Isometry3, Vector3};
use hand_model::{FingertipKinematics, Hand};
use nalgebra::DVector;

use crate::error::{ScenarioError, check_positive};
use crate::hand_object::{
    FingerLayout, HandClikParams, HandScenario, ObjectMotion, check_finger_count,
};
use crate::object_motion::ObjectPath;

/// Newton iterations of the seating of one finger.
const SEAT_ITERATIONS: usize = 100;

/// One grasping finger of a held grasp and the chart of the surface at its contact.
#[derive(Debug)]
pub struct HeldContact {
    /// The finger's `hand-model` name.
    pub finger: String,
    /// The object's surface around the contact (object frame, m).
    pub chart: Box<dyn SurfaceChart>,
}

/// A grasp to manipulate from.
#[derive(Debug)]
pub struct HeldGrasp {
    /// The hand's full configuration at the grasp (`hand-model` dof order, rad or m).
    pub q: Vec<f64>,
    /// The object frame's pose in the hand's base frame (the forward kinematics' frame).
    pub object_pose: Isometry3,
    /// The grasping fingers (3 or 4, distinct) with their charts.
    pub contacts: Vec<HeldContact>,
}

/// Parameters of [`HandScenario::holding`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeldGraspParams {
    /// The CLIK's step, gains and tolerances.
    pub clik: HandClikParams,
    /// Largest distance (m) of a planned fingertip from its chart that seating may close.
    /// Default 2 cm: a planned grasp's trajectory ends at the floating points, δ_f (about
    /// 1 cm) off the contacts, and seating is the last approach onto the surface.
    pub seat_tolerance: f64,
}

impl Default for HeldGraspParams {
    fn default() -> Self {
        Self {
            clik: HandClikParams::default(),
            seat_tolerance: 0.02,
        }
    }
}

/// How far seating moved each finger's tip onto its chart (m), `contacts` order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeatInfo {
    /// The tip's distance from its chart before seating (m).
    pub distances: Vec<f64>,
    /// The largest joint change seating made on each finger (rad).
    pub joint_changes: Vec<f64>,
}

impl HandScenario {
    /// The scenario started from `grasp`, its object moving along `motion` (relative to
    /// `grasp.object_pose`, palm-frame axes): seats every fingertip on its chart (module
    /// docs), then builds the tasks of `params.clik`. Errors on a configuration of the wrong
    /// length or outside the limits, a finger that is not in the hand or listed twice, 3 or
    /// 4 fingers not given, a tip farther than the seat tolerance from its chart, and an
    /// invalid motion.
    pub fn holding(
        hand: Hand,
        grasp: HeldGrasp,
        motion: &ObjectMotion,
        params: &HeldGraspParams,
    ) -> Result<(Self, SeatInfo), ScenarioError> {
        params.clik.validate()?;
        check_positive("seat_tolerance", params.seat_tolerance)?;
        check_finger_count(grasp.contacts.len())?;
        hand.check_configuration(&grasp.q)?;
        hand.check_limits(&grasp.q)?;
        let o = &grasp.object_pose;
        if !(o.translation.vector.iter().all(|v| v.is_finite())
            && o.rotation.coords.iter().all(|v| v.is_finite()))
        {
            return Err(ScenarioError::NonFinite {
                what: "held object pose",
            });
        }
        let path = ObjectPath::new(grasp.object_pose, motion)?;
        let names: Vec<String> = grasp.contacts.iter().map(|c| c.finger.clone()).collect();
        let charts: Vec<Box<dyn SurfaceChart>> =
            grasp.contacts.into_iter().map(|c| c.chart).collect();
        let mut layout = FingerLayout::new(&hand, &names, &charts)?;
        let mut q = grasp.q;
        let mut kin = FingertipKinematics::new(&hand);
        let mut x0 = DVector::zeros(layout.n_vars);
        let mut seat = SeatInfo {
            distances: Vec::new(),
            joint_changes: Vec::new(),
        };
        let loose = ClosureParams {
            surface_tolerance: 1.0,
            ..ClosureParams::default()
        };
        for ((g, chart), name) in layout.fingers.iter_mut().zip(&charts).zip(&names) {
            let chart = &**chart;
            let q_before: Vec<f64> = g.dofs.iter().map(|&d| q[d]).collect();
            let mut first = None;
            let mut residual = f64::INFINITY;
            for _ in 0..SEAT_ITERATIONS {
                hand.fingertip_kinematics(&q, &mut kin)?;
                let tip = kin.tip_pose(g.hand_index);
                let (eta, info) = contact_closure(chart, o, &tip, None, &loose)?;
                let f = info.signed_distance;
                residual = f.abs();
                if first.is_none() {
                    first = Some(info.distance);
                    if info.distance > params.seat_tolerance {
                        return Err(ScenarioError::Finger {
                            finger: name.clone(),
                            reason: format!(
                                "its tip is {:.2} mm from the surface at its contact (seat \
                                 tolerance {:.2} mm): the grasp does not touch this surface",
                                info.distance * 1e3,
                                params.seat_tolerance * 1e3
                            ),
                        });
                    }
                }
                if residual <= 1e-10 {
                    break;
                }
                let normal: Vector3 = o.rotation * GaussFrame::new(chart, &eta.xi)?.normal();
                let j = kin.jacobian(g.hand_index);
                let row: Vec<f64> = (0..g.n_joints)
                    .map(|c| (0..3).map(|r| normal[r] * j[(r, c)]).sum())
                    .collect();
                let nn: f64 = row.iter().map(|v| v * v).sum();
                if nn < 1e-24 {
                    break;
                }
                let big = row.iter().map(|v| (v * f / nn).abs()).fold(0.0, f64::max);
                let scale = if big > 0.05 { 0.05 / big } else { 1.0 };
                for (c, &d) in g.dofs.iter().enumerate() {
                    let l = hand.dof_joint(d).limits;
                    q[d] = (q[d] - scale * row[c] * f / nn).clamp(l.lower, l.upper);
                }
            }
            if residual > 1e-9 {
                return Err(ScenarioError::Finger {
                    finger: name.clone(),
                    reason: format!(
                        "its tip cannot be seated on the surface at its contact (still {:.3e} m \
                         off after {SEAT_ITERATIONS} Newton steps; a joint at its limit?)",
                        residual
                    ),
                });
            }
            let tip = hand.fingertip_pose(g.hand_index, &q)?;
            let (eta, _) = contact_closure(chart, o, &tip, None, &ClosureParams::default())?;
            let gauss = GaussFrame::new(chart, &eta.xi)?;
            g.xi = eta.xi;
            g.point = gauss.point.coords;
            g.frame = gauss.rotation;
            g.gauss = gauss;
            for (k, &d) in g.dofs.iter().enumerate() {
                x0[g.offset + k] = q[d];
            }
            for k in 0..3 {
                x0[g.offset + g.n_joints + k] = eta.theta[k];
            }
            seat.distances.push(first.unwrap_or(0.0));
            seat.joint_changes.push(
                g.dofs
                    .iter()
                    .zip(&q_before)
                    .map(|(&d, b)| (q[d] - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        let scenario = Self::assemble(hand, params.clik.clone(), charts, layout, q, x0, path)?;
        Ok((scenario, seat))
    }
}
