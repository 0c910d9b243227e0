//! Scenario 2 — beyond the thesis: a hand of `hand-model` (the DEXMART-like hand by default,
//! any hand through [`HandScenario::with_hand`], any number of joints per finger)
//! manipulating a sphere or an ellipsoid with 3 or 4 hard-finger contacts.
//!
//! **Model.** Frames: everything in the hand's palm (`base`) frame (x thumb side, y towards
//! the fingers, z out of the palm), lengths in m, angles in rad, twists `[linear; angular]`.
//! The object frame has its origin at the object's centre. Each grasping finger `i` is an
//! extended finger (eq. (4.9)) with its `n_i` chain joints and, by default, a hard-finger
//! contact: `ξ_i` (the material contact point on the object) is constant, the ball-joint
//! angles `θ_i` (XYZ Euler, eq. (4.6)) vary — 3 passive variables per finger. Variables, per
//! finger in block order: `x = [q_1, θ_1, q_2, θ_2, …]` (e.g. 3 fingers × (4 + 3) = 21). A
//! *sliding* contact ([`crate::sliding_contact`], `HandScenarioParams::sliding`) leaves `ξ_i`
//! free too — its block is `[q_i, ξ_i, θ_i]`, 5 passive variables — with the Gauss frame and
//! `J_ξ` evaluated at the current `ξ_i`, a sliding-contact task last in the priority order,
//! and the right inverses weighted so that the object task moves fingers rather than
//! contacts ([`HandClikParams::sliding_length`]). Through finger
//! `i` the object pose is, in closed form, `R_o = R_f R(θ_i) R_c^o(ξ_i)ᵀ`,
//! `o_o = p_f − R_o c^o(ξ_i)` (`R_f`, `p_f` the fingertip pose from FK), and
//! `J̃_i [q̇_i; θ̇_i] = G_iᵀ v_o` with `J̃_i = [J_i  J_θ]` (`contact_kinematics`'
//! [`ExtendedFingerJacobian`], `G_i` of eq. (4.5)).
//!
//! **Initial grasp** ([`HandScenario::new`]): the object is placed at `object_position`
//! (identity orientation); each finger, from the hand's mid configuration, is brought onto
//! the surface by minimum-norm Newton steps on the scalar surface equation `f(p_f(q)) = 0`
//! (`f` the sphere's `‖p‖ − r` or the ellipsoid's `‖D⁻¹p‖ − 1`; steps of at most 0.2 rad,
//! joints clamped `joint_limit_full` inside their limits, so the grasp starts near the
//! middle of the ranges, away from the stretched-finger singularity and with no limit task
//! active), and [`contact_closure`] then gives `ξ_i` (kept fixed) and the initial `θ_i`. A
//! finger that cannot reach the surface (to 1e-9) is a typed error.
//!
//! **Motion.** A pause, then a translation by `translation`, then each rotation of
//! `rotations` (about an axis through the object centre, base-frame axis), each a quintic of
//! `segment_duration` s preceded by a pause of `pause` s.
//!
//! **CLIK** (as scenario 1): stacked `J̃ ẋ = Gᵀ (v_d + K e_o)` (`6 n_f × Σ(n_i + 3)`),
//! `e_o` the pose error of [`clik::pose_error`] (quaternion vector part) of each finger's
//! object pose, solved by eq. (4.10) (weighted `W = I`, damped) plus the augmented
//! projection (eq. (4.13)) of the secondary tasks in decreasing priority: joint limits (an
//! upper and a lower [`JointLimitTask`] per finger joint, active within
//! `joint_limit_activation` of the bound; the active ones ordered by activation, the joint
//! nearest its bound first) and last a [`ManipulabilityTask`] on
//! `w = Σ_i √det(J_P,i J_P,iᵀ) / w_0` (`w_0` its initial value; climbs towards
//! `manipulability_target`; its finite-difference gradient is refreshed every
//! `manipulability_period` steps), then the sliding-contact tasks. Only the *active* tasks are
//! passed to the projection, and only while the rows stacked above the newest one (the
//! primary's `m` and every earlier task's) number at most `n` (`n` variables; `n − m + 1`
//! one-dimensional tasks): an inactive task neither acts nor blocks (priority module), and a
//! task beyond that would only be projected onto an empty null space.
//!
//! **Integration with re-closure**: explicit Euler, then a (chord-)Newton projection that
//! makes each finger's object pose equal to its first-order prediction
//! (`o + dt v`, `exp(dt ω) R`), so the chains stay closed (the four — or three — fingers see
//! the same object, checked with [`closure_residual`]) and the pose error follows the same
//! discrete law with and without tasks.

use std::cell::RefCell;
use std::io::Write;

use contact_kinematics::{
    ClosureParams, ContactJacobians, ContactVariables, EllipsoidChart, ExtendedFingerJacobian,
    GaussFrame, QuadricPatch, SphereChart, SurfaceChart, closure_residual, contact_closure,
    passive_variables, xyz_euler_rotation,
};
use grasp_core::{
    ContactModel, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
    Vector6,
};
use hand_model::{FingertipKinematics, Hand, HandOptions};
use nalgebra::{DMatrix, DVector};

use crate::error::{ScenarioError, check_positive};
pub use crate::hand_clik_params::HandClikParams;
use crate::object_motion::ObjectPath;
pub use crate::object_motion::{ObjectMotion, ObjectPoseSample, ObjectRotation};
use crate::reclosure::{ClosureConstraint, Factorisation, ReclosureBuffers, reclose};
pub use crate::sliding_contact::SlidingContact;
use crate::sliding_contact::{ContactSlide, PatchRefit};
use clik::ClikError;
use clik::RightInverse;
use clik::activation::{BoundSide, Threshold};
use clik::pose_error;
use clik::priority::{PriorityWorkspace, augmented_projection};
use clik::task::{
    JointLimitTask, ManipulabilityTask, SecondaryTask, SlidingContactTask, TaskOutput,
};

/// The manipulated object, centred at the object frame's origin (object frame, m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum HandObject {
    /// A sphere of radius `radius` (m).
    Sphere {
        /// Radius (m, > 0).
        radius: f64,
    },
    /// An ellipsoid with semi-axes `(a, b, c)` along the object frame's x, y, z (m).
    Ellipsoid {
        /// Semi-axes (m, each > 0).
        semi_axes: [f64; 3],
    },
}

impl HandObject {
    fn chart(&self) -> Result<Box<dyn SurfaceChart>, ScenarioError> {
        match *self {
            HandObject::Sphere { radius } => {
                check_positive("object radius", radius)?;
                Ok(Box::new(SphereChart::new(Point3::origin(), radius)?))
            }
            HandObject::Ellipsoid { semi_axes } => {
                for a in semi_axes {
                    check_positive("object semi-axis", a)?;
                }
                Ok(Box::new(EllipsoidChart::new(
                    Point3::origin(),
                    Rotation3::identity(),
                    Vector3::from(semi_axes),
                )?))
            }
        }
    }

    /// A level function `f(p)` of the surface (`f = 0` on it, `> 0` outside; m for the
    /// sphere, dimensionless for the ellipsoid) and its gradient, `p` from the centre
    /// (object frame).
    fn level(&self, p: &Vector3) -> (f64, Vector3) {
        match *self {
            HandObject::Sphere { radius } => {
                let n = p.norm().max(1e-300);
                (n - radius, p / n)
            }
            HandObject::Ellipsoid { semi_axes } => {
                let s = Vector3::new(p.x / semi_axes[0], p.y / semi_axes[1], p.z / semi_axes[2]);
                let n = s.norm().max(1e-300);
                let g =
                    Vector3::new(s.x / semi_axes[0], s.y / semi_axes[1], s.z / semi_axes[2]) / n;
                (n - 1.0, g)
            }
        }
    }
}

/// Parameters of scenario 2 (see the module docs; no thesis values exist for it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandScenarioParams {
    /// The object.
    pub object: HandObject,
    /// The grasping fingers by `hand-model` name (3 or 4, distinct).
    pub fingers: Vec<String>,
    /// Initial object centre (palm frame, m). Default `(0.01, 0.07, 0.10)`.
    pub object_position: [f64; 3],
    /// Translation of the first motion segment (palm frame, m). Default `(0, 0.01, −0.01)`.
    pub translation: [f64; 3],
    /// The rotations that follow. Default 20° about x, then 20° about y.
    pub rotations: Vec<ObjectRotation>,
    /// Duration of each motion segment (s). Default 2.
    pub segment_duration: f64,
    /// Pause before each segment (s, ≥ 0). Default 0.2.
    pub pause: f64,
    /// The contacts that slide (point contact without friction, module
    /// [`crate::sliding_contact`]); the other fingers are hard fingers. Default none.
    #[serde(default)]
    pub sliding: Vec<SlidingContact>,
    /// Step, gains and tolerances of the CLIK (flattened into the same serde map).
    #[serde(flatten)]
    pub clik: HandClikParams,
}

impl HandScenarioParams {
    fn preset(object: HandObject, n_fingers: usize) -> Self {
        let fingers: &[&str] = match n_fingers {
            5.. => &["thumb", "index", "middle", "ring", "little"],
            4 => &["thumb", "index", "ring", "little"],
            _ => &["thumb", "index", "little"],
        };
        Self {
            object,
            fingers: fingers.iter().map(|s| s.to_string()).collect(),
            object_position: [0.01, 0.07, 0.10],
            translation: [0.0, 0.01, -0.01],
            rotations: vec![
                ObjectRotation {
                    axis: [1.0, 0.0, 0.0],
                    angle: 20f64.to_radians(),
                },
                ObjectRotation {
                    axis: [0.0, 1.0, 0.0],
                    angle: 20f64.to_radians(),
                },
            ],
            segment_duration: 2.0,
            pause: 0.2,
            sliding: Vec::new(),
            clik: HandClikParams::default(),
        }
    }

    /// A sphere of radius 2.5 cm held by 3 (thumb, index, little), 4 (thumb, index, ring,
    /// little) or 5 fingers; a count below 3 keeps the 3-finger list cut to it, which the
    /// run rejects, as it does more than 5 named fingers.
    pub fn sphere(n_fingers: usize) -> Self {
        let mut p = Self::preset(HandObject::Sphere { radius: 0.025 }, n_fingers);
        p.object_position = [0.0, 0.08, 0.06];
        p.fingers.truncate(n_fingers);
        p
    }

    /// An ellipsoid of semi-axes (3.0, 2.5, 2.2) cm held by 3 to 5 fingers (as
    /// [`HandScenarioParams::sphere`]).
    pub fn ellipsoid(n_fingers: usize) -> Self {
        let mut p = Self::preset(
            HandObject::Ellipsoid {
                semi_axes: [0.030, 0.025, 0.022],
            },
            n_fingers,
        );
        p.object_position = [0.0, 0.08, 0.06];
        p.fingers.truncate(n_fingers);
        p
    }
}

/// One grasping finger of the model.
#[derive(Debug, Clone)]
pub(crate) struct GraspFinger {
    /// Finger index in the hand.
    pub(crate) hand_index: usize,
    /// Hand dof index of each chain joint.
    pub(crate) dofs: Vec<usize>,
    /// First column of the finger's block in `x`.
    pub(crate) offset: usize,
    /// Chain length `n_i`.
    pub(crate) n_joints: usize,
    /// The contact variables at the grasp; the ones the model keeps constant stay so.
    pub(crate) eta: ContactVariables,
    /// The Gauss frame at the grasp's ξ_i (a hard finger's, for the whole motion).
    pub(crate) gauss: GaussFrame,
    /// How the contact slides (`None`: a hard finger).
    pub(crate) slide: Option<ContactSlide>,
}

/// Iterations of the initial-grasp search (Newton on the surface level function).
const GRASP_ITERATIONS: usize = 200;

type Measure = Box<dyn Fn(&DVector<f64>) -> Result<f64, ClikError>>;

/// The model of scenario 2: hand, object, grasp and tasks (build with [`HandScenario::new`]).
pub struct HandScenario {
    /// Step, gains and tolerances of the CLIK.
    pub clik: HandClikParams,
    hand: Hand,
    /// One chart per grasping finger (object frame), `fingers` order.
    charts: Vec<Box<dyn SurfaceChart>>,
    fingers: Vec<GraspFinger>,
    n_vars: usize,
    base_q: Vec<f64>,
    x0: DVector<f64>,
    limits: Vec<JointLimitTask>,
    joint_columns: Vec<(usize, f64, f64)>,
    manipulability: Option<ManipulabilityTask<Measure>>,
    /// The sliding-contact task of each sliding finger, targets on its first chart.
    sliding_tasks: Vec<(usize, SlidingContactTask)>,
    /// Variable weights of the right inverses when a contact slides (`None`: unweighted).
    weights: Option<DVector<f64>>,
    variable_names: Vec<String>,
    task_names: Vec<String>,
    path: ObjectPath,
}

/// Buffers of [`HandScenario::step`]; reuse across steps.
#[derive(Debug, Clone)]
pub struct HandStepWorkspace {
    kin: FingertipKinematics,
    q_full: Vec<f64>,
    ext: Vec<ExtendedFingerJacobian>,
    jac: DMatrix<f64>,
    rhs: DVector<f64>,
    xdot: DVector<f64>,
    est: Vec<Isometry3>,
    offsets: Vec<Vector3>,
    targets: Vec<Isometry3>,
    priority: PriorityWorkspace,
    tasks: Vec<TaskOutput>,
    newton: RightInverse,
    /// Steps since the manipulability task was last evaluated (`None`: never).
    manipulability_age: Option<usize>,
    /// Each finger's current patch, when its contact slides over a reconstructed surface
    /// (`None`: the scenario's chart).
    patches: Vec<Option<QuadricPatch>>,
    /// Each finger's Gauss frame at its contact (object frame), as last evaluated.
    frames: Vec<GaussFrame>,
    /// The sliding-contact task of each sliding finger: `(finger, task)`, targets on the
    /// finger's current chart.
    sliding: Vec<(usize, SlidingContactTask)>,
}

/// What one step did (state *before* the step).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HandStepReport {
    /// Largest `‖e_oi‖` over the fingers (m and dimensionless combined).
    pub pose_error: f64,
    /// Activation of every task, [`HandScenario::task_names`] order (0 when off).
    pub activations: Vec<f64>,
    /// Newton iterations of the re-closure.
    pub closure_iterations: usize,
    /// The patch re-fits the step made (sliding contacts on a reconstructed surface).
    pub refits: Vec<PatchRefit>,
}

/// Per-instant observation (one CSV row).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HandHistoryRow {
    /// Time (s).
    pub t: f64,
    /// Largest `‖e_oi‖` over the fingers.
    pub pose_error: f64,
    /// The variables, [`HandScenario::variable_names`] order (rad; a sliding contact's `xi_*`
    /// in its current chart's units, re-expressed — so jumping — at each patch re-fit).
    pub x: Vec<f64>,
    /// Task activations, [`HandScenario::task_names`] order.
    pub activations: Vec<f64>,
    /// Smallest distance of a finger joint to its nearest limit (rad; < 0 when violated).
    pub min_limit_margin: f64,
    /// Largest closed-chain residual `‖closure_residual‖∞` of the fingers with respect to the
    /// object pose seen by the first finger (m, rad).
    pub closure_residual: f64,
    /// The object pose seen through the first finger (palm frame, m).
    pub object_pose: Isometry3,
    /// Each finger's contact point on its chart (object frame, m).
    pub contact_points: Vec<[f64; 3]>,
    /// The outward unit normal there (object frame).
    pub contact_normals: Vec<[f64; 3]>,
}

/// A run's history with its column names.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct HandHistory {
    /// Variable names (CSV columns).
    pub variable_names: Vec<String>,
    /// Task names (CSV columns `h_<name>`).
    pub task_names: Vec<String>,
    /// Rows, one per step plus the final state.
    pub rows: Vec<HandHistoryRow>,
    /// Every patch re-fit of a sliding contact, in time order.
    pub refits: Vec<PatchRefit>,
}

impl HandHistory {
    /// Writes the CSV: `t, pose_error, <variables>, h_<task>…, min_limit_margin,
    /// closure_residual`.
    pub fn write_csv(&self, w: &mut impl Write) -> Result<(), ScenarioError> {
        write!(w, "t,pose_error")?;
        for n in &self.variable_names {
            write!(w, ",{n}")?;
        }
        for n in &self.task_names {
            write!(w, ",h_{n}")?;
        }
        writeln!(w, ",min_limit_margin,closure_residual")?;
        for r in &self.rows {
            write!(w, "{},{:e}", r.t, r.pose_error)?;
            for v in &r.x {
                write!(w, ",{v}")?;
            }
            for v in &r.activations {
                write!(w, ",{v}")?;
            }
            writeln!(w, ",{},{:e}", r.min_limit_margin, r.closure_residual)?;
        }
        Ok(())
    }
}

/// Tracking and limit figures of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct HandRunSummary {
    /// Largest pose error over the run.
    pub max_pose_error: f64,
    /// Pose error at the end.
    pub final_pose_error: f64,
    /// Largest closed-chain residual (m, rad).
    pub max_closure_residual: f64,
    /// Whether every finger joint stayed within its limits throughout.
    pub joint_limits_held: bool,
    /// Smallest joint-limit margin over the run (rad).
    pub min_limit_margin: f64,
    /// Largest activation of any joint-limit task.
    pub max_limit_activation: f64,
    /// Integration steps.
    pub steps: usize,
}

/// The serde summary of [`run_hand_scenario`]: the with-tasks figures at the top level, and
/// both runs.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct HandScenarioSummary {
    /// With tasks: largest pose error.
    pub max_pose_error: f64,
    /// With tasks: final pose error.
    pub final_pose_error: f64,
    /// With tasks: largest closure residual.
    pub max_closure_residual: f64,
    /// With tasks: whether the limits held.
    pub joint_limits_held: bool,
    /// With tasks: smallest limit margin (rad).
    pub min_limit_margin: f64,
    /// With the secondary tasks.
    pub with_tasks: HandRunSummary,
    /// Without them (primary task only).
    pub without_tasks: HandRunSummary,
    /// Largest difference of the pose error between the two runs.
    pub max_pose_error_difference: f64,
}

/// Both runs and their summary.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct HandScenarioRun {
    /// With the secondary tasks.
    pub with_tasks: HandHistory,
    /// Without them.
    pub without_tasks: HandHistory,
    /// Summary.
    pub summary: HandScenarioSummary,
}

fn iso(r: &Matrix3, p: &Vector3) -> Isometry3 {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    Isometry3::from_parts(Translation3::from(*p), q)
}

impl HandScenario {
    /// Validates the parameters, loads the DEXMART-like hand and finds the initial grasp
    /// ([`HandScenario::with_hand`] with `hand_model::DEXMART_LIKE_URDF`).
    pub fn new(params: HandScenarioParams) -> Result<Self, ScenarioError> {
        let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default())?;
        Self::with_hand(hand, params)
    }

    /// The scenario with any hand: `params.fingers` name fingers of `hand`, each with any
    /// number of independent (non-mimic) joints; validates the parameters and finds the
    /// initial grasp.
    pub fn with_hand(hand: Hand, params: HandScenarioParams) -> Result<Self, ScenarioError> {
        params.validate()?;
        let start = Isometry3::from_parts(
            Translation3::from(Vector3::from(params.object_position)),
            UnitQuaternion::identity(),
        );
        let path = ObjectPath::new(start, &params.motion())?;
        let charts = params
            .fingers
            .iter()
            .map(|_| params.object.chart())
            .collect::<Result<Vec<_>, _>>()?;
        for slide in &params.sliding {
            if !params.fingers.contains(&slide.finger) {
                return Err(ScenarioError::Finger {
                    finger: slide.finger.clone(),
                    reason: "a sliding contact of a finger that does not grasp".into(),
                });
            }
            if slide
                .target
                .is_some_and(|t| t.iter().any(|v| !v.is_finite()))
            {
                return Err(ScenarioError::NonFinite {
                    what: "sliding-contact target",
                });
            }
        }
        let slides = params
            .fingers
            .iter()
            .map(|f| {
                params
                    .sliding
                    .iter()
                    .find(|s| &s.finger == f)
                    .map(|s| ContactSlide {
                        target: s.target.map(Point3::from),
                        patches: None,
                    })
            })
            .collect();
        let mut layout = FingerLayout::new(&hand, &params.fingers, &charts, slides)?;
        let (q, x0) = initial_grasp(&hand, &params, &charts, &mut layout.fingers, layout.n_vars)?;
        Self::assemble(hand, params.clik, charts, layout, q, x0, path)
    }

    /// The scenario from its parts: the limit and manipulability tasks of `clik` around the
    /// grasp `(q, x0)` of `layout`'s fingers on `charts`, moving along `path`.
    pub(crate) fn assemble(
        hand: Hand,
        clik: HandClikParams,
        charts: Vec<Box<dyn SurfaceChart>>,
        layout: FingerLayout,
        q: Vec<f64>,
        x0: DVector<f64>,
        path: ObjectPath,
    ) -> Result<Self, ScenarioError> {
        let FingerLayout {
            fingers,
            n_vars,
            variable_names,
            joint_columns,
        } = layout;
        let limits = joint_limit_tasks(&clik, &joint_columns, &variable_names)?;
        let task_names = limits.iter().map(|l| l.name.clone()).collect();
        let mut scenario = Self {
            clik,
            hand,
            charts,
            fingers,
            n_vars,
            base_q: q,
            x0,
            limits,
            joint_columns,
            manipulability: None,
            sliding_tasks: Vec::new(),
            weights: None,
            variable_names,
            task_names,
            path,
        };
        if scenario.clik.manipulability_gain > 0.0 {
            let raw = scenario.manipulability_measure();
            let w0 = raw(&scenario.x0)?;
            if w0 <= 1e-18 {
                return Err(ScenarioError::Clik(ClikError::Singular {
                    what: "initial finger position Jacobians (manipulability)",
                    sigma_min: w0,
                    tolerance: 1e-18,
                }));
            }
            let measure: Measure = Box::new(move |x| Ok(raw(x)? / w0));
            scenario.manipulability = Some(ManipulabilityTask {
                name: "manipulability".into(),
                measure,
                target: scenario.clik.manipulability_target,
                gain: scenario.clik.manipulability_gain,
                fd_step: 1e-6,
            });
            scenario.task_names.push("manipulability".into());
        }
        for (i, g) in scenario.fingers.iter().enumerate() {
            let (Some(slide), Some(target)) = (&g.slide, g.slide_target()) else {
                continue;
            };
            // A contact slides by ‖∂c/∂ξ_k‖ m per unit of ξ_k: weighted as a joint turning
            // 1 rad for every `sliding_length` of slide.
            let weights = scenario
                .weights
                .get_or_insert_with(|| DVector::from_element(scenario.n_vars, 1.0));
            for k in 0..2 {
                let speed = g.gauss.dc.column(k).norm();
                weights[g.offset + g.n_joints + k] = (speed / scenario.clik.sliding_length).powi(2);
            }
            let patch = slide.patches.as_ref().map(|p| &p.first);
            let xi = ContactSlide::target_coordinates(&target, &*scenario.charts[i], patch)?;
            let name = format!("slide_{}", scenario.hand.fingers()[g.hand_index].name);
            scenario.task_names.push(name.clone());
            scenario.sliding_tasks.push((
                i,
                SlidingContactTask {
                    name,
                    // ξ are the first passive columns after the joints.
                    indices: vec![g.offset + g.n_joints, g.offset + g.n_joints + 1],
                    targets: vec![xi[0], xi[1]],
                    gain: scenario.clik.sliding_gain,
                    saturation: scenario.clik.sliding_saturation,
                },
            ));
        }
        Ok(scenario)
    }

    /// `x ↦ Σ_i √det(J_P,i J_P,iᵀ)` (m³) over the grasping fingers.
    fn manipulability_measure(&self) -> impl Fn(&DVector<f64>) -> Result<f64, ClikError> + 'static {
        let hand = self.hand.clone();
        let fingers: Vec<(usize, usize, Vec<usize>)> = self
            .fingers
            .iter()
            .map(|g| (g.hand_index, g.offset, g.dofs.clone()))
            .collect();
        let ws = RefCell::new((FingertipKinematics::new(&hand), self.base_q.clone()));
        move |x: &DVector<f64>| {
            let mut guard = ws.borrow_mut();
            let (kin, q) = &mut *guard;
            for (_, off, dofs) in &fingers {
                for (k, &d) in dofs.iter().enumerate() {
                    q[d] = x[off + k];
                }
            }
            hand.fingertip_kinematics(q, kin)
                .map_err(|e| ClikError::Measure(Box::new(e)))?;
            let mut w = 0.0;
            for (f, _, dofs) in &fingers {
                let j = kin.jacobian(*f);
                // The position rows over the finger's own columns, however many joints.
                let jp = j.view((0, 0), (3, dofs.len()));
                let det = (jp * jp.transpose()).determinant();
                w += det.max(0.0).sqrt();
            }
            Ok(w)
        }
    }

    /// Number of variables `Σ (n_i + 3)`.
    pub fn n_variables(&self) -> usize {
        self.n_vars
    }

    /// Rows of the stacked Jacobian (`6 n_f`).
    pub fn n_rows(&self) -> usize {
        6 * self.fingers.len()
    }

    /// Variable names (`x` order): joint names, then `theta_<finger>_<k>` per finger block.
    pub fn variable_names(&self) -> &[String] {
        &self.variable_names
    }

    /// Task names in priority order.
    pub fn task_names(&self) -> &[String] {
        &self.task_names
    }

    /// The initial configuration (the grasp found by [`HandScenario::new`]).
    pub fn initial_configuration(&self) -> &DVector<f64> {
        &self.x0
    }

    /// The hand's full configuration at the initial grasp (`hand-model` dof order): the
    /// grasping fingers' joints of [`HandScenario::initial_configuration`], the others as
    /// they started.
    pub fn hand_configuration(&self) -> &[f64] {
        &self.base_q
    }

    /// The hand's full configuration at state `x`: [`HandScenario::hand_configuration`] with
    /// the grasping fingers' joints of `x`.
    pub fn hand_configuration_at(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut q = self.base_q.clone();
        for g in &self.fingers {
            for (k, &d) in g.dofs.iter().enumerate() {
                q[d] = x[g.offset + k];
            }
        }
        q
    }

    /// The grasping fingers' hand indices, in state-block order.
    pub fn finger_indices(&self) -> Vec<usize> {
        self.fingers.iter().map(|g| g.hand_index).collect()
    }

    /// The chart coordinates ξ_i of each contact at the grasp (a hard finger's for the whole
    /// motion; a sliding contact's move, see [`HandHistoryRow::contact_points`]).
    pub fn contact_coordinates(&self) -> Vec<[f64; 2]> {
        self.fingers
            .iter()
            .map(|g| [g.eta.xi[0], g.eta.xi[1]])
            .collect()
    }

    /// `(x index, lower, upper)` of every finger joint (rad).
    pub fn joint_columns(&self) -> &[(usize, f64, f64)] {
        &self.joint_columns
    }

    /// Total duration of the motion (s).
    pub fn duration(&self) -> f64 {
        self.path.duration()
    }

    /// Number of integration steps of the whole motion.
    pub fn steps(&self) -> usize {
        (self.duration() / self.clik.dt).round() as usize
    }

    /// The object's grasped pose, where its motion starts (palm frame).
    pub fn initial_object_pose(&self) -> Isometry3 {
        *self.path.start()
    }

    /// The desired object pose and twist `[ȯ; ω]` at `t` (palm frame).
    pub fn desired(&self, t: f64) -> (Isometry3, Vector6) {
        self.path.desired(t)
    }

    /// A fresh workspace.
    pub fn workspace(&self) -> HandStepWorkspace {
        let nf = self.fingers.len();
        HandStepWorkspace {
            kin: FingertipKinematics::new(&self.hand),
            q_full: self.base_q.clone(),
            ext: self
                .fingers
                .iter()
                .map(|g| ExtendedFingerJacobian::new(g.n_joints, g.model()))
                .collect(),
            jac: DMatrix::zeros(6 * nf, self.n_vars),
            rhs: DVector::zeros(6 * nf),
            xdot: DVector::zeros(self.n_vars),
            est: vec![Isometry3::identity(); nf],
            offsets: vec![Vector3::zeros(); nf],
            targets: vec![Isometry3::identity(); nf],
            priority: PriorityWorkspace::new(),
            tasks: (0..self.task_names.len())
                .map(|j| {
                    let sliding = j + self.sliding_tasks.len() >= self.task_names.len();
                    TaskOutput::zeros(if sliding { 2 } else { 1 }, self.n_vars)
                })
                .collect(),
            newton: RightInverse::new(6 * nf, self.n_vars),
            manipulability_age: None,
            patches: self
                .fingers
                .iter()
                .map(|g| {
                    g.slide
                        .as_ref()
                        .and_then(|s| s.patches.as_ref().map(|p| p.first))
                })
                .collect(),
            frames: self.fingers.iter().map(|g| g.gauss).collect(),
            sliding: self.sliding_tasks.clone(),
        }
    }

    /// Finger `i`'s current chart: its patch in `patches`, or the scenario's.
    fn chart<'a>(&'a self, i: usize, patches: &'a [Option<QuadricPatch>]) -> &'a dyn SurfaceChart {
        match &patches[i] {
            Some(p) => p,
            None => &*self.charts[i],
        }
    }

    /// FK of the grasping fingers at `x`; fills the object pose seen by each finger, the
    /// contact offsets `r_i = p_f − o_o`, and (if `with_jacobian`) the stacked `J̃`.
    fn evaluate(
        &self,
        x: &DVector<f64>,
        ws: &mut HandStepWorkspace,
        with_jacobian: bool,
    ) -> Result<(), ScenarioError> {
        if x.len() != self.n_vars {
            return Err(ScenarioError::DimensionMismatch {
                what: "hand scenario state",
                expected: self.n_vars,
                got: x.len(),
            });
        }
        for g in &self.fingers {
            for (k, &d) in g.dofs.iter().enumerate() {
                ws.q_full[d] = x[g.offset + k];
            }
        }
        self.hand.fingertip_kinematics(&ws.q_full, &mut ws.kin)?;
        if with_jacobian {
            ws.jac.fill(0.0);
        }
        for (i, g) in self.fingers.iter().enumerate() {
            let eta = g.eta_at(x);
            if g.moves_on_surface() {
                ws.frames[i] = GaussFrame::new(self.chart(i, &ws.patches), &eta.xi)?;
            }
            let frame = &ws.frames[i];
            let r_f = *ws.kin.tip_rotation(g.hand_index);
            let p_f = ws.kin.tip_position(g.hand_index).coords;
            let r_c = r_f * xyz_euler_rotation(&eta.theta);
            let r_o = r_c * frame.rotation.transpose();
            let r = r_o * frame.point.coords;
            ws.offsets[i] = r;
            ws.est[i] = iso(&r_o, &(p_f - r));
            if with_jacobian {
                let contact = ContactJacobians::new(&ws.est[i], frame, &r_f, &eta.theta)?;
                ws.ext[i].update(ws.kin.jacobian(g.hand_index), &contact)?;
                let m = ws.ext[i].matrix();
                ws.jac
                    .view_mut((6 * i, g.offset), (6, g.block()))
                    .copy_from(m);
            }
        }
        Ok(())
    }

    /// The object pose seen through each finger's extended chain at `x`, on the scenario's
    /// charts (a sliding contact's first patch; after a re-fit, the history's `object_pose`).
    pub fn object_poses(&self, x: &DVector<f64>) -> Result<Vec<Isometry3>, ScenarioError> {
        let mut ws = self.workspace();
        self.evaluate(x, &mut ws, false)?;
        Ok(ws.est)
    }

    /// The stacked `J̃` (`6 n_f × n`) and the block-diagonal `Gᵀ` (`6 n_f × 6 n_f`) at `x`:
    /// `J̃ ẋ = Gᵀ [v_o,1; …; v_o,n_f]` with `v_o,i` the twist of the object pose seen by finger
    /// `i` (eq. (4.9)), on the scenario's charts (as [`HandScenario::object_poses`]).
    pub fn stacked_jacobian(
        &self,
        x: &DVector<f64>,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), ScenarioError> {
        let mut ws = self.workspace();
        self.evaluate(x, &mut ws, true)?;
        let nf = self.fingers.len();
        let mut g = DMatrix::zeros(6 * nf, 6 * nf);
        for i in 0..nf {
            let gi = contact_kinematics::grasp_matrix(&ws.offsets[i]).transpose();
            g.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&gi);
        }
        Ok((ws.jac, g))
    }

    /// Writes `G_iᵀ u` (`[u_lin + u_ang × r; u_ang]`) into `rhs` rows `6i..6i+6`.
    fn grasp_transpose_into(rhs: &mut DVector<f64>, i: usize, r: &Vector3, u: &Vector6) {
        let lin = u.fixed_rows::<3>(0) + u.fixed_rows::<3>(3).cross(r);
        for k in 0..3 {
            rhs[6 * i + k] = lin[k];
            rhs[6 * i + 3 + k] = u[3 + k];
        }
    }

    /// One CLIK step at `t` (eq. (4.10), plus eq. (4.13) when `with_tasks`), Euler
    /// integration over `dt` and re-closure. Reports the state *before* the step.
    pub fn step(
        &self,
        x: &mut DVector<f64>,
        t: f64,
        with_tasks: bool,
        ws: &mut HandStepWorkspace,
    ) -> Result<HandStepReport, ScenarioError> {
        let dt = self.clik.dt;
        let k = self.clik.gain;
        let (xd, vd) = self.desired(t);
        self.evaluate(x, ws, true)?;
        let mut report = HandStepReport {
            activations: vec![0.0; self.task_names.len()],
            ..HandStepReport::default()
        };
        for i in 0..self.fingers.len() {
            let e = pose_error(&xd, &ws.est[i]);
            report.pose_error = report.pose_error.max(e.norm());
            let u = vd + e * k;
            Self::grasp_transpose_into(&mut ws.rhs, i, &ws.offsets[i], &u);
            let dp = u.fixed_rows::<3>(0) * dt;
            let dr = UnitQuaternion::from_scaled_axis(u.fixed_rows::<3>(3) * dt);
            let p = ws.est[i].translation.vector + dp;
            ws.targets[i] = Isometry3::from_parts(Translation3::from(p), dr * ws.est[i].rotation);
        }
        if with_tasks {
            // Every active limit task, the most urgent (highest activation) first: the
            // projection gives the earlier tasks priority, and the null space left by the
            // object's motion may hold only a few of them.
            let cap = self.n_vars + 1 - self.n_rows().min(self.n_vars);
            let mut active: Vec<usize> = Vec::new();
            for (j, task) in self.limits.iter().enumerate() {
                task.evaluate(x, &mut ws.tasks[j])?;
                if ws.tasks[j].activation > 0.0 {
                    active.push(j);
                }
            }
            active.sort_by(|&a, &b| {
                ws.tasks[b]
                    .activation
                    .total_cmp(&ws.tasks[a].activation)
                    .then(a.cmp(&b))
            });
            active.truncate(cap);
            if let Some(m) = &self.manipulability {
                let j = self.limits.len();
                if active.len() < cap {
                    match ws.manipulability_age {
                        Some(a) if a + 1 < self.clik.manipulability_period => {
                            ws.manipulability_age = Some(a + 1);
                        }
                        _ => {
                            m.evaluate(x, &mut ws.tasks[j])?;
                            ws.manipulability_age = Some(0);
                        }
                    }
                    active.push(j);
                }
            }
            // Last, each sliding contact's 2-D task (Sec. 4.5 c), while the rows stacked
            // above the newest task (the primary's and every earlier task's) leave it a null
            // space: `m + Σ dim ≤ n`.
            let base = self.task_names.len() - ws.sliding.len();
            let mut stacked = self.n_rows() + active.len();
            for (s, (_, task)) in ws.sliding.iter().enumerate() {
                if stacked > self.n_vars {
                    break;
                }
                task.evaluate(x, &mut ws.tasks[base + s])?;
                active.push(base + s);
                stacked += task.dim();
            }
            let refs: Vec<&TaskOutput> = active.iter().map(|&j| &ws.tasks[j]).collect();
            let info = augmented_projection(
                &ws.jac,
                &ws.rhs,
                &refs,
                self.weights.as_ref(),
                &self.clik.damping,
                &mut ws.priority,
                &mut ws.xdot,
            )?;
            for (a, &j) in active.iter().enumerate() {
                report.activations[j] = info.activations[a];
            }
        } else {
            augmented_projection(
                &ws.jac,
                &ws.rhs,
                &[],
                self.weights.as_ref(),
                &self.clik.damping,
                &mut ws.priority,
                &mut ws.xdot,
            )?;
        }
        x.axpy(dt, &ws.xdot, 1.0);
        report.closure_iterations = reclose(self, x, t, ws, Factorisation::ReuseStep)?;
        report.refits = self.refit_patches(x, t + dt, ws)?;
        if !report.refits.is_empty() {
            // The variables re-expressed on a new patch meet the closure only to the fit
            // difference between the two patches; the step's factorisation has the old
            // patch's columns.
            report.closure_iterations += reclose(self, x, t, ws, Factorisation::Fresh)?;
        }
        Ok(report)
    }

    /// Gives every sliding contact that passed its patch's re-fit radius a new patch
    /// ([`crate::sliding_contact`]) and re-expresses its contact variables in `x` (and its
    /// task's target) on it; `t` is the time of `x` (the step's end).
    fn refit_patches(
        &self,
        x: &mut DVector<f64>,
        t: f64,
        ws: &mut HandStepWorkspace,
    ) -> Result<Vec<PatchRefit>, ScenarioError> {
        let mut refits = Vec::new();
        for (i, g) in self.fingers.iter().enumerate() {
            let (Some(slide), Some(patch)) = (&g.slide, ws.patches[i]) else {
                continue;
            };
            let eta = g.eta_at(x);
            let Some(atlas) = slide.refit_atlas(&patch, &eta.xi) else {
                continue;
            };
            if refits.is_empty() {
                self.evaluate(x, ws, false)?;
            }
            let point = ws.frames[i].point;
            let tip = ws.kin.tip_pose(g.hand_index);
            let name = &self.hand.fingers()[g.hand_index].name;
            let (new, moved, jump) = atlas.refit(name, t, &point, &ws.est[i], &tip, &eta)?;
            g.write_eta(&moved, x);
            ws.patches[i] = Some(new);
            ws.frames[i] = GaussFrame::new(&new, &moved.xi)?;
            if let Some(target) = g.slide_target()
                && let Some((_, task)) = ws.sliding.iter_mut().find(|(f, _)| *f == i)
            {
                let xi = ContactSlide::target_coordinates(&target, &new, Some(&new))?;
                task.targets = vec![xi[0], xi[1]];
            }
            refits.push(PatchRefit {
                t,
                finger: name.clone(),
                contact: point.coords.into(),
                centre: new.origin.coords.into(),
                jump_m: jump,
                rms_residual_m: new.rms_residual,
            });
        }
        Ok(refits)
    }

    /// Smallest distance of a finger joint of `x` to its nearest limit (rad, < 0 if outside).
    pub fn min_limit_margin(&self, x: &DVector<f64>) -> f64 {
        self.joint_columns
            .iter()
            .map(|&(c, lo, up)| (x[c] - lo).min(up - x[c]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest `‖closure_residual‖∞` (contact-kinematics) of every finger with respect to the
    /// object pose seen by the first finger, on the scenario's charts (a sliding contact's
    /// first patch: for a state after a re-fit, the history's `closure_residual`).
    pub fn closure_residual(&self, x: &DVector<f64>) -> Result<f64, ScenarioError> {
        let mut ws = self.workspace();
        self.closure_residual_in(x, &mut ws)
    }

    /// [`HandScenario::closure_residual`] on the charts of `ws`.
    fn closure_residual_in(
        &self,
        x: &DVector<f64>,
        ws: &mut HandStepWorkspace,
    ) -> Result<f64, ScenarioError> {
        self.evaluate(x, ws, false)?;
        let object = ws.est[0];
        let mut worst: f64 = 0.0;
        for (i, g) in self.fingers.iter().enumerate() {
            let tip = ws.kin.tip_pose(g.hand_index);
            let r = closure_residual(self.chart(i, &ws.patches), &object, &tip, &g.eta_at(x))?;
            worst = worst.max(r.amax());
        }
        Ok(worst)
    }

    /// The row of state `x` at `t` on the charts of `ws` (pose error and activations 0: the
    /// step fills them).
    fn observe(
        &self,
        x: &DVector<f64>,
        t: f64,
        ws: &mut HandStepWorkspace,
    ) -> Result<HandHistoryRow, ScenarioError> {
        let closure_residual = self.closure_residual_in(x, ws)?;
        Ok(HandHistoryRow {
            t,
            pose_error: 0.0,
            x: x.iter().copied().collect(),
            activations: vec![0.0; self.task_names.len()],
            min_limit_margin: self.min_limit_margin(x),
            closure_residual,
            object_pose: ws.est[0],
            contact_points: ws.frames.iter().map(|f| f.point.coords.into()).collect(),
            contact_normals: ws.frames.iter().map(|f| f.normal().into()).collect(),
        })
    }

    /// Runs the whole motion from the initial grasp.
    pub fn run(&self, with_tasks: bool) -> Result<HandHistory, ScenarioError> {
        let mut x = self.x0.clone();
        let mut ws = self.workspace();
        let n = self.steps();
        let mut rows = Vec::with_capacity(n + 1);
        let mut refits = Vec::new();
        for k in 0..n {
            let t = k as f64 * self.clik.dt;
            let mut row = self.observe(&x, t, &mut ws)?;
            let rep = self.step(&mut x, t, with_tasks, &mut ws)?;
            row.pose_error = rep.pose_error;
            row.activations = rep.activations;
            refits.extend(rep.refits);
            rows.push(row);
        }
        let t = n as f64 * self.clik.dt;
        let (xd, _) = self.desired(t);
        let mut row = self.observe(&x, t, &mut ws)?;
        row.pose_error = ws
            .est
            .iter()
            .map(|e| pose_error(&xd, e).norm())
            .fold(0.0, f64::max);
        if let Some(last) = rows.last() {
            row.activations = last.activations.clone();
        }
        rows.push(row);
        Ok(HandHistory {
            variable_names: self.variable_names.clone(),
            task_names: self.task_names.clone(),
            rows,
            refits,
        })
    }
}

/// Summarises one history (`n_limit_tasks`: the first task columns that are joint limits).
pub fn summarize_hand(history: &HandHistory, n_limit_tasks: usize) -> HandRunSummary {
    let mut s = HandRunSummary {
        min_limit_margin: f64::INFINITY,
        steps: history.rows.len().saturating_sub(1),
        joint_limits_held: true,
        ..HandRunSummary::default()
    };
    for r in &history.rows {
        s.max_pose_error = s.max_pose_error.max(r.pose_error);
        s.max_closure_residual = s.max_closure_residual.max(r.closure_residual);
        s.min_limit_margin = s.min_limit_margin.min(r.min_limit_margin);
        for &h in r.activations.iter().take(n_limit_tasks) {
            s.max_limit_activation = s.max_limit_activation.max(h);
        }
    }
    s.joint_limits_held = s.min_limit_margin >= 0.0;
    if let Some(r) = history.rows.last() {
        s.final_pose_error = r.pose_error;
    }
    s
}

/// Runs scenario 2 with and without the secondary tasks and summarises both.
pub fn run_hand_scenario(params: &HandScenarioParams) -> Result<HandScenarioRun, ScenarioError> {
    let sc = HandScenario::new(params.clone())?;
    let with_tasks = sc.run(true)?;
    let without_tasks = sc.run(false)?;
    let n_limits = sc.limits.len();
    let w = summarize_hand(&with_tasks, n_limits);
    let wo = summarize_hand(&without_tasks, n_limits);
    let max_pose_error_difference = with_tasks
        .rows
        .iter()
        .zip(&without_tasks.rows)
        .map(|(a, b)| (a.pose_error - b.pose_error).abs())
        .fold(0.0, f64::max);
    Ok(HandScenarioRun {
        summary: HandScenarioSummary {
            max_pose_error: w.max_pose_error,
            final_pose_error: w.final_pose_error,
            max_closure_residual: w.max_closure_residual,
            joint_limits_held: w.joint_limits_held,
            min_limit_margin: w.min_limit_margin,
            with_tasks: w,
            without_tasks: wo,
            max_pose_error_difference,
        },
        with_tasks,
        without_tasks,
    })
}

impl HandScenarioParams {
    /// Checks every parameter: the CLIK's ([`HandClikParams::validate`]), 3 to 5 fingers,
    /// finite positions and translations (the motion is checked when the scenario is built).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.clik.validate()?;
        check_finger_count(self.fingers.len())?;
        for v in self.object_position.iter().chain(&self.translation) {
            if !v.is_finite() {
                return Err(ScenarioError::NonFinite {
                    what: "object position or translation",
                });
            }
        }
        Ok(())
    }

    /// The object's motion: the translation, then each rotation, one quintic segment each.
    pub fn motion(&self) -> ObjectMotion {
        ObjectMotion::Segments {
            translation: self.translation,
            rotations: self.rotations.clone(),
            segment_duration: self.segment_duration,
            pause: self.pause,
        }
    }
}

/// 3 to 5 grasping fingers (two hard fingers leave the object free to turn about the line
/// through their contacts, so the object-pose task of eq. (4.10) could not be tracked).
pub(crate) fn check_finger_count(n: usize) -> Result<(), ScenarioError> {
    if (3..=5).contains(&n) {
        Ok(())
    } else {
        Err(ScenarioError::InvalidParameter {
            name: "fingers (count)",
            value: n as f64,
            expected: "3 to 5 grasping fingers",
        })
    }
}

/// The grasping fingers' blocks of the state `x = (q_1, θ_1, …, q_n, θ_n)`, with each
/// variable's name and each joint column's limits.
pub(crate) struct FingerLayout {
    pub(crate) fingers: Vec<GraspFinger>,
    pub(crate) n_vars: usize,
    variable_names: Vec<String>,
    /// `(column of x, lower, upper)` per finger joint (rad).
    joint_columns: Vec<(usize, f64, f64)>,
}

impl FingerLayout {
    /// The layout of the fingers `names` of `hand`, `slides[i]` saying whether finger i's
    /// contact slides (point contact without friction) or is a hard finger; errors on a name
    /// that is not a finger, a finger listed twice, and a chain joint that is fixed or
    /// coupled (mimic).
    pub(crate) fn new(
        hand: &Hand,
        names: &[String],
        charts: &[Box<dyn SurfaceChart>],
        slides: Vec<Option<ContactSlide>>,
    ) -> Result<Self, ScenarioError> {
        let mut fingers = Vec::new();
        let mut offset = 0;
        let mut variable_names = Vec::new();
        let mut joint_columns = Vec::new();
        for ((i, name), slide) in names.iter().enumerate().zip(slides) {
            let f = hand
                .finger_index(name)
                .ok_or_else(|| ScenarioError::Finger {
                    finger: name.clone(),
                    reason: format!(
                        "not a finger of the hand (it has {})",
                        hand.fingers()
                            .iter()
                            .map(|f| f.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                })?;
            if fingers.iter().any(|g: &GraspFinger| g.hand_index == f) {
                return Err(ScenarioError::Finger {
                    finger: name.clone(),
                    reason: format!("listed twice (position {i} of `fingers`)"),
                });
            }
            let finger = hand.finger(f)?;
            let mut dofs = Vec::new();
            for &j in &finger.joints {
                let joint = &hand.joints()[j];
                let dof = joint.dof.ok_or_else(|| ScenarioError::Finger {
                    finger: name.clone(),
                    reason: format!(
                        "joint `{}` of its chain has no degree of freedom",
                        joint.name
                    ),
                })?;
                if joint.mimic.is_some() {
                    return Err(ScenarioError::Finger {
                        finger: name.clone(),
                        reason: format!(
                            "joint `{}` is coupled (mimic); the scenario needs independent joints",
                            joint.name
                        ),
                    });
                }
                joint_columns.push((offset + dofs.len(), joint.limits.lower, joint.limits.upper));
                variable_names.push(joint.name.clone());
                dofs.push(dof);
            }
            let n_joints = dofs.len();
            let finger = GraspFinger {
                hand_index: f,
                dofs,
                offset,
                n_joints,
                eta: ContactVariables::default(),
                gauss: GaussFrame::new(&*charts[i], &nalgebra::Vector2::zeros())?,
                slide,
            };
            for &v in finger.passive() {
                variable_names.push(match v {
                    0 | 1 => format!("xi_{name}_{}", v + 1),
                    _ => format!("theta_{name}_{}", v - 1),
                });
            }
            offset += finger.block();
            fingers.push(finger);
        }
        Ok(Self {
            fingers,
            n_vars: offset,
            variable_names,
            joint_columns,
        })
    }
}

/// The initial grasp: from the hand's mid configuration, each finger's joints are moved
/// (Newton on the object's level function, steps capped at 0.2 rad, joints kept
/// `joint_limit_full` inside their limits) until its tip touches the surface; the contact
/// closure then gives each finger's contact coordinates ξ_i and angles θ_i. Returns the
/// hand configuration and the state `x0`; errors when a finger cannot reach the object.
fn initial_grasp(
    hand: &Hand,
    params: &HandScenarioParams,
    charts: &[Box<dyn SurfaceChart>],
    fingers: &mut [GraspFinger],
    n_vars: usize,
) -> Result<(Vec<f64>, DVector<f64>), ScenarioError> {
    let centre = Vector3::from(params.object_position);
    let pose0 = Isometry3::from_parts(Translation3::from(centre), UnitQuaternion::identity());
    let mut q = hand.mid_configuration();
    let mut kin = FingertipKinematics::new(hand);
    let margin = params.clik.joint_limit_full;
    let mut x0 = DVector::zeros(n_vars);
    for (g, chart) in fingers.iter_mut().zip(charts) {
        let chart = &**chart;
        let mut residual = f64::INFINITY;
        for _ in 0..GRASP_ITERATIONS {
            hand.fingertip_kinematics(&q, &mut kin)?;
            let p = kin.tip_position(g.hand_index).coords - centre;
            let (f, grad) = params.object.level(&p);
            residual = f.abs();
            if residual <= 1e-13 {
                break;
            }
            let j = kin.jacobian(g.hand_index);
            let row: Vec<f64> = (0..g.n_joints)
                .map(|c| (0..3).map(|r| grad[r] * j[(r, c)]).sum())
                .collect();
            let nn: f64 = row.iter().map(|v| v * v).sum();
            if nn < 1e-24 {
                break;
            }
            let big = row.iter().map(|v| (v * f / nn).abs()).fold(0.0, f64::max);
            let scale = if big > 0.2 { 0.2 / big } else { 1.0 };
            for (c, &d) in g.dofs.iter().enumerate() {
                let l = hand.dof_joint(d).limits;
                let v = q[d] - scale * row[c] * f / nn;
                q[d] = v.clamp(l.lower + margin, l.upper - margin);
            }
        }
        if residual > 1e-9 {
            return Err(ScenarioError::InvalidParameter {
                name: "initial grasp: finger cannot reach the object (surface distance)",
                value: residual,
                expected: "an object within reach of every grasping finger",
            });
        }
        g.close_contact(hand, chart, &pose0, &q, &mut x0)?;
    }
    Ok((q, x0))
}

impl GraspFinger {
    /// The contact model, which says which of `η_i = [ξ_i; θ_i]` are passive joints: a
    /// sliding contact is a point contact without friction (all five), any other a hard
    /// finger (θ_i; kinematically any friction coefficient is the same hard finger).
    pub(crate) fn model(&self) -> ContactModel {
        match self.slide {
            Some(_) => ContactModel::Frictionless,
            None => ContactModel::HardFinger { friction: 1.0 },
        }
    }

    /// Indices into `η = [ξ₁, ξ₂, θ₁, θ₂, θ₃]` of the passive contact variables, in the order
    /// of their columns after the joints.
    pub(crate) fn passive(&self) -> &'static [usize] {
        passive_variables(&self.model())
    }

    /// Columns of the finger's block of `x`: `n_i` joints and the passive contact variables.
    pub(crate) fn block(&self) -> usize {
        self.n_joints + self.passive().len()
    }

    /// Whether ξ_i is a passive joint (the contact moves over the object).
    pub(crate) fn moves_on_surface(&self) -> bool {
        self.passive().first() == Some(&0)
    }

    /// The contact variables at state `x`: the passive ones from `x`, the others constant.
    pub(crate) fn eta_at(&self, x: &DVector<f64>) -> ContactVariables {
        let mut eta = self.eta.to_vector();
        for (k, &v) in self.passive().iter().enumerate() {
            eta[v] = x[self.offset + self.n_joints + k];
        }
        ContactVariables::from_vector(&eta)
    }

    /// A sliding contact's target (object frame): the one given, or where it started.
    pub(crate) fn slide_target(&self) -> Option<Point3> {
        self.slide
            .as_ref()
            .map(|s| s.target.unwrap_or(self.gauss.point))
    }

    /// Writes the passive variables of `eta` into the finger's block of `x`.
    pub(crate) fn write_eta(&self, eta: &ContactVariables, x: &mut DVector<f64>) {
        let v = eta.to_vector();
        for (k, &i) in self.passive().iter().enumerate() {
            x[self.offset + self.n_joints + k] = v[i];
        }
    }

    /// Fixes the contact of a finger whose tip touches `chart` at configuration `q` (the
    /// object at `object_pose`): its `η_i` and Gauss frame from the contact closure, and its
    /// block of the state `x0` (the joints of `q`, then the passive contact variables).
    pub(crate) fn close_contact(
        &mut self,
        hand: &Hand,
        chart: &dyn SurfaceChart,
        object_pose: &Isometry3,
        q: &[f64],
        x0: &mut DVector<f64>,
    ) -> Result<(), ScenarioError> {
        let tip = hand.fingertip_pose(self.hand_index, q)?;
        let (eta, _) = contact_closure(chart, object_pose, &tip, None, &ClosureParams::default())?;
        let gauss = GaussFrame::new(chart, &eta.xi)?;
        self.eta = eta;
        self.gauss = gauss;
        for (k, &d) in self.dofs.iter().enumerate() {
            x0[self.offset + k] = q[d];
        }
        self.write_eta(&eta, x0);
        Ok(())
    }
}

/// One joint-limit task (eq. (4.14)) per finite bound of every finger joint, activating
/// `joint_limit_activation` inside the bound and fully on at `joint_limit_full`.
fn joint_limit_tasks(
    params: &HandClikParams,
    joint_columns: &[(usize, f64, f64)],
    variable_names: &[String],
) -> Result<Vec<JointLimitTask>, ScenarioError> {
    let mut limits = Vec::new();
    let (a, f, k0) = (
        params.joint_limit_activation,
        params.joint_limit_full,
        params.joint_limit_gain,
    );
    for &(col, lo, up) in joint_columns {
        let name = &variable_names[col];
        if up.is_finite() {
            limits.push(JointLimitTask {
                name: format!("upper_{name}"),
                index: col,
                threshold: Threshold {
                    side: BoundSide::Upper,
                    bound: up,
                    activate: up - a,
                    full: up - f,
                    gain: k0,
                },
            });
        }
        if lo.is_finite() {
            limits.push(JointLimitTask {
                name: format!("lower_{name}"),
                index: col,
                threshold: Threshold {
                    side: BoundSide::Lower,
                    bound: lo,
                    activate: lo + a,
                    full: lo + f,
                    gain: k0,
                },
            });
        }
    }
    for l in &limits {
        l.threshold.validate()?;
    }
    Ok(limits)
}

/// Re-closure: chord-Newton on `est_i(x) = target_i` (the pose each contact's estimate was
/// commanded to by the step).
impl ClosureConstraint for HandScenario {
    type Workspace = HandStepWorkspace;

    fn closure_residual(
        &self,
        x: &DVector<f64>,
        ws: &mut HandStepWorkspace,
    ) -> Result<f64, ScenarioError> {
        self.evaluate(x, ws, false)?;
        let mut rn: f64 = 0.0;
        for i in 0..self.fingers.len() {
            let dp = ws.targets[i].translation.vector - ws.est[i].translation.vector;
            let dr = (ws.targets[i].rotation * ws.est[i].rotation.inverse()).scaled_axis();
            let r = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            rn = rn.max(r.amax());
            Self::grasp_transpose_into(&mut ws.rhs, i, &ws.offsets[i], &r);
        }
        Ok(rn)
    }

    fn closure_jacobian(
        &self,
        x: &DVector<f64>,
        ws: &mut HandStepWorkspace,
    ) -> Result<(), ScenarioError> {
        self.evaluate(x, ws, true)
    }

    fn closure_weights(&self) -> Option<&DVector<f64>> {
        self.weights.as_ref()
    }

    fn closure_tolerance(&self) -> f64 {
        self.clik.closure_tolerance
    }

    fn buffers(ws: &mut HandStepWorkspace) -> ReclosureBuffers<'_> {
        ReclosureBuffers {
            jacobian: &ws.jac,
            rhs: &ws.rhs,
            correction: &mut ws.xdot,
            priority: &mut ws.priority,
            fresh: &mut ws.newton,
        }
    }
}
