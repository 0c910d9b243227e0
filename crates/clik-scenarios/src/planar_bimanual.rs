//! Scenario 1 — the thesis' case study (Sec. 4.5): two planar 7-joint grippers holding a bar.
//!
//! **Model.** Two identical [`PlanarGripper`]s (3-joint trunk, two 2-joint branches, links of
//! 1 m). Gripper A's branches are fingers 1 (top side) and 2 (bottom side); gripper B's are
//! fingers 3 (top) and 4 (bottom). Contacts 1 and 3 are frictionless point contacts on the
//! smooth top side (`ξ` and `θ` vary), 2 and 4 hard fingers on the rough bottom side (`θ`
//! varies). Variables `x = [q_a1..q_a7, q_b1..q_b7, ξ₁, θ₁, θ₂, ξ₃, θ₃, θ₄]`: 14 joints + 6
//! contact variables = 20 DOFs; 4 planar contacts × 3 closed-chain equations minus the 3 object
//! DOFs = 9 constraints; 11 DOFs left (3 of them the object's), see [`dof_counts`].
//!
//! **Geometry** ([`BimanualGeometry::default`]): bar of half-thickness 0.05 m, centre at the
//! origin, along `x`. Contacts at `ξ = −0.35, −0.85, 0.35, 0.35` (m, along the bar): tips 3 and
//! 4 aligned on `y`, 1–3 and 2–4 aligned on `x`, `|1–3| = 0.7 m`, `|2–4| = 1.2 m`. Gripper A's base
//! at `(−3.3, −2.0)` (its finger 1 reaches 1.85 m, nearly stretched, so it tends to slide),
//! gripper B's at `(2.2, −2.2)` pointing left; both trunks go up, across and up, with
//! `q₃ = q_a3 = π/2 − 0.1` (close to its bound, as in Fig. 4.6); branches by closed-form IK.
//! **Path** (Fig. 4.4): object position along line 1–2, arc 2–3, line 3–2, arc 2–3, each a 10 s
//! quintic with a 1 s pause before it (44 s); orientation constant (bar along `x`). Point 1 is
//! the origin, point 2 `(−1.0, −0.6)`, the arc a clockwise quarter circle about `(−1.0, 0)`, so
//! point 3 is `(−1.6, 0)`.
//!
//! **Weights.** The weighted pseudo-inverse (eq. (4.10)) uses `W = 1` except: sliding on
//! contact 1 is cheap (`w_ξ₁ = 0.01`), sliding on contact 3 expensive (`w_ξ₃ = 100`), and finger
//! 1's branch joints `q_a4, q_a5` expensive (100). With the plain pseudo-inverse the sliding
//! tips only drift together (0.7 → ≈ 0.5 m); these weights make finger 1 slide with the motion,
//! so that *without* secondary tasks `q₃` reaches ≈ 1.64 rad (> π/2) and `d₁₃` reaches
//! ≈ −0.16 m (the tips cross), while *with* them `q₃ ≤ 1.471` and `d₁₃ ≥ 0.306 m`.
//!
//! **CLIK.** The stacked formulation (the branches of a gripper share its trunk): for each
//! finger the object pose seen through its extended chain, `e_oi` the planar pose error, and
//! `J̃ ẋ = Gᵀ (v_d + K e_o)` stacked (12 × 20) solved by eq. (4.10) with `K = 100 I`. Secondary
//! tasks (eq. (4.13), decreasing priority): (a) `q₃ ≤ π/2`, (b) `d₁₃ = ξ₃ − ξ₁ ≥ 0.3 m`
//! (active under 0.4 m), (c) `ξ₁, ξ₃ →` the midpoint of contacts 2 and 4.
//!
//! **Integration with re-closure.** `x ← x + dt ẋ` (explicit Euler), then a Newton projection
//! (minimum-norm corrections through the same stacked Jacobian) makes every finger's object
//! pose equal to its first-order prediction `p_i + dt (v_d + K e_i)`: the closed-chain
//! constraints (all four fingers see the same object) hold to `closure_tolerance` at every
//! step, and the pose error obeys `e_{k+1} = (1 − K dt) e_k + (x_d(t_{k+1}) − x_d(t_k) − dt v_d)`
//! exactly, whatever the null-space motion: the pose error is the same with and without the
//! secondary tasks (they act in the null space), to the Newton tolerance.

use std::f64::consts::FRAC_PI_2;
use std::io::Write;

use grasp_core::Vector3;
use nalgebra::{DMatrix, DVector};

use super::planar_contact::{
    BarSide, closure, grasp_transpose, j_xi, object_pose_from_finger, rotate,
};
use super::planar_gripper::{GRIPPER_JOINTS, PlanarGripper};
use crate::error::{ScenarioError, check_positive};
use crate::reclosure::{ClosureConstraint, Factorisation, ReclosureBuffers, reclose};
use clik::activation::{BoundSide, Threshold};
use clik::path::{Segment, SequencedPath};
use clik::priority::{PriorityWorkspace, augmented_projection};
use clik::task::{
    ContactSeparationTask, JointLimitTask, SecondaryTask, SlidingContactTask, TaskOutput,
};
use clik::{Damping, RightInverse};
use clik::{planar_pose_error, wrap_angle};

/// Number of variables (joints + contact variables).
pub const N_VARIABLES: usize = 20;
/// Rows of the stacked closed-chain Jacobian (4 planar contacts × 3).
pub const N_ROWS: usize = 12;
/// Index of `q₃` (gripper A's third trunk joint) in `x`.
pub const Q3: usize = 2;
/// Index of `ξ₁` in `x`.
pub const XI1: usize = 14;
/// Index of `ξ₃` in `x`.
pub const XI3: usize = 17;

/// The variable names, in `x` order (CSV columns).
pub const VARIABLE_NAMES: [&str; N_VARIABLES] = [
    "q_a1", "q_a2", "q_a3", "q_a4", "q_a5", "q_a6", "q_a7", "q_b1", "q_b2", "q_b3", "q_b4", "q_b5",
    "q_b6", "q_b7", "xi_1", "theta_1", "theta_2", "xi_3", "theta_3", "theta_4",
];

/// The task names, in priority order.
pub const TASK_NAMES: [&str; 3] = ["joint_limit_q3", "tip_1_3_distance", "sliding_contacts"];

#[derive(Debug, Clone, Copy)]
struct FingerDef {
    gripper: usize,
    branch: usize,
    side: BarSide,
    xi_col: Option<usize>,
    theta_col: usize,
}

const FINGERS: [FingerDef; 4] = [
    FingerDef {
        gripper: 0,
        branch: 0,
        side: BarSide::Top,
        xi_col: Some(14),
        theta_col: 15,
    },
    FingerDef {
        gripper: 0,
        branch: 1,
        side: BarSide::Bottom,
        xi_col: None,
        theta_col: 16,
    },
    FingerDef {
        gripper: 1,
        branch: 0,
        side: BarSide::Top,
        xi_col: Some(17),
        theta_col: 18,
    },
    FingerDef {
        gripper: 1,
        branch: 1,
        side: BarSide::Bottom,
        xi_col: None,
        theta_col: 19,
    },
];

/// DOF bookkeeping derived from the model (Sec. 4.5: 20, 9, 11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct DofCounts {
    /// Joints plus contact variables.
    pub variables: usize,
    /// Closed-chain constraints: `Σ contact rows − object DOFs`.
    pub constraints: usize,
    /// `variables − constraints` (object DOFs included).
    pub free: usize,
}

/// The DOF counts of the model.
pub fn dof_counts() -> DofCounts {
    let joints = 2 * GRIPPER_JOINTS;
    let contact: usize = FINGERS
        .iter()
        .map(|f| 1 + usize::from(f.xi_col.is_some()))
        .sum();
    let variables = joints + contact;
    let constraints = 3 * FINGERS.len() - 3;
    DofCounts {
        variables,
        constraints,
        free: variables - constraints,
    }
}

/// Gripper bases, initial configuration and path points (m, rad); see the module docs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BimanualGeometry {
    /// The two grippers (A: fingers 1, 2; B: fingers 3, 4).
    pub grippers: [PlanarGripper; 2],
    /// Initial trunk joints `(q_1, q_2, q_3)` of each gripper.
    pub trunks: [[f64; 3]; 2],
    /// Elbow sign of each finger's branch IK (1 = `q_5 > 0`).
    pub elbows: [f64; 4],
    /// Bar half-thickness `h` (m).
    pub half_thickness: f64,
    /// Initial contact coordinates `ξ₁..ξ₄` along the bar (m).
    pub xi: [f64; 4],
    /// Initial object position (point 1 of the path) and orientation `(x, y, φ)`.
    pub initial_pose: [f64; 3],
    /// Point 2 of the path (m).
    pub point_2: [f64; 2],
    /// Centre of the arc 2–3 (m).
    pub arc_center: [f64; 2],
    /// Swept angle of the arc 2–3 (rad, counter-clockwise positive).
    pub arc_angle: f64,
}

impl Default for BimanualGeometry {
    fn default() -> Self {
        let l = 1.0;
        Self {
            grippers: [
                PlanarGripper {
                    base: [-3.3, -2.0],
                    base_angle: 0.0,
                    link_length: l,
                },
                PlanarGripper {
                    base: [2.2, -2.2],
                    base_angle: std::f64::consts::PI,
                    link_length: l,
                },
            ],
            trunks: [
                [FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 - 0.1],
                [-FRAC_PI_2, FRAC_PI_2, -(FRAC_PI_2 - 0.1)],
            ],
            elbows: [-1.0, -1.0, 1.0, 1.0],
            half_thickness: 0.05,
            xi: [-0.35, -0.85, 0.35, 0.35],
            initial_pose: [0.0, 0.0, 0.0],
            point_2: [-1.0, -0.6],
            arc_center: [-1.0, 0.0],
            arc_angle: -FRAC_PI_2,
        }
    }
}

impl BimanualGeometry {
    /// The object path (Fig. 4.4): pause, line 1–2, pause, arc 2–3, pause, line 3–2, pause,
    /// arc 2–3 — each motion a quintic of `segment` s after a pause of `pause` s.
    pub fn path(&self, segment: f64, pause: f64) -> Result<SequencedPath, ScenarioError> {
        let p1 = Vector3::new(self.initial_pose[0], self.initial_pose[1], 0.0);
        let p2 = Vector3::new(self.point_2[0], self.point_2[1], 0.0);
        let c = Vector3::new(self.arc_center[0], self.arc_center[1], 0.0);
        let arc = Segment::Arc {
            center: c,
            from: p2,
            axis: Vector3::z_axis(),
            angle: self.arc_angle,
        };
        let p3 = arc.end();
        Ok(SequencedPath::new(vec![
            (Segment::Pause { at: p1 }, pause),
            (Segment::Line { from: p1, to: p2 }, segment),
            (Segment::Pause { at: p2 }, pause),
            (arc.clone(), segment),
            (Segment::Pause { at: p3 }, pause),
            (Segment::Line { from: p3, to: p2 }, segment),
            (Segment::Pause { at: p2 }, pause),
            (arc, segment),
        ])?)
    }

    /// The initial `x`: trunks as given, branches by IK onto the contact points, `θ` by closure.
    pub fn initial_configuration(&self) -> Result<DVector<f64>, ScenarioError> {
        let mut x = DVector::zeros(N_VARIABLES);
        for g in 0..2 {
            for k in 0..3 {
                x[GRIPPER_JOINTS * g + k] = self.trunks[g][k];
            }
        }
        let pose = self.initial_pose;
        for (i, f) in FINGERS.iter().enumerate() {
            let grip = &self.grippers[f.gripper];
            let q0 = GRIPPER_JOINTS * f.gripper;
            let (start, angle) = grip.trunk_end(&x.as_slice()[q0..q0 + GRIPPER_JOINTS]);
            let c = rotate(pose[2], f.side.chart(self.xi[i], self.half_thickness));
            let target = [pose[0] + c[0], pose[1] + c[1]];
            let b = grip.branch_ik(start, angle, target, self.elbows[i]).ok_or(
                ScenarioError::InvalidParameter {
                    name: "geometry: contact point out of the branch's reach (finger index)",
                    value: i as f64,
                    expected: "within 2 link lengths of the trunk end",
                },
            )?;
            let chain = PlanarGripper::chain(f.branch);
            x[q0 + chain[3]] = b[0];
            x[q0 + chain[4]] = b[1];
            let fk = grip.finger(&x.as_slice()[q0..q0 + GRIPPER_JOINTS], f.branch);
            let (xi, theta, _) = closure(&pose, fk.tip, fk.tip_angle, f.side, self.half_thickness);
            if let Some(c) = f.xi_col {
                x[c] = xi;
            }
            x[f.theta_col] = theta;
        }
        Ok(x)
    }
}

/// Parameters of the case study (defaults: Sec. 4.5 where the thesis gives them).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanarBimanualParams {
    /// Geometry and path.
    pub geometry: BimanualGeometry,
    /// Integration step (s). Thesis: 1 ms.
    pub dt: f64,
    /// Primary gain `K = k I` (1/s). Thesis: 100.
    pub gain: f64,
    /// Duration of each path segment (s). Thesis: 10.
    pub segment_duration: f64,
    /// Pause before each segment (s). Thesis: 1.
    pub pause: f64,
    /// Task (a): `q₃ ≤ π/2`, active from `π/2 − 0.15`, fully from `π/2 − 0.05`, gain 100/s.
    pub joint_limit: Threshold,
    /// Task (b): `d₁₃ ≥ 0.3 m`, active under 0.4 m, fully under 0.35 m, gain 100/s.
    pub tip_distance: Threshold,
    /// Task (c) gain (1/s). Default 2.
    pub sliding_gain: f64,
    /// Task (c) error norm (m) above which its speed saturates. Default 0.1.
    pub sliding_saturation: f64,
    /// Damping of the primary inverse. Default `ε = 1e-3`, `λ_max = 0.05` (the scenario stays
    /// far from singular; the small `ε` lets the cheap trace bound skip the eigenvalues).
    pub damping: Damping,
    /// Per-variable weights `W` of the weighted pseudo-inverse ([`VARIABLE_NAMES`] order; a
    /// larger weight makes a variable more expensive to move). Default all 1: the plain
    /// pseudo-inverse. Default: all 1 except `ξ₁` 0.01, `ξ₃` 100, `q_a4`, `q_a5` 100 (module docs).
    pub variable_weights: [f64; N_VARIABLES],
    /// Newton tolerance of the re-closure (m, rad). Default 1e-12.
    pub closure_tolerance: f64,
    /// Whether each Euler step is followed by the Newton re-closure (default
    /// [`Reclosure::Newton`]; [`Reclosure::Off`] shows what the CLIK law alone does).
    #[serde(default)]
    pub reclosure: Reclosure,
}

/// The step after the Euler update ([`PlanarBimanualParams::reclosure`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reclosure {
    /// The Newton projection of the module doc.
    #[default]
    Newton,
    /// None: `x ← x + dt ẋ` only. The closed-chain constraints then drift by the Euler
    /// step's second-order error, and the pose errors with and without the secondary tasks
    /// agree only as far as eq. (4.10)'s null-space projection keeps the tasks out of the
    /// primary task.
    Off,
}

impl Default for PlanarBimanualParams {
    fn default() -> Self {
        Self {
            geometry: BimanualGeometry::default(),
            dt: 1e-3,
            gain: 100.0,
            segment_duration: 10.0,
            pause: 1.0,
            joint_limit: Threshold {
                side: BoundSide::Upper,
                bound: FRAC_PI_2,
                activate: FRAC_PI_2 - 0.15,
                full: FRAC_PI_2 - 0.05,
                gain: 100.0,
            },
            tip_distance: Threshold {
                side: BoundSide::Lower,
                bound: 0.3,
                activate: 0.4,
                full: 0.35,
                gain: 100.0,
            },
            sliding_gain: 2.0,
            sliding_saturation: 0.1,
            damping: Damping {
                epsilon: 1e-3,
                lambda_max: 0.05,
            },
            variable_weights: {
                let mut w = [1.0; N_VARIABLES];
                w[XI1] = 0.01;
                w[XI3] = 100.0;
                w[3] = 100.0;
                w[4] = 100.0;
                w
            },
            closure_tolerance: 1e-12,
            reclosure: Reclosure::default(),
        }
    }
}

/// Per-instant observation of a run (one CSV row).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Time (s).
    pub t: f64,
    /// Mean over the 4 fingers of `‖e_oi‖` (planar pose error, m and rad combined).
    pub pose_error: f64,
    /// The variables, [`VARIABLE_NAMES`] order.
    pub x: [f64; N_VARIABLES],
    /// Task activations `h`, [`TASK_NAMES`] order (0 when the tasks are off).
    pub activations: [f64; 3],
    /// `q₃` (rad).
    pub q3: f64,
    /// Signed distance from tip 1 to tip 3 along the bar, from the fingers' FK (m).
    pub tip_1_3_distance: f64,
    /// Contacts 1 and 3 along the bar minus the midpoint of contacts 2 and 4 (m).
    pub contact_offsets: [f64; 2],
    /// Largest disagreement between the object poses seen by the fingers (closure residual).
    pub closure_residual: f64,
    /// The CLIK step from this row: `‖dt ẋ‖∞` over the variables (m, rad; 0 on the last row).
    pub step_size: f64,
    /// The Newton re-closure's correction after that step, `‖Δx‖∞` (m, rad): how much of
    /// the motion the closure constraint, not the CLIK law, decided.
    pub closure_correction: f64,
}

/// A whole run's history.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct History {
    /// Rows, one per integration step (plus the final state).
    pub rows: Vec<HistoryRow>,
}

impl History {
    /// Writes the CSV: `t, pose_error, <variables>, h_<task>…, q3, tip_1_3_distance,
    /// contact_1_offset, contact_3_offset, closure_residual, step_size, closure_correction`.
    pub fn write_csv(&self, w: &mut impl Write) -> Result<(), ScenarioError> {
        write!(w, "t,pose_error")?;
        for n in VARIABLE_NAMES {
            write!(w, ",{n}")?;
        }
        for n in TASK_NAMES {
            write!(w, ",h_{n}")?;
        }
        writeln!(
            w,
            ",q3,tip_1_3_distance,contact_1_offset,contact_3_offset,closure_residual,step_size,\
             closure_correction"
        )?;
        for r in &self.rows {
            write!(w, "{},{:e}", r.t, r.pose_error)?;
            for v in r.x {
                write!(w, ",{v}")?;
            }
            for v in r.activations {
                write!(w, ",{v}")?;
            }
            writeln!(
                w,
                ",{},{},{},{},{:e},{:e},{:e}",
                r.q3,
                r.tip_1_3_distance,
                r.contact_offsets[0],
                r.contact_offsets[1],
                r.closure_residual,
                r.step_size,
                r.closure_correction
            )?;
        }
        Ok(())
    }
}

/// Figures of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct RunSummary {
    /// Largest pose error (mean over the fingers) over the run.
    pub max_pose_error: f64,
    /// Largest `q₃` (rad).
    pub max_q3: f64,
    /// Smallest signed `d₁₃` (m).
    pub min_tip_1_3_distance: f64,
    /// Whether `d₁₃` changed sign (the tips crossed).
    pub tips_crossed: bool,
    /// Mean over time of `(|ξ₁ − m| + |ξ₃ − m|)/2` (m).
    pub mean_contact_offset: f64,
    /// Largest `|ξ₁ − m|`, `|ξ₃ − m|` (m).
    pub max_contact_offset: f64,
    /// Final `(|ξ₁ − m| + |ξ₃ − m|)/2` (m).
    pub final_contact_offset: f64,
    /// Largest closure residual over the run.
    pub max_closure_residual: f64,
    /// Largest CLIK step `‖dt ẋ‖∞` (m, rad).
    pub max_step_size: f64,
    /// Largest re-closure correction `‖Δx‖∞` after a step (m, rad): against
    /// `max_step_size`, how little of the motion the re-closure decides.
    pub max_closure_correction: f64,
    /// Integration steps.
    pub steps: usize,
}

/// Both runs' figures (the `summary.json` contract).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// With the three secondary tasks.
    pub with_tasks: RunSummary,
    /// Without secondary tasks.
    pub without_tasks: RunSummary,
    /// Largest difference of the pose error between the two runs.
    pub max_pose_error_difference: f64,
    /// The DOF counts.
    pub dofs: DofCounts,
}

/// The outcome of [`run_planar_bimanual`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRun {
    /// History with the secondary tasks.
    pub with_tasks: History,
    /// History without them.
    pub without_tasks: History,
    /// The summary.
    pub summary: Summary,
    /// `ξ₂, ξ₄`: where the two hard-finger contacts (2 and 4, under the bar) hold it, m
    /// along the bar in the object frame; they do not slide, and task (c) draws the
    /// sliding contacts to their midpoint.
    pub hard_contacts: [f64; 2],
}

/// What one step observed (before integrating).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Mean `‖e_oi‖`.
    pub pose_error: f64,
    /// Task activations.
    pub activations: [f64; 3],
    /// Newton iterations of the re-closure.
    pub closure_iterations: usize,
    /// `‖dt ẋ‖∞` of the step (m, rad).
    pub step_size: f64,
    /// `‖Δx‖∞` of the re-closure after it (m, rad).
    pub closure_correction: f64,
}

/// Buffers of [`PlanarBimanual::step`].
#[derive(Debug, Clone)]
pub struct StepWorkspace {
    jac: DMatrix<f64>,
    rhs: DVector<f64>,
    xdot: DVector<f64>,
    priority: PriorityWorkspace,
    tasks: [TaskOutput; 3],
    newton: RightInverse,
    est: [[f64; 3]; 4],
    gt: [[[f64; 3]; 3]; 4],
    /// The pose each finger's estimate is commanded to by the step (re-closure target).
    targets: [[f64; 3]; 4],
    /// The state after the Euler step, before the re-closure.
    euler: [f64; N_VARIABLES],
}

impl Default for StepWorkspace {
    fn default() -> Self {
        Self {
            jac: DMatrix::zeros(N_ROWS, N_VARIABLES),
            rhs: DVector::zeros(N_ROWS),
            xdot: DVector::zeros(N_VARIABLES),
            priority: PriorityWorkspace::new(),
            tasks: [
                TaskOutput::zeros(1, N_VARIABLES),
                TaskOutput::zeros(1, N_VARIABLES),
                TaskOutput::zeros(2, N_VARIABLES),
            ],
            newton: RightInverse::new(N_ROWS, N_VARIABLES),
            est: [[0.0; 3]; 4],
            gt: [[[0.0; 3]; 3]; 4],
            targets: [[0.0; 3]; 4],
            euler: [0.0; N_VARIABLES],
        }
    }
}

/// The case study: model, tasks and path.
#[derive(Debug, Clone)]
pub struct PlanarBimanual {
    /// Parameters.
    pub params: PlanarBimanualParams,
    path: SequencedPath,
    joint_limit: JointLimitTask,
    tip_distance: ContactSeparationTask,
    sliding: SlidingContactTask,
    midpoint: f64,
    weights: DVector<f64>,
}

impl PlanarBimanual {
    /// Validates the parameters and builds the model.
    pub fn new(params: PlanarBimanualParams) -> Result<Self, ScenarioError> {
        check_positive("dt", params.dt)?;
        check_positive("gain", params.gain)?;
        check_positive("sliding_gain", params.sliding_gain)?;
        check_positive("sliding_saturation", params.sliding_saturation)?;
        check_positive("closure_tolerance", params.closure_tolerance)?;
        for &w in &params.variable_weights {
            check_positive("variable_weights", w)?;
        }
        check_positive("half_thickness", params.geometry.half_thickness)?;
        params.joint_limit.validate()?;
        params.tip_distance.validate()?;
        params.damping.validate()?;
        let path = params
            .geometry
            .path(params.segment_duration, params.pause)?;
        let midpoint = 0.5 * (params.geometry.xi[1] + params.geometry.xi[3]);
        Ok(Self {
            joint_limit: JointLimitTask {
                name: TASK_NAMES[0].into(),
                index: Q3,
                threshold: params.joint_limit,
            },
            tip_distance: ContactSeparationTask {
                name: TASK_NAMES[1].into(),
                first: XI1,
                second: XI3,
                threshold: params.tip_distance,
            },
            sliding: SlidingContactTask {
                name: TASK_NAMES[2].into(),
                indices: vec![XI1, XI3],
                targets: vec![midpoint, midpoint],
                gain: params.sliding_gain,
                saturation: params.sliding_saturation,
            },
            path,
            midpoint,
            weights: DVector::from_row_slice(&params.variable_weights),
            params,
        })
    }

    /// The object path.
    pub fn path(&self) -> &SequencedPath {
        &self.path
    }

    /// The midpoint of contacts 2 and 4 along the bar (m).
    pub fn midpoint(&self) -> f64 {
        self.midpoint
    }

    /// Number of integration steps of the whole path.
    pub fn steps(&self) -> usize {
        (self.path.duration() / self.params.dt).round() as usize
    }

    /// The desired planar pose and twist at `t`.
    pub fn desired(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let s = self.path.sample(t);
        let phi = self.params.geometry.initial_pose[2];
        (
            [s.position.x, s.position.y, phi],
            [s.velocity.x, s.velocity.y, 0.0],
        )
    }

    /// Fills `est` (object pose seen by each finger), `gt` (each `Gᵀ`) and the stacked `J̃`.
    fn fingers(
        &self,
        x: &DVector<f64>,
        est: &mut [[f64; 3]; 4],
        gt: &mut [[[f64; 3]; 3]; 4],
        mut jac: Option<&mut DMatrix<f64>>,
    ) {
        let g = &self.params.geometry;
        let h = g.half_thickness;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        for (i, f) in FINGERS.iter().enumerate() {
            let q0 = GRIPPER_JOINTS * f.gripper;
            let grip = &g.grippers[f.gripper];
            let fk = grip.finger(&x.as_slice()[q0..q0 + GRIPPER_JOINTS], f.branch);
            let xi = f.xi_col.map_or(g.xi[i], |c| x[c]);
            let theta = x[f.theta_col];
            let pose = object_pose_from_finger(fk.tip, fk.tip_angle, xi, theta, f.side, h);
            est[i] = pose;
            let r = rotate(pose[2], f.side.chart(xi, h));
            gt[i] = grasp_transpose(r);
            let Some(jac) = jac.as_deref_mut() else {
                continue;
            };
            let chain = PlanarGripper::chain(f.branch);
            for (k, &c) in chain.iter().enumerate() {
                for row in 0..3 {
                    jac[(3 * i + row, q0 + c)] = fk.jacobian[(row, k)];
                }
            }
            if let Some(c) = f.xi_col {
                let jx = j_xi(pose[2]);
                for row in 0..3 {
                    jac[(3 * i + row, c)] = -jx[row];
                }
            }
            jac[(3 * i + 2, f.theta_col)] = 1.0;
        }
    }

    /// The object pose seen through each finger at `x` (planar `(x, y, φ)`).
    pub fn object_poses(&self, x: &DVector<f64>) -> [[f64; 3]; 4] {
        let mut est = [[0.0; 3]; 4];
        let mut gt = [[[0.0; 3]; 3]; 4];
        self.fingers(x, &mut est, &mut gt, None);
        est
    }

    /// The stacked `J̃` (12 × 20) and block-diagonal `Gᵀ` (12 × 12) at `x`.
    pub fn stacked_jacobian(&self, x: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut est = [[0.0; 3]; 4];
        let mut gt = [[[0.0; 3]; 3]; 4];
        let mut jac = DMatrix::zeros(N_ROWS, N_VARIABLES);
        self.fingers(x, &mut est, &mut gt, Some(&mut jac));
        let mut g = DMatrix::zeros(N_ROWS, N_ROWS);
        for i in 0..4 {
            for r in 0..3 {
                for c in 0..3 {
                    g[(3 * i + r, 3 * i + c)] = gt[i][r][c];
                }
            }
        }
        (jac, g)
    }

    /// The three secondary tasks (priority order).
    pub fn tasks(&self) -> [&dyn SecondaryTask; 3] {
        [&self.joint_limit, &self.tip_distance, &self.sliding]
    }

    /// One CLIK step at time `t`: eq. (4.10) on the stack (+ eq. (4.13) when `with_tasks`),
    /// Euler integration over `dt` and re-closure. Reports the state *before* the step.
    pub fn step(
        &self,
        x: &mut DVector<f64>,
        t: f64,
        with_tasks: bool,
        ws: &mut StepWorkspace,
    ) -> Result<StepReport, ScenarioError> {
        if x.len() != N_VARIABLES {
            return Err(ScenarioError::DimensionMismatch {
                what: "planar bimanual state",
                expected: N_VARIABLES,
                got: x.len(),
            });
        }
        let dt = self.params.dt;
        let k = self.params.gain;
        let (xd, vd) = self.desired(t);
        self.fingers(x, &mut ws.est, &mut ws.gt, Some(&mut ws.jac));
        let mut err_sum = 0.0;
        for (i, target) in ws.targets.iter_mut().enumerate() {
            let e = planar_pose_error(&xd, &ws.est[i]);
            err_sum += (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            let u = [vd[0] + k * e[0], vd[1] + k * e[1], vd[2] + k * e[2]];
            for r in 0..3 {
                ws.rhs[3 * i + r] = (0..3).map(|c| ws.gt[i][r][c] * u[c]).sum();
                target[r] = ws.est[i][r] + dt * u[r];
            }
        }
        let mut report = StepReport {
            pose_error: err_sum / 4.0,
            ..StepReport::default()
        };
        if with_tasks {
            let [a, b, c] = &mut ws.tasks;
            self.joint_limit.evaluate(x, a)?;
            self.tip_distance.evaluate(x, b)?;
            self.sliding.evaluate(x, c)?;
            let info = augmented_projection(
                &ws.jac,
                &ws.rhs,
                &[&*a, &*b, &*c],
                Some(&self.weights),
                &self.params.damping,
                &mut ws.priority,
                &mut ws.xdot,
            )?;
            report.activations = [
                info.activations[0],
                info.activations[1],
                info.activations[2],
            ];
        } else {
            augmented_projection(
                &ws.jac,
                &ws.rhs,
                &[],
                Some(&self.weights),
                &self.params.damping,
                &mut ws.priority,
                &mut ws.xdot,
            )?;
        }
        x.axpy(dt, &ws.xdot, 1.0);
        report.step_size = dt * ws.xdot.amax();
        ws.euler.copy_from_slice(x.as_slice());
        if self.params.reclosure == Reclosure::Off {
            return Ok(report);
        }
        report.closure_iterations = reclose(self, x, t, ws, Factorisation::ReuseStep)?;
        report.closure_correction = x
            .iter()
            .zip(&ws.euler)
            .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
        Ok(report)
    }

    /// The history row at `x`, `t` with `report`'s pose error and activations.
    pub fn observe(&self, x: &DVector<f64>, t: f64, report: &StepReport) -> HistoryRow {
        let g = &self.params.geometry;
        let est = self.object_poses(x);
        let mut closure_residual: f64 = 0.0;
        for e in &est[1..] {
            let d = planar_pose_error(e, &est[0]);
            closure_residual = closure_residual
                .max(d[0].abs())
                .max(d[1].abs())
                .max(d[2].abs());
        }
        let tip = |i: usize| {
            let f = FINGERS[i];
            let q0 = GRIPPER_JOINTS * f.gripper;
            g.grippers[f.gripper]
                .finger(&x.as_slice()[q0..q0 + GRIPPER_JOINTS], f.branch)
                .tip
        };
        let (t1, t3) = (tip(0), tip(2));
        let phi = est[0][2];
        let d13 = (t3[0] - t1[0]) * phi.cos() + (t3[1] - t1[1]) * phi.sin();
        let mut xs = [0.0; N_VARIABLES];
        xs.copy_from_slice(x.as_slice());
        HistoryRow {
            t,
            pose_error: report.pose_error,
            x: xs,
            activations: report.activations,
            q3: x[Q3],
            tip_1_3_distance: d13,
            contact_offsets: [x[XI1] - self.midpoint, x[XI3] - self.midpoint],
            closure_residual,
            step_size: report.step_size,
            closure_correction: report.closure_correction,
        }
    }

    /// Runs the whole path from the initial configuration.
    pub fn run(&self, with_tasks: bool) -> Result<History, ScenarioError> {
        let mut x = self.params.geometry.initial_configuration()?;
        let mut ws = StepWorkspace::default();
        let n = self.steps();
        let mut rows = Vec::with_capacity(n + 1);
        for k in 0..n {
            let t = k as f64 * self.params.dt;
            let before = x.clone();
            let rep = self.step(&mut x, t, with_tasks, &mut ws)?;
            rows.push(self.observe(&before, t, &rep));
        }
        let t = n as f64 * self.params.dt;
        let (xd, _) = self.desired(t);
        let est = self.object_poses(&x);
        let pose_error = est
            .iter()
            .map(|e| {
                let d = planar_pose_error(&xd, e);
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .sum::<f64>()
            / 4.0;
        let last = rows.last().map_or([0.0; 3], |r: &HistoryRow| r.activations);
        rows.push(self.observe(
            &x,
            t,
            &StepReport {
                pose_error,
                activations: last,
                ..StepReport::default()
            },
        ));
        Ok(History { rows })
    }
}

/// Summarises one history.
pub fn summarize(history: &History) -> RunSummary {
    let mut s = RunSummary {
        max_q3: f64::NEG_INFINITY,
        min_tip_1_3_distance: f64::INFINITY,
        steps: history.rows.len().saturating_sub(1),
        ..RunSummary::default()
    };
    let mut first_sign = None;
    let mut sum = 0.0;
    for r in &history.rows {
        s.max_pose_error = s.max_pose_error.max(r.pose_error);
        s.max_q3 = s.max_q3.max(r.q3);
        s.min_tip_1_3_distance = s.min_tip_1_3_distance.min(r.tip_1_3_distance);
        let sign = r.tip_1_3_distance > 0.0;
        match first_sign {
            None => first_sign = Some(sign),
            Some(f) if f != sign => s.tips_crossed = true,
            _ => {}
        }
        let (a, b) = (r.contact_offsets[0].abs(), r.contact_offsets[1].abs());
        sum += 0.5 * (a + b);
        s.max_contact_offset = s.max_contact_offset.max(a).max(b);
        s.max_closure_residual = s.max_closure_residual.max(r.closure_residual);
        s.max_step_size = s.max_step_size.max(r.step_size);
        s.max_closure_correction = s.max_closure_correction.max(r.closure_correction);
    }
    if let Some(r) = history.rows.last() {
        s.final_contact_offset = 0.5 * (r.contact_offsets[0].abs() + r.contact_offsets[1].abs());
        s.mean_contact_offset = sum / history.rows.len() as f64;
    }
    s
}

/// Runs the case study with and without the secondary tasks and summarises both.
pub fn run_planar_bimanual(params: &PlanarBimanualParams) -> Result<ScenarioRun, ScenarioError> {
    let scenario = PlanarBimanual::new(params.clone())?;
    let with_tasks = scenario.run(true)?;
    let without_tasks = scenario.run(false)?;
    let max_pose_error_difference = with_tasks
        .rows
        .iter()
        .zip(&without_tasks.rows)
        .map(|(a, b)| (a.pose_error - b.pose_error).abs())
        .fold(0.0, f64::max);
    let summary = Summary {
        with_tasks: summarize(&with_tasks),
        without_tasks: summarize(&without_tasks),
        max_pose_error_difference,
        dofs: dof_counts(),
    };
    Ok(ScenarioRun {
        with_tasks,
        without_tasks,
        summary,
        hard_contacts: [params.geometry.xi[1], params.geometry.xi[3]],
    })
}

/// Re-closure: chord-Newton on `est_i(x) = targets_i`, weighted as the step.
impl ClosureConstraint for PlanarBimanual {
    type Workspace = StepWorkspace;

    fn closure_residual(
        &self,
        x: &DVector<f64>,
        ws: &mut StepWorkspace,
    ) -> Result<f64, ScenarioError> {
        self.fingers(x, &mut ws.est, &mut ws.gt, None);
        let mut rn: f64 = 0.0;
        for (i, target) in ws.targets.iter().enumerate() {
            let r = [
                target[0] - ws.est[i][0],
                target[1] - ws.est[i][1],
                wrap_angle(target[2] - ws.est[i][2]),
            ];
            for v in &r {
                rn = rn.max(v.abs());
            }
            for row in 0..3 {
                ws.rhs[3 * i + row] = (0..3).map(|c| ws.gt[i][row][c] * r[c]).sum();
            }
        }
        Ok(rn)
    }

    fn closure_jacobian(
        &self,
        x: &DVector<f64>,
        ws: &mut StepWorkspace,
    ) -> Result<(), ScenarioError> {
        self.fingers(x, &mut ws.est, &mut ws.gt, Some(&mut ws.jac));
        Ok(())
    }

    fn closure_weights(&self) -> Option<&DVector<f64>> {
        Some(&self.weights)
    }

    fn closure_tolerance(&self) -> f64 {
        self.params.closure_tolerance
    }

    fn buffers(ws: &mut StepWorkspace) -> ReclosureBuffers<'_> {
        ReclosureBuffers {
            jacobian: &ws.jac,
            rhs: &ws.rhs,
            correction: &mut ws.xdot,
            priority: &mut ws.priority,
            fresh: &mut ws.newton,
        }
    }
}
