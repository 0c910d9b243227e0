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
//! its chart. Each finger is therefore seated first, moving only its own joints (steps of at
//! most 0.05 rad, joints kept inside their limits, a joint on a limit held there while the
//! others go on): with a planned contact point, damped least squares on the tip position
//! onto the chart point nearest to it (to 1e-11 m) — the last approach from the floating
//! point to the touching point; when a joint on its limit stops the tip within 1 mm of that
//! point, then onto the surface there as without one; without one, minimum-norm Newton steps on the signed
//! distance `f = n·(p_f − c(ξ*))` to the chart (`ξ*` the foot point, `n` the outward
//! normal there) to 1e-10 m. The contact closure then gives `ξ_i` (fixed from then on
//! for a hard finger, which does not slide, so its contact stays at its material point and
//! its patch is fitted once; a sliding contact moves and is re-fitted,
//! [`crate::sliding_contact`]) and `θ_i`. A tip farther than [`HeldGraspParams::seat_tolerance`] from its
//! seat is an error: the grasp and the surface do not belong together.

use contact_kinematics::{ClosureParams, GaussFrame, SurfaceChart, contact_closure};
use grasp_core::{Isometry3, Point3, Vector3};
use hand_model::{FingertipKinematics, Hand};
use nalgebra::DVector;

use crate::error::{ScenarioError, check_positive};
use crate::hand_object::{
    FingerLayout, GraspFinger, HandClikParams, HandScenario, ObjectMotion, check_finger_count,
};
use crate::object_motion::ObjectPath;
use crate::sliding_contact::{ContactChart, ContactSlide, SlidePatches, Sliding};

/// Newton iterations of the seating of one finger.
const SEAT_ITERATIONS: usize = 100;

/// One grasping finger of a held grasp and the chart of the surface at its contact.
#[derive(Debug)]
pub struct HeldContact {
    /// The finger's `hand-model` name.
    pub finger: String,
    /// The object's surface around the contact (object frame, m).
    pub chart: ContactChart,
    /// The planned contact point (object frame, m), when known: the tip is seated on the
    /// chart point nearest to it. `None`: on the chart point nearest to the tip.
    pub contact: Option<Point3>,
    /// `Some`: the contact slides ([`crate::sliding_contact`]); `None`: a hard finger.
    pub sliding: Option<Sliding>,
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
        let targets: Vec<Option<Point3>> = grasp.contacts.iter().map(|c| c.contact).collect();
        let mut charts: Vec<Box<dyn SurfaceChart>> = Vec::new();
        let mut slides = Vec::new();
        for c in grasp.contacts {
            if let Some(t) = c.sliding.and_then(|s| s.target)
                && t.iter().any(|v| !v.is_finite())
            {
                return Err(ScenarioError::NonFinite {
                    what: "sliding-contact target",
                });
            }
            let (chart, patches): (Box<dyn SurfaceChart>, _) = match c.chart {
                ContactChart::Global(chart) => (chart, None),
                ContactChart::Patch { patch, atlas } => {
                    atlas.validate()?;
                    (
                        Box::new(patch),
                        Some(SlidePatches {
                            first: patch,
                            atlas,
                        }),
                    )
                }
            };
            charts.push(chart);
            slides.push(c.sliding.map(|s| ContactSlide {
                target: s.target,
                patches,
            }));
        }
        let mut layout = FingerLayout::new(&hand, &names, &charts, slides)?;
        let mut q = grasp.q;
        let mut kin = FingertipKinematics::new(&hand);
        let mut x0 = DVector::zeros(layout.n_vars);
        let mut seat = SeatInfo {
            distances: Vec::new(),
            joint_changes: Vec::new(),
        };
        for (((g, chart), name), target) in layout
            .fingers
            .iter_mut()
            .zip(&charts)
            .zip(&names)
            .zip(&targets)
        {
            let chart = &**chart;
            let q_before: Vec<f64> = g.dofs.iter().map(|&d| q[d]).collect();
            let seat_request = Seat {
                chart,
                object: o,
                target: target.as_ref(),
                finger: name,
                tolerance: params.seat_tolerance,
            };
            let first = seat_finger(&hand, &mut kin, &mut q, g, &seat_request)?;
            g.close_contact(&hand, chart, o, &q, &mut x0)?;
            seat.distances.push(first);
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

/// Where and how one finger is seated.
#[derive(Clone, Copy)]
struct Seat<'a> {
    /// The surface at its contact (object frame).
    chart: &'a dyn SurfaceChart,
    /// The object frame in the hand's base frame.
    object: &'a Isometry3,
    /// The planned touching point (object frame), if any.
    target: Option<&'a Point3>,
    /// The finger's name (for errors).
    finger: &'a str,
    /// Largest distance (m) seating may close.
    tolerance: f64,
}

/// Seats finger `g` as `seat` says (module docs, Seating), moving its joints in `q`: onto the
/// chart point nearest the target, or onto the surface nearest the tip. Returns the tip's
/// distance from its seat before seating (m); errors beyond the tolerance and when the tip
/// cannot be seated.
fn seat_finger(
    hand: &Hand,
    kin: &mut FingertipKinematics,
    q: &mut [f64],
    g: &GraspFinger,
    seat: &Seat<'_>,
) -> Result<f64, ScenarioError> {
    let Seat {
        chart,
        object: o,
        target,
        finger: name,
        tolerance,
    } = *seat;
    // The foot point of a tip up to a few centimetres off the surface: `∂c/∂ξᵀ (c − p)`
    // has round-off of order 1e-14 m² there, so its tolerance is looser than the default's
    // for a tip on the surface.
    let loose = ClosureParams {
        surface_tolerance: 1.0,
        stationarity_tolerance: 1e-12,
        ..ClosureParams::default()
    };
    // The seat: the chart point nearest to the planned contact (palm frame).
    let seat_point = match target {
        Some(c) => {
            let at =
                Isometry3::from_parts(grasp_core::Translation3::from((o * c).coords), o.rotation);
            let (eta, _) = contact_closure(chart, o, &at, None, &loose)?;
            Some(o * GaussFrame::new(chart, &eta.xi)?.point)
        }
        None => None,
    };
    let mut first = None;
    let mut residual = f64::INFINITY;
    // Onto the planned touching point; when a joint on its limit stops the tip within
    // a millimetre of it, onto the surface there instead.
    let phases: &[Option<Point3>] = match seat_point {
        Some(c) => &[Some(c), None],
        None => &[None],
    };
    for (phase, target) in phases.iter().enumerate() {
        if phase > 0 && (residual <= 1e-9 || residual > 1e-3) {
            break;
        }
        for _ in 0..SEAT_ITERATIONS {
            hand.fingertip_kinematics(q, kin)?;
            let tip = kin.tip_pose(g.hand_index);
            let (gap, closure) = match target {
                Some(c) => (c - Point3::from(tip.translation.vector), None),
                None => (
                    Vector3::zeros(),
                    Some(contact_closure(chart, o, &tip, None, &loose)?),
                ),
            };
            if first.is_none() {
                let d = match &closure {
                    Some((_, info)) => info.distance,
                    None => gap.norm(),
                };
                first = Some(d);
                if d > tolerance {
                    return Err(ScenarioError::Finger {
                        finger: name.to_string(),
                        reason: format!(
                            "its tip is {:.2} mm from the surface at its contact (seat \
                         tolerance {:.2} mm): the grasp does not touch this surface",
                            d * 1e3,
                            tolerance * 1e3
                        ),
                    });
                }
            }
            let j = kin.jacobian(g.hand_index);
            let dq: Vec<f64> = if let Some((eta, info)) = closure {
                // Onto the surface: minimum norm on the signed distance.
                let f = info.signed_distance;
                residual = f.abs();
                if residual <= 1e-10 {
                    break;
                }
                let normal: Vector3 = o.rotation * GaussFrame::new(chart, &eta.xi)?.normal();
                distance_step(j, &normal, f, &g.dofs, q, hand)
            } else {
                // Onto the seat point: damped least squares on the tip's position.
                residual = gap.norm();
                if residual <= 1e-11 {
                    break;
                }
                position_step(j, &gap, &g.dofs, q, hand)
            };
            let big = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if big < 1e-15 {
                break;
            }
            let scale = if big > 0.05 { 0.05 / big } else { 1.0 };
            for (c, &d) in g.dofs.iter().enumerate() {
                let l = hand.dof_joint(d).limits;
                q[d] = (q[d] + scale * dq[c]).clamp(l.lower, l.upper);
            }
        }
    }
    if residual > 1e-9 {
        return Err(ScenarioError::Finger {
            finger: name.to_string(),
            reason: format!(
                "its tip cannot be seated on the surface at its contact (still {:.3e} m \
                 off after the Newton steps; a joint at its limit?)",
                residual
            ),
        });
    }
    Ok(first.unwrap_or(0.0))
}

/// Whether joint `d` sits on a bound that a change `step` would pass.
fn held_at_bound(hand: &Hand, d: usize, q: &[f64], step: f64) -> bool {
    let l = hand.dof_joint(d).limits;
    (q[d] <= l.lower && step < 0.0) || (q[d] >= l.upper && step > 0.0)
}

/// Minimum-norm joint change that zeroes the signed distance `f` along `normal` (palm frame)
/// to first order; a joint on a bound the change would pass is held and the rest re-solved.
fn distance_step(
    j: &nalgebra::Matrix6xX<f64>,
    normal: &Vector3,
    f: f64,
    dofs: &[usize],
    q: &[f64],
    hand: &Hand,
) -> Vec<f64> {
    let mut row: Vec<f64> = (0..dofs.len())
        .map(|c| (0..3).map(|r| normal[r] * j[(r, c)]).sum())
        .collect();
    for pass in 0..2 {
        let nn: f64 = row.iter().map(|v| v * v).sum();
        if nn < 1e-24 {
            return vec![0.0; dofs.len()];
        }
        let dq: Vec<f64> = row.iter().map(|v| -v * f / nn).collect();
        let mut held = false;
        for (c, &d) in dofs.iter().enumerate() {
            if row[c] != 0.0 && held_at_bound(hand, d, q, dq[c]) {
                row[c] = 0.0;
                held = true;
            }
        }
        if !held || pass == 1 {
            return row.iter().map(|v| -v * f / nn.max(1e-24)).collect();
        }
    }
    vec![0.0; dofs.len()]
}

/// Damped least-squares joint change moving the tip by `gap` (palm frame, m); a joint on a
/// bound the change would pass is held and the rest re-solved.
fn position_step(
    j: &nalgebra::Matrix6xX<f64>,
    gap: &Vector3,
    dofs: &[usize],
    q: &[f64],
    hand: &Hand,
) -> Vec<f64> {
    let n = dofs.len();
    let mut free = vec![true; n];
    let mut dq = vec![0.0; n];
    for _ in 0..=n {
        let mut jp = nalgebra::DMatrix::<f64>::zeros(3, n);
        for c in (0..n).filter(|&c| free[c]) {
            for r in 0..3 {
                jp[(r, c)] = j[(r, c)];
            }
        }
        let a = &jp * jp.transpose() + nalgebra::DMatrix::<f64>::identity(3, 3) * 1e-8;
        let Some(ch) = a.cholesky() else {
            return vec![0.0; n];
        };
        let y = ch.solve(&nalgebra::DVector::from_column_slice(gap.as_slice()));
        let step = jp.transpose() * y;
        let mut held = false;
        for (c, &d) in dofs.iter().enumerate() {
            dq[c] = step[c];
            if free[c] && held_at_bound(hand, d, q, step[c]) {
                free[c] = false;
                held = true;
            }
        }
        if !held {
            break;
        }
    }
    dq
}
