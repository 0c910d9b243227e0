//! Whether, and how comfortably, the hand reaches a candidate target: the kinematic barriers
//! of the force field (thesis Sec. 3.4.2, f_b = f_j + f_s + f_c) computed with hand-model.
//!
//! For a candidate surface point `p` with outward normal `n` the fingertip must float at
//! `p + δ_f n` (Sec. 3.4). With the palm fixed at `T_world_palm`, the finger's IK is solved
//! for that point from the finger's current joints, and again for the end of the final
//! approach (the tip centre one tip radius off the surface, `p + r n`); the point is
//! **reachable** when both residuals are within tolerance. At the IK solution:
//! - joint limits: `d_j` = the finger's smallest normalised distance to a joint limit
//!   (hand-model, 1 at mid-range, 0 at a limit);
//! - singularities: `d_s` = the smallest singular value of the fingertip's 3 × n position
//!   Jacobian (m/rad);
//! - collisions: `d_c` = the smallest clearance (m) of the fingertip sphere to the other
//!   used fingertips at their current joints, to the palm's collision shapes (parry; only
//!   computed when the tip is within [`HandReachParams::collision_check_radius`] of the palm
//!   plane) and, when a ground plane is set, to the ground. The barrier watches the
//!   fingertips, the parts that planning moves: neighbouring fingers of a hand sit side by
//!   side a few millimetres apart, so link-level distances would keep the barrier always
//!   on.
//! - **link contacts** are hard exclusions instead: a candidate whose finger, at either end
//!   of its final approach (floating or touching), has a link on the palm or on a link of
//!   any other finger — used, or idle and parked open
//!   ([`Hand::grasp_start_configuration`]) — is a collision: the floating end is checked
//!   against the other fingers at their current (floating) joints, the touching end against
//!   them at the touching ends of their committed targets (the trajectory's last sample)
//!   (`d_c = 0`), whatever the tips' clearance. Adjacent links and links touching at rest
//!   ([`Hand::rest_contact_pairs`]) are skipped, as in hand-model's queries; swept-sphere
//!   bounds screen the pairs before parry. The trajectories of Sec. 3.5 check the same
//!   pairs at every sample.
//!
//! Each distance feeds grasp-quality's hyperbolic barrier `g (1/d − 1/d₀)` for `d < d₀` (zero beyond
//! `d₀`, growing as `d → 0`), saturated at [`HandReachParams::unreachable_magnitude`];
//! unreachable points get that magnitude for every term so the field pushes away from them,
//! and the planner never moves a finger there. A collision (`d_c ≤ 0`) is reported as an
//! infinite collision magnitude: the global search and the local planner's final
//! verification, palm following and sub-grid acceptance exclude such points; the local
//! planner's moves within a snapshot see the saturated value, like the force field.
//!
//! **Memo.** Everything but the finger–finger clearance depends only on the target, the
//! (fixed) palm and where the finger's IK starts (its joints at the first evaluation), so
//! [`HandReach`] memoises it per (finger, point, normal) for its palm:
//! [`HandReach::set_configuration`] forgets every entry, [`HandReach::commit`] none. A
//! memoised candidate is an evaluation of the same target from the same palm; a fresh one
//! from the finger's new joints may end on another IK solution of the same tip position
//! where the finger has more joints than the position's 3 coordinates (on the DEXMART-like
//! hand: joints within 6.2 mrad, barriers within 4e-6, `tests/planner/reach.rs`), and near
//! the edge of the reach the two starts can even disagree on whether a point is reached (the
//! IK's give-up rule depends on its start) or touches another finger (the links sit
//! elsewhere). Either is a valid evaluation; the planner stays deterministic. The planner
//! re-evaluates every contour after each move, so only the points new to a contour cost IK.
//! (Until 2026-12-13 a commit forgot the moved finger's entries, so its whole contour was
//! solved again after every move: the same grasps on Table 3.1, two of the 36 step-size
//! cells moved by ≤ 0.14, and free-running plans about 2 ms, 8–10 %, faster in same-path
//! runs, 25 alternated runs each.) The finger–finger term is recomputed from the other fingertips'
//! current positions; a candidate's link-contact result against each other finger is kept
//! until that finger's joints are committed again, so after a move only the moved finger is
//! tested anew. On a hand where a finger's joints drive another used finger's (a
//! mimic across fingers, e.g. a shared spread joint) nothing is memoised and the other
//! fingertips are taken at the candidate's configuration.

use std::collections::HashMap;

use grasp_core::{Isometry3, Matrix3, Point3, Unit, Vector3};
use grasp_quality::hyperbolic_barrier;
use hand_model::parry_bridge::{parry, to_parry_pose};
use hand_model::{FingertipKinematics, Hand, IkGiveUp, IkParams, IkWorkspace, SweptSphereBound};

use crate::error::PlannerError;

/// Parameters of [`HandReach`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandReachParams {
    /// Stand-off δ_f of the floating fingertip above the surface (m, thesis: 0.02).
    pub delta_f: f64,
    /// IK residual (m) under which a target counts as reached (default 1e-4).
    pub reach_tolerance: f64,
    /// Joint-limit barrier activation d₀ (normalised distance, default 0.05).
    pub joint_limit_activation: f64,
    /// Joint-limit barrier gain (N, default 1e-4).
    pub joint_limit_gain: f64,
    /// Singularity barrier activation d₀ (smallest position singular value, m/rad; default 0.01).
    pub singularity_activation: f64,
    /// Singularity barrier gain (N·m/rad, default 1e-5).
    pub singularity_gain: f64,
    /// Collision barrier activation d₀ (m, default 0.01).
    pub collision_activation: f64,
    /// Collision barrier gain (N·m, default 1e-5).
    pub collision_gain: f64,
    /// Link distances are computed only when a tip is within this distance of another tip or
    /// of the palm plane (m, default 0.05).
    pub collision_check_radius: f64,
    /// Height of a ground plane z = h in `world` (m), e.g. the table; `None` = no ground.
    pub ground_height: Option<f64>,
    /// Barrier magnitude given to unreachable points, and the cap of every barrier term
    /// (N, default 0.005: the hyperbola saturates there instead of blowing up the field; the
    /// force field sums the barrier over a contour of about 12 points, so a wall of
    /// unreachable points pushes with up to ~0.1 N, the equilateral term of a few degrees of
    /// error — the planner never moves onto unreachable points anyway).
    pub unreachable_magnitude: f64,
    /// Fingertip IK parameters (default: 60 iterations, tolerance 1e-7 m, giving up on a
    /// target out of reach after 5 accepted steps in a row that each gain less than 1 % while
    /// the residual is above 1 mm — ten times [`reach_tolerance`](Self::reach_tolerance)).
    pub ik: IkParams,
}

impl Default for HandReachParams {
    fn default() -> Self {
        Self {
            delta_f: 0.02,
            reach_tolerance: 1e-4,
            joint_limit_activation: 0.05,
            joint_limit_gain: 1e-4,
            singularity_activation: 0.01,
            singularity_gain: 1e-5,
            collision_activation: 0.01,
            collision_gain: 1e-5,
            collision_check_radius: 0.05,
            ground_height: None,
            unreachable_magnitude: 0.005,
            ik: IkParams {
                max_iterations: 60,
                // Out-of-reach candidates (about half of a contour near the reach's edge)
                // stop after 5 stalled steps instead of creeping for ~30.
                give_up: Some(IkGiveUp {
                    residual: 1e-3,
                    min_improvement: 0.01,
                    stalled_steps: 5,
                }),
                ..IkParams::default()
            },
        }
    }
}

impl HandReachParams {
    /// Checks every field (finite, positive where it must be).
    pub fn validate(&self) -> Result<(), PlannerError> {
        for (name, value) in [
            ("delta_f", self.delta_f),
            ("reach_tolerance", self.reach_tolerance),
            ("joint_limit_activation", self.joint_limit_activation),
            ("singularity_activation", self.singularity_activation),
            ("collision_activation", self.collision_activation),
            ("collision_check_radius", self.collision_check_radius),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        for (name, value) in [
            ("joint_limit_gain", self.joint_limit_gain),
            ("singularity_gain", self.singularity_gain),
            ("collision_gain", self.collision_gain),
            ("unreachable_magnitude", self.unreachable_magnitude),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        if let Some(h) = self.ground_height
            && !h.is_finite()
        {
            return Err(PlannerError::InvalidParameter {
                name: "ground_height",
                value: h,
                expected: "finite",
            });
        }
        Ok(())
    }
}

/// One candidate target evaluated by [`HandReach::evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachCandidate {
    /// Whether the floating point `p + δ_f n` is reached within tolerance.
    pub reachable: bool,
    /// IK residual (m).
    pub residual: f64,
    /// Joint-limit barrier magnitude f_j (N).
    pub joint_limit: f64,
    /// Singularity barrier magnitude f_s (N).
    pub singularity: f64,
    /// Collision barrier magnitude f_c (N).
    pub collision: f64,
    /// The finger's joint values at the solution (chain order).
    pub finger_q: Vec<f64>,
    /// The finger's joint values at the end of its final approach, touching (chain order;
    /// the floating ones when unreachable).
    pub touching_q: Vec<f64>,
}

impl ReachCandidate {
    /// f_j + f_s + f_c (N).
    pub fn total(&self) -> f64 {
        self.joint_limit + self.singularity + self.collision
    }
}

/// The hand with its palm fixed, the fingers in use and their current joints: evaluates
/// candidate targets (module doc). Holds its own IK and kinematics workspaces.
#[derive(Debug, Clone)]
pub struct HandReach<'h> {
    hand: &'h Hand,
    fingers: Vec<usize>,
    palm_pose: Isometry3,
    palm_inv: Isometry3,
    q: Vec<f64>,
    /// The workspace of sequential evaluations (taken out while one runs).
    scratch: Option<ReachScratch>,
    params: HandReachParams,
    kin: FingertipKinematics,
    palm_shapes: Vec<(parry::math::Pose, parry::shape::SharedShape)>,
    /// Palm-frame tip centres of the used fingers at `q` (for finger–finger clearances).
    tips: Vec<Vector3>,
    /// Palm-frame poses of every link at `q` (for link contacts between fingers).
    link_poses: Vec<Isometry3>,
    /// Per link, its shapes' swept-sphere bounds placed at `link_poses`.
    placed_bounds: Vec<Vec<SweptSphereBound>>,
    /// The configuration with every committed finger at the touching end of its final
    /// approach (the other joints as in `q`), and its link poses and placed bounds: what a
    /// candidate's touching end is checked against.
    touching: Vec<f64>,
    touching_link_poses: Vec<Isometry3>,
    touching_bounds: Vec<Vec<SweptSphereBound>>,
    /// What does not depend on the other fingers, per evaluated (finger, point, normal).
    memo: HashMap<MemoKey, FingerReach>,
    /// Per hand finger, how many times its joints were committed: a memoised link-contact
    /// result against that finger holds while its version is unchanged.
    versions: Vec<u64>,
    /// Whether moving one used finger's joints moves another used fingertip (no memo then).
    coupled: bool,
}

/// A memo key: the planner finger index and the exact bits of the point and normal.
type MemoKey = (usize, [u64; 6]);

/// The memo key of planner finger `k`'s evaluation of `point` with `normal`.
fn memo_key(k: usize, point: &Point3, normal: &Unit<Vector3>) -> MemoKey {
    (
        k,
        [
            point.x.to_bits(),
            point.y.to_bits(),
            point.z.to_bits(),
            normal.x.to_bits(),
            normal.y.to_bits(),
            normal.z.to_bits(),
        ],
    )
}

/// The workspace of one finger-reach computation: the IK's configurations (floating and
/// touching end), its workspace, and the kinematics at the floating end.
#[derive(Debug, Clone)]
struct ReachScratch {
    q: Vec<f64>,
    contact_q: Vec<f64>,
    ik_ws: IkWorkspace,
    kin: FingertipKinematics,
}

impl ReachScratch {
    fn new(hand: &Hand, q: &[f64]) -> Self {
        Self {
            q: q.to_vec(),
            contact_q: q.to_vec(),
            ik_ws: IkWorkspace::new(hand),
            kin: FingertipKinematics::new(hand),
        }
    }
}

/// The part of an evaluation that depends only on the finger, the target and the palm.
#[derive(Debug, Clone)]
struct FingerReach {
    reachable: bool,
    residual: f64,
    joint_limit: f64,
    singularity: f64,
    /// Palm-frame tip centre at the solution.
    tip: Vector3,
    /// Clearance to the palm's shapes and the ground (m; infinite when not checked); 0 when
    /// a link of the finger touches the palm.
    static_clearance: f64,
    finger_q: Vec<f64>,
    /// The finger's joints at the touching end (chain order).
    touching_q: Vec<f64>,
    /// The finger's links at the two ends of its final approach, floating and touching
    /// (empty when unreachable).
    ends: Vec<ApproachEnd>,
    /// Per hand finger `g`: `(version of g, whether a link touches g at either end)`, as
    /// last computed (`u64::MAX`: never).
    touches: Vec<(u64, bool)>,
}

/// A finger's links at one end of its final approach.
#[derive(Debug, Clone)]
struct ApproachEnd {
    /// Palm-frame poses of every link.
    link_poses: Vec<Isometry3>,
    /// The finger's shapes: (link, shape index, placed swept-sphere bound).
    finger_bounds: Vec<(usize, usize, SweptSphereBound)>,
}

impl<'h> HandReach<'h> {
    /// The hand with palm pose `T_world_palm`, fingers `fingers` (hand finger indices, in the
    /// planner's polygon order) and full configuration `q`.
    pub fn new(
        hand: &'h Hand,
        fingers: &[usize],
        palm_pose: Isometry3,
        q: Vec<f64>,
        params: HandReachParams,
    ) -> Result<Self, PlannerError> {
        params.validate()?;
        hand.check_configuration(&q)?;
        for &f in fingers {
            hand.finger(f)?;
        }
        let poses = hand.link_poses(&q)?;
        let palm_shapes = (0..hand.links().len())
            .filter(|l| !hand.fingers().iter().any(|f| f.links.contains(l)))
            .flat_map(|l| {
                let pose = poses[l];
                hand.links()[l]
                    .collision
                    .iter()
                    .map(move |s| (to_parry_pose(&(pose * s.origin)), s.shape.clone()))
            })
            .collect();
        let mut kin = FingertipKinematics::new(hand);
        hand.fingertip_kinematics(&q, &mut kin)?;
        let tips: Vec<Vector3> = fingers
            .iter()
            .map(|&f| kin.tip_position(f).coords)
            .collect();
        // Cross-finger coupling: nudge each used finger's joints and see whether another used
        // fingertip moves.
        let mut coupled = false;
        let mut nudged_kin = FingertipKinematics::new(hand);
        for &f in fingers {
            let mut qq = q.clone();
            for &j in &hand.finger(f)?.joints {
                if let Some(d) = hand.joints()[j].dof {
                    let l = hand.joints()[j].limits;
                    qq[d] = if qq[d] + 1e-3 <= l.upper {
                        qq[d] + 1e-3
                    } else {
                        qq[d] - 1e-3
                    };
                }
            }
            hand.apply_mimic(&mut qq);
            hand.fingertip_kinematics(&qq, &mut nudged_kin)?;
            coupled |= fingers
                .iter()
                .zip(&tips)
                .any(|(&g, t)| g != f && (nudged_kin.tip_position(g).coords - t).norm() > 1e-12);
        }
        Ok(Self {
            palm_shapes,
            tips,
            placed_bounds: hand.placed_bounds(&poses),
            touching_bounds: hand.placed_bounds(&poses),
            touching_link_poses: poses.clone(),
            touching: q.clone(),
            link_poses: poses,
            memo: HashMap::new(),
            versions: vec![0; hand.fingers().len()],
            coupled,
            hand,
            fingers: fingers.to_vec(),
            palm_pose,
            palm_inv: palm_pose.inverse(),
            scratch: Some(ReachScratch::new(hand, &q)),
            q,
            params,
            kin,
        })
    }

    /// `T_world_palm`.
    pub fn palm_pose(&self) -> &Isometry3 {
        &self.palm_pose
    }

    /// The current full configuration.
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    /// The parameters.
    pub fn params(&self) -> &HandReachParams {
        &self.params
    }

    /// The hand.
    pub fn hand(&self) -> &'h Hand {
        self.hand
    }

    /// Evaluates surface point `point` (world) with outward `normal` as the target of the
    /// planner's finger `k` (an index into the fingers given to [`new`](Self::new)).
    pub fn evaluate(
        &mut self,
        k: usize,
        point: &Point3,
        normal: &Unit<Vector3>,
    ) -> Result<ReachCandidate, PlannerError> {
        let f = *self.fingers.get(k).ok_or(PlannerError::FingerCount {
            requested: k + 1,
            available: self.fingers.len(),
        })?;
        let key = memo_key(k, point, normal);
        // Taken out of the memo and put back, not cloned (it holds the link poses of both
        // approach ends and its link-contact results, which this evaluation may update).
        let memoised = if self.coupled {
            None
        } else {
            self.memo.remove(&key)
        };
        let mut reach = match memoised {
            Some(r) => r,
            None => {
                let mut ws = match self.scratch.take() {
                    Some(ws) => ws,
                    None => ReachScratch::new(self.hand, &self.q),
                };
                let r = self.finger_reach(&mut ws, f, point, normal);
                self.scratch = Some(ws);
                r?
            }
        };
        if self.coupled {
            // The other fingertips at the candidate's configuration (the scratch's
            // kinematics hold it).
            let kin = self.scratch.as_ref().map(|ws| &ws.kin);
            return Ok(self.candidate(k, f, &mut reach, kin));
        }
        let candidate = self.candidate(k, f, &mut reach, None);
        self.memo.insert(key, reach);
        Ok(candidate)
    }

    /// Whether planner finger `k` reaches surface point `point` (world, outward `normal`)
    /// from this palm **by itself**: both ends of its final approach (floating and touching)
    /// within the IK tolerance, no link of the finger on the palm or below the ground plane
    /// (when set), the tip clear of both — every check of [`evaluate`](Self::evaluate) but
    /// those against the other fingers, which depend on where they are. Memoised with
    /// `evaluate` (the same IK solution is used by both).
    pub fn reaches_alone(
        &mut self,
        k: usize,
        point: &Point3,
        normal: &Unit<Vector3>,
    ) -> Result<bool, PlannerError> {
        let f = *self.fingers.get(k).ok_or(PlannerError::FingerCount {
            requested: k + 1,
            available: self.fingers.len(),
        })?;
        let key = memo_key(k, point, normal);
        if !self.coupled
            && let Some(r) = self.memo.get(&key)
        {
            return Ok(r.reachable && r.static_clearance > 0.0);
        }
        let mut ws = match self.scratch.take() {
            Some(ws) => ws,
            None => ReachScratch::new(self.hand, &self.q),
        };
        let r = self.finger_reach(&mut ws, f, point, normal);
        self.scratch = Some(ws);
        let r = r?;
        let alone = r.reachable && r.static_clearance > 0.0;
        if !self.coupled {
            self.memo.insert(key, r);
        }
        Ok(alone)
    }

    /// The evaluation of planner finger `k` (hand finger `f`) from its memoised part `reach`
    /// and the other fingers' current joints (on a coupled hand, their tips from `coupled`:
    /// the kinematics at the candidate's configuration).
    fn candidate(
        &self,
        k: usize,
        f: usize,
        reach: &mut FingerReach,
        coupled: Option<&FingertipKinematics>,
    ) -> ReachCandidate {
        let p = self.params;
        if !reach.reachable {
            let m = p.unreachable_magnitude;
            return ReachCandidate {
                reachable: false,
                residual: reach.residual,
                joint_limit: m,
                singularity: m,
                collision: m,
                finger_q: reach.finger_q.clone(),
                touching_q: reach.touching_q.clone(),
            };
        }
        // The clearance to the other used fingertips, at their current joints (on a coupled
        // hand, at the candidate's configuration: `self.kin` holds it).
        let r = self.tip_radius(f);
        let mut d_c = reach.static_clearance;
        for (kk, &g) in self.fingers.iter().enumerate() {
            if kk != k {
                let other = match coupled {
                    Some(kin) => kin.tip_position(g).coords,
                    None => self.tips[kk],
                };
                d_c = d_c.min((other - reach.tip).norm() - r - self.tip_radius(g));
            }
        }
        if d_c > 0.0 && self.links_touch_other_fingers(k, reach) {
            d_c = 0.0;
        }
        // Saturated at the cap; a collision (d_c <= 0) stays infinite so the global planner
        // rejects it.
        let cap = p.unreachable_magnitude;
        let collision = hyperbolic_barrier(d_c, p.collision_activation, p.collision_gain);
        ReachCandidate {
            reachable: true,
            residual: reach.residual,
            joint_limit: reach.joint_limit,
            singularity: reach.singularity,
            collision: if collision.is_finite() {
                collision.min(cap)
            } else {
                collision
            },
            finger_q: reach.finger_q.clone(),
            touching_q: reach.touching_q.clone(),
        }
    }

    /// The IK, joint-limit, singularity and static-clearance part of [`evaluate`]
    /// (Self::evaluate) for hand finger `f`: it depends on the finger, the target and the
    /// palm only (and on the IK's start, the finger's joints at the first evaluation), so it
    /// is memoised for the palm (module doc).
    fn finger_reach(
        &self,
        ws: &mut ReachScratch,
        f: usize,
        point: &Point3,
        normal: &Unit<Vector3>,
    ) -> Result<FingerReach, PlannerError> {
        let floating = point + normal.into_inner() * self.params.delta_f;
        let local = self.palm_inv * floating;
        ws.q.copy_from_slice(&self.q);
        let info = self.hand.solve_fingertip_position(
            f,
            &local,
            &mut ws.q,
            &self.params.ik,
            &mut ws.ik_ws,
        )?;
        // The final approach (Sec. 3.5) brings the tip down to the contact, its centre one
        // tip radius off the surface: that point must be reachable too.
        let mut contact_residual = 0.0;
        if info.residual <= self.params.reach_tolerance {
            let contact = self.palm_inv * (point + normal.into_inner() * self.tip_radius(f));
            ws.contact_q.copy_from_slice(&ws.q);
            contact_residual = self
                .hand
                .solve_fingertip_position(
                    f,
                    &contact,
                    &mut ws.contact_q,
                    &self.params.ik,
                    &mut ws.ik_ws,
                )?
                .residual;
        }
        let residual = info.residual.max(contact_residual);
        let finger = self.hand.finger(f)?;
        let finger_q: Vec<f64> = finger
            .joints
            .iter()
            .map(|&j| ws.q[self.hand.joints()[j].dof.unwrap_or(0)])
            .collect();
        let p = self.params;
        if residual > p.reach_tolerance {
            return Ok(FingerReach {
                reachable: false,
                residual,
                joint_limit: p.unreachable_magnitude,
                singularity: p.unreachable_magnitude,
                tip: local.coords,
                static_clearance: f64::INFINITY,
                touching_q: finger_q.clone(),
                finger_q,
                ends: Vec::new(),
                touches: Vec::new(),
            });
        }
        let touching_q: Vec<f64> = finger
            .joints
            .iter()
            .map(|&j| ws.contact_q[self.hand.joints()[j].dof.unwrap_or(0)])
            .collect();
        let d_j = self.hand.finger_limit_distance(f, &ws.q)?;
        self.hand.fingertip_kinematics(&ws.q, &mut ws.kin)?;
        let jac = ws.kin.jacobian(f);
        let jp = jac.fixed_rows::<3>(0);
        let jjt: Matrix3 = jp * jp.transpose();
        let d_s = jjt.symmetric_eigenvalues().min().max(0.0).sqrt();
        let tip = ws.kin.tip_position(f);
        let cap = p.unreachable_magnitude;
        // A link of the finger on the palm (adjacent and rest-touching pairs skipped), at
        // either end of the final approach, is a collision whatever the tip's clearance.
        // So is a link of the finger below the ground plane, when one is set (its
        // swept-sphere bound's lowest point, conservative by the bound's slack).
        let mut ends = Vec::with_capacity(2);
        let mut on_palm = false;
        let up = self.palm_inv.rotation * Vector3::z();
        for q in [&ws.q, &ws.contact_q] {
            let link_poses = self.hand.link_poses(q)?;
            on_palm |= self
                .hand
                .finger_palm_distance_below(&link_poses, f, 0.0)?
                .is_some();
            let finger_bounds: Vec<(usize, usize, SweptSphereBound)> = self
                .hand
                .finger(f)?
                .links
                .iter()
                .flat_map(|&l| {
                    let pose = link_poses[l];
                    self.hand
                        .shape_bounds(l)
                        .iter()
                        .enumerate()
                        .map(move |(i, b)| (l, i, b.placed(&pose)))
                })
                .collect();
            if let Some(h) = p.ground_height {
                on_palm |= finger_bounds.iter().any(|(_, _, b)| {
                    let (low, r) = b.lowest_along(&up);
                    low.coords.dot(&up) - r + self.palm_pose.translation.vector.z < h
                });
            }
            ends.push(ApproachEnd {
                link_poses,
                finger_bounds,
            });
        }
        Ok(FingerReach {
            reachable: true,
            residual,
            joint_limit: hyperbolic_barrier(d_j, p.joint_limit_activation, p.joint_limit_gain)
                .min(cap),
            singularity: hyperbolic_barrier(d_s, p.singularity_activation, p.singularity_gain)
                .min(cap),
            tip: tip.coords,
            static_clearance: if on_palm {
                0.0
            } else {
                self.static_clearance(f, &tip)
            },
            finger_q,
            touching_q,
            ends,
            touches: vec![(u64::MAX, false); self.hand.fingers().len()],
        })
    }

    /// Whether a link of the planner's finger `k`, at either end of the candidate's final
    /// approach (floating or touching), touches a link of another finger of the hand — used
    /// or idle — at its current joints (on a coupled hand, at the candidate's configuration).
    /// Links two fingers share and the pairs [`Hand::skipped_pair`] skips are not tested;
    /// swept-sphere bounds ([`SweptSphereBound`]) screen the pairs before parry's distance
    /// query. The result against each other finger is kept in `reach` until that finger's
    /// joints are committed again (after a move only the moved finger is tested anew).
    fn links_touch_other_fingers(&self, k: usize, reach: &mut FingerReach) -> bool {
        let f = self.fingers[k];
        for g in 0..self.hand.fingers().len() {
            if g == f {
                continue;
            }
            let version = self.versions[g];
            let touches = match reach.touches.get(g) {
                Some(&(v, t)) if v == version && !self.coupled => t,
                _ => {
                    // The floating end against finger g floating, the touching end against it
                    // touching (the trajectory's last sample).
                    let others = [
                        (&self.link_poses, &self.placed_bounds),
                        (&self.touching_link_poses, &self.touching_bounds),
                    ];
                    let t = reach
                        .ends
                        .iter()
                        .zip(others)
                        .any(|(end, other)| self.end_touches_finger(k, g, end, other));
                    if let Some(slot) = reach.touches.get_mut(g) {
                        *slot = (version, t);
                    }
                    t
                }
            };
            if touches {
                return true;
            }
        }
        false
    }

    /// The same pair rules as hand-model's `finger_finger_distance_below`, but across two
    /// configurations: the candidate's own links (placed once and memoised) against the
    /// other fingers' current placements. hand-model's queries take one configuration; a
    /// combined one per evaluation would re-place every link of the hand on the planner's
    /// hot path (measured: ~3 ms more planning on the default grasp).
    fn end_touches_finger(
        &self,
        k: usize,
        g: usize,
        end: &ApproachEnd,
        others: (&Vec<Isometry3>, &Vec<Vec<SweptSphereBound>>),
    ) -> bool {
        let fingers = self.hand.fingers();
        let f = &fingers[self.fingers[k]];
        let links = self.hand.links();
        // On a coupled hand the other fingers move with the candidate: place them there.
        let coupled_bounds;
        let (other_poses, other_bounds) = if self.coupled {
            coupled_bounds = self.hand.placed_bounds(&end.link_poses);
            (&end.link_poses, &coupled_bounds)
        } else {
            others
        };
        let other = &fingers[g];
        for &(la, ia, ba) in &end.finger_bounds {
            if other.links.contains(&la) {
                continue;
            }
            for &lb in other.links.iter().filter(|l| !f.links.contains(l)) {
                if self.hand.skipped_pair(la, lb) {
                    continue;
                }
                for (ib, bb) in other_bounds[lb].iter().enumerate() {
                    if ba.lower_bound_to(bb) > SweptSphereBound::SLACK {
                        continue;
                    }
                    let (sa, sb) = (&links[la].collision[ia], &links[lb].collision[ib]);
                    if parry::query::distance(
                        &to_parry_pose(&(end.link_poses[la] * sa.origin)),
                        sa.shape.as_ref(),
                        &to_parry_pose(&(other_poses[lb] * sb.origin)),
                        sb.shape.as_ref(),
                    )
                    .is_ok_and(|d| d.distance <= 0.0)
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Smallest clearance of finger `f`'s tip sphere (centre `tip`, palm frame) to the ground
    /// (when set) and to the palm's collision shapes (when near the palm plane).
    fn static_clearance(&self, f: usize, tip: &Point3) -> f64 {
        let p = self.params;
        let r = self.tip_radius(f);
        let mut d = f64::INFINITY;
        if let Some(h) = p.ground_height {
            d = d.min((self.palm_pose * tip).z - h - r);
        }
        if tip.z.abs() < p.collision_check_radius {
            let ball = parry::shape::Ball::new(r.max(1e-6));
            let ball_pose = to_parry_pose(&Isometry3::translation(tip.x, tip.y, tip.z));
            for (pose, shape) in &self.palm_shapes {
                if let Ok(x) = parry::query::distance(&ball_pose, &ball, pose, shape.as_ref()) {
                    d = d.min(x.distance);
                }
            }
        }
        d
    }

    /// Recomputes the used fingertips' positions and the link poses at `self.q`.
    fn refresh_tips(&mut self) -> Result<(), PlannerError> {
        self.link_poses = self.hand.link_poses(&self.q)?;
        self.placed_bounds = self.hand.placed_bounds(&self.link_poses);
        self.touching_link_poses = self.hand.link_poses(&self.touching)?;
        self.touching_bounds = self.hand.placed_bounds(&self.touching_link_poses);
        self.hand.fingertip_kinematics(&self.q, &mut self.kin)?;
        for (t, &f) in self.tips.iter_mut().zip(&self.fingers) {
            *t = self.kin.tip_position(f).coords;
        }
        Ok(())
    }

    fn tip_radius(&self, f: usize) -> f64 {
        tip_radius(self.hand, f)
    }

    /// Replaces the current full configuration (e.g. to restore an earlier state).
    pub fn set_configuration(&mut self, q: &[f64]) -> Result<(), PlannerError> {
        self.hand.check_configuration(q)?;
        self.q.copy_from_slice(q);
        // The touching ends of this state are not known: taken as the floating ones until
        // the fingers are committed again.
        self.touching.copy_from_slice(q);
        self.memo.clear();
        self.refresh_tips()
    }

    /// Makes `candidate` (from [`evaluate`](Self::evaluate) for finger `k`) the finger's
    /// current joints. The memo stays (module doc); the other fingers' link-contact results
    /// against this finger are tested anew.
    pub fn commit(&mut self, k: usize, candidate: &ReachCandidate) -> Result<(), PlannerError> {
        let f = *self.fingers.get(k).ok_or(PlannerError::FingerCount {
            requested: k + 1,
            available: self.fingers.len(),
        })?;
        let finger = self.hand.finger(f)?;
        let (old_q, old_touching) = (self.q.clone(), self.touching.clone());
        for ((&j, v), t) in finger
            .joints
            .iter()
            .zip(&candidate.finger_q)
            .zip(&candidate.touching_q)
        {
            if let Some(dof) = self.hand.joints()[j].dof {
                self.q[dof] = *v;
                self.touching[dof] = *t;
            }
        }
        self.hand.apply_mimic(&mut self.q);
        self.hand.apply_mimic(&mut self.touching);
        // Every finger whose joints changed (the committed one, and any a mimic joint moves
        // with it) invalidates the link-contact results against it.
        for (g, version) in self.versions.iter_mut().enumerate() {
            let moved = self.hand.fingers()[g].joints.iter().any(|&j| {
                self.hand.joints()[j]
                    .dof
                    .is_some_and(|d| self.q[d] != old_q[d] || self.touching[d] != old_touching[d])
            });
            if moved || g == f {
                *version += 1;
            }
        }
        self.refresh_tips()
    }
}

/// The radius (m) of finger `f`'s fingertip sphere (its tip link's ball collision shape; 0
/// when it has none or `f` is out of range).
pub fn tip_radius(hand: &Hand, f: usize) -> f64 {
    let Ok(finger) = hand.finger(f) else {
        return 0.0;
    };
    hand.links()[finger.tip_link]
        .collision
        .iter()
        .filter_map(|s| s.shape.as_ball().map(|b| b.radius))
        .fold(0.0, f64::max)
}

/// The point where finger `f`'s tip centre sits when it touches `point` (outward `normal`):
/// one tip radius off the surface — the end of the final approach (Sec. 3.5), where the palm
/// is placed.
pub fn touching_point(hand: &Hand, f: usize, point: &Point3, normal: &Unit<Vector3>) -> Point3 {
    point + normal.into_inner() * tip_radius(hand, f)
}
