//! `grasp manipulate --grasp DIR`: the hand that planned a grasp of a reconstructed object
//! moves that object — the second half of the thesis' system (Ch. 4) on the output of the
//! first.
//!
//! **Model.** The object frame has its origin at the reconstructed surface's centre of mass
//! and `world`'s axes. Each contact gets a chart: a [`QuadricPatch`] (a Monge patch, eq. (4.1)'s
//! `c^o(ξ)`) fitted to the reconstructed reticulum around the contact point. The hand starts
//! at the end of the grasp's trajectory (its tips on the contacts), is seated on the charts
//! ([`clik_scenarios::held_grasp`]) and follows the task with the CLIK of
//! [`clik_scenarios::hand_object`]: the object pose task first (eq. (4.10), `K = 100 I`,
//! 1 kHz), then joint limits and manipulability in the null space (eq. (4.13)). Contacts are
//! hard fingers: each keeps its material point ξ, so its patch is fitted once and the contact
//! cannot leave it (the report gives each patch's fit residual and ξ's distance from the
//! patch centre beside its valid radius).
//!
//! **Task** ([`ManipulationTask`], `world` axes, about the object's centre of mass): lift by
//! a height, rotate about an axis, lift then turn, or a sampled path from a file. Each
//! quintic segment lasts [`HeldManipulationParams::segment_duration`] after a pause.
//!
//! **Outcome** (the visual grasp's rules): `ok`, or `failed` with reasons — `grasp_not_accepted`
//! (the folder's grasp failed its own test), `not_held` (a fingertip cannot be seated on its
//! patch, a patch cannot be fitted), `clik_failed` (a step failed: a singular Jacobian, a
//! re-closure that diverged), `tracking_lost` (the pose error passed
//! [`ManipulationLimits::pose_error`]: the task leaves the hand's reach), `joint_limit` (a
//! joint passed its limit), `closure_lost`, `object_below_table`.
//!
//! **Files** ([`write_held_manipulation`]): `manipulation.json` ([`HeldManipulationFile`]),
//! `manipulation.csv` (every [`HeldManipulationParams::sample_period`]: object pose desired and
//! reached, contacts, errors, the object's clearance above the table), `joint_trajectory.json`
//! (ROS 2 `JointTrajectory`, the hand's full configuration), the plots `pose_error.png`,
//! `limit_margin.png`, `contact_heights.png` (like Figs. 4.5–4.7), and `manipulation.glb`, the
//! motion as an animated glTF scene (the surface and contacts moving with the object, the hand's
//! links with the joints).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clik_scenarios::hand_object::{
    HandHistory, HandScenario, ObjectMotion, ObjectPoseSample, ObjectRotation,
};
use clik_scenarios::held_grasp::{HeldContact, HeldGrasp, HeldGraspParams, SeatInfo};
use contact_kinematics::{QuadricPatch, QuadricPatchParams, SurfaceChart};
use grasp_core::{Isometry3, Point3, SurfaceGrid, Translation3, UnitQuaternion, Vector3};
use grasp_pipeline::grasp_planner::tip_radius;
use grasp_pipeline::grasp_planner::trajectory::{
    JointTrajectoryMsg, JointTrajectoryPoint, RosDuration, RosHeader, RosTime,
};
use grasp_pipeline::{GraspStatus, PipelineError};
use hand_model::Hand;
use serde::Serialize;

use crate::grasp_scene::{GraspScene, SceneFinger, SceneMotion, write_scene_glb};
use crate::manipulation_report::{io_err, write_summary};
use crate::planned_grasp_folder::PlannedGraspFolder;
use crate::plots::{BLUE_RGB, GREEN_RGB, LineDash, LinePlot, ORANGE_RGB, PlotSeries, RED_RGB};

/// What the object is to do, in `world` (z up), about its centre of mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "task")]
pub enum ManipulationTask {
    /// Raise the object by `height` (m) along world z.
    Lift {
        /// Height (m).
        height: f64,
    },
    /// Turn it by `angle` (rad) about `axis` (world, through the centre of mass).
    Rotate {
        /// Axis (world; normalised on use).
        axis: [f64; 3],
        /// Angle (rad, right-hand rule).
        angle: f64,
    },
    /// Lift, then turn.
    LiftAndTurn {
        /// Height (m).
        height: f64,
        /// Axis (world).
        axis: [f64; 3],
        /// Angle (rad).
        angle: f64,
    },
    /// A sampled path: displacement of the centre and rotation, both in `world`, relative to
    /// the grasped pose (the first sample at t = 0 with none).
    Path {
        /// The samples.
        samples: Vec<ObjectPoseSample>,
    },
}

impl ManipulationTask {
    /// The task's name (`lift`, `rotate`, `lift-and-turn`, `path`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lift { .. } => "lift",
            Self::Rotate { .. } => "rotate",
            Self::LiftAndTurn { .. } => "lift-and-turn",
            Self::Path { .. } => "path",
        }
    }

    /// Reads a path file: CSV with the header `t,x,y,z,qw,qx,qy,qz` (s; the centre's
    /// displacement in m and the rotation as a unit quaternion, both in `world`, relative to
    /// the grasped pose; `#` lines are comments), or JSON, an array of
    /// `{"t": …, "displacement": [x, y, z], "rotation_wxyz": [w, x, y, z]}`. The samples'
    /// rules (first at 0 with no motion, increasing times, unit quaternions) are checked when
    /// the task runs.
    pub fn from_file(path: &Path) -> Result<Self, PipelineError> {
        let text = fs::read_to_string(path).map_err(io_err(path))?;
        let bad = |message: String| PipelineError::Usage {
            message: format!("--task {}: {message}", path.display()),
        };
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let samples: Vec<ObjectPoseSample> = if is_json {
            serde_json::from_str(&text).map_err(|e| PipelineError::Json {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?
        } else {
            let mut lines = text
                .lines()
                .enumerate()
                .map(|(i, l)| (i + 1, l.trim()))
                .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
            let header: Vec<String> = lines
                .next()
                .ok_or_else(|| bad("empty file".into()))?
                .1
                .split(',')
                .map(|s| s.trim().to_ascii_lowercase())
                .collect();
            if header != ["t", "x", "y", "z", "qw", "qx", "qy", "qz"] {
                return Err(bad(format!(
                    "the header is `{}`; a path file starts `t,x,y,z,qw,qx,qy,qz`",
                    header.join(",")
                )));
            }
            lines
                .map(|(n, l)| {
                    let v: Vec<f64> = l
                        .split(',')
                        .map(|s| s.trim().parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(format!("line {n}: {e}")))?;
                    if v.len() != 8 {
                        return Err(bad(format!("line {n} has {} values, not 8", v.len())));
                    }
                    Ok(ObjectPoseSample {
                        t: v[0],
                        displacement: [v[1], v[2], v[3]],
                        rotation_wxyz: [v[4], v[5], v[6], v[7]],
                    })
                })
                .collect::<Result<_, _>>()?
        };
        Ok(Self::Path { samples })
    }

    /// The motion in the hand's base frame (`r_wb`: the base frame's orientation in world).
    fn motion(&self, r_wb: &UnitQuaternion, duration: f64, pause: f64) -> ObjectMotion {
        let to_base = |v: [f64; 3]| {
            let b = r_wb.inverse() * Vector3::from(v);
            [b.x, b.y, b.z]
        };
        let segments =
            |translation: [f64; 3], rotations: Vec<ObjectRotation>| ObjectMotion::Segments {
                translation,
                rotations,
                segment_duration: duration,
                pause,
            };
        match self {
            Self::Lift { height } => segments(to_base([0.0, 0.0, *height]), vec![]),
            Self::Rotate { axis, angle } => segments(
                [0.0; 3],
                vec![ObjectRotation {
                    axis: to_base(*axis),
                    angle: *angle,
                }],
            ),
            Self::LiftAndTurn {
                height,
                axis,
                angle,
            } => segments(
                to_base([0.0, 0.0, *height]),
                vec![ObjectRotation {
                    axis: to_base(*axis),
                    angle: *angle,
                }],
            ),
            Self::Path { samples } => ObjectMotion::Samples(
                samples
                    .iter()
                    .map(|s| {
                        let [w, x, y, z] = s.rotation_wxyz;
                        let q = nalgebra::Quaternion::new(w, x, y, z);
                        let n = q.norm();
                        // Conjugated into the base frame; a non-unit quaternion keeps its
                        // norm so that the motion's check reports it.
                        let b = if n > 0.0 {
                            let u = UnitQuaternion::from_quaternion(q);
                            let r = r_wb.inverse() * u * r_wb;
                            [r.w * n, r.i * n, r.j * n, r.k * n]
                        } else {
                            s.rotation_wxyz
                        };
                        ObjectPoseSample {
                            t: s.t,
                            displacement: to_base(s.displacement),
                            rotation_wxyz: b,
                        }
                    })
                    .collect(),
            ),
        }
    }
}

/// When a manipulation counts as failed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ManipulationLimits {
    /// Largest object pose error `‖e_o‖` (m and the quaternion's vector part combined).
    /// Default 1e-3 (1 mm, or 0.11°); a run that tracks has ~1e-5.
    pub pose_error: f64,
    /// Largest closed-chain residual (m, rad). Default 1e-6.
    pub closure_residual: f64,
    /// How far (m) the object's surface may dip below the table plane. Default 1 mm.
    pub table_clearance: f64,
    /// How far (rad) a joint may pass its limit (the CLIK's limit tasks are soft, and a
    /// planned grasp may start with a joint on its bound). Default 1e-3.
    pub joint_limit: f64,
}

impl Default for ManipulationLimits {
    fn default() -> Self {
        Self {
            pose_error: 1e-3,
            closure_residual: 1e-6,
            table_clearance: 1e-3,
            joint_limit: 1e-3,
        }
    }
}

/// Parameters of [`manipulate_planned_grasp`]. The default task is `grasp run`'s: lift by
/// 5 mm.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldManipulationParams {
    /// The task.
    pub task: ManipulationTask,
    /// Duration of each quintic segment (s). Default 2.
    pub segment_duration: f64,
    /// Pause before each segment (s). Default 0.2.
    pub pause: f64,
    /// Seating and CLIK parameters.
    pub held: HeldGraspParams,
    /// The contact patches' fit.
    pub patch: QuadricPatchParams,
    /// Failure thresholds.
    pub limits: ManipulationLimits,
    /// Time between the rows of `manipulation.csv` and `joint_trajectory.json` (s). Default
    /// 0.01.
    pub sample_period: f64,
}

impl Default for HeldManipulationParams {
    fn default() -> Self {
        Self {
            task: ManipulationTask::Lift { height: 0.005 },
            segment_duration: 2.0,
            pause: 0.2,
            held: HeldGraspParams::default(),
            patch: QuadricPatchParams::default(),
            limits: ManipulationLimits::default(),
            sample_period: 0.01,
        }
    }
}

/// One reason a manipulation failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManipulationReason {
    /// The code (module docs).
    pub code: &'static str,
    /// What failed, with the measured value.
    pub message: String,
}

/// One contact's patch and where the contact sits on it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactPatchEntry {
    /// The finger.
    pub finger: String,
    /// RMS distance of the fitted reticulum points from the patch (m).
    pub patch_rms_residual_m: f64,
    /// Radius of the disc where the patch is valid (m).
    pub patch_radius_m: f64,
    /// Distance of the contact's ξ from the patch centre (m); stays fixed (hard finger).
    pub contact_offset_m: f64,
    /// Whether the contact left its patch (never, for a hard finger that is seated).
    pub left_patch: bool,
    /// How far the planned tip was from the patch before seating (m).
    pub seat_distance_m: f64,
}

/// The figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct HeldManipulationSummary {
    /// Largest object pose error.
    pub max_pose_error: f64,
    /// Pose error at the end.
    pub final_pose_error: f64,
    /// Largest closed-chain residual (m, rad).
    pub max_closure_residual: f64,
    /// Smallest joint-to-limit margin (rad; < 0 when violated).
    pub min_limit_margin: f64,
    /// Lowest point of the object's surface above the table over the run (m).
    pub min_table_clearance_m: f64,
    /// Farthest a contact moved in `world` (m).
    pub max_contact_travel_m: f64,
    /// Integration steps.
    pub steps: usize,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Wall-clock time of the run (ms).
    pub run_ms: f64,
    /// Mean wall-clock time per CLIK step, observation included (µs).
    pub us_per_step: f64,
}

/// The content of `manipulation.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldManipulationFile {
    /// The grasp's label.
    pub label: String,
    /// The grasp folder.
    pub grasp: String,
    /// `ok` or `failed`.
    pub status: GraspStatus,
    /// Why not `ok`.
    pub reasons: Vec<ManipulationReason>,
    /// The task (world frame).
    pub task: ManipulationTask,
    /// The fingers, in the CLIK's block order.
    pub fingers: Vec<String>,
    /// Each contact's patch.
    pub contacts: Vec<ContactPatchEntry>,
    /// The run's figures (absent when the hand could not hold the object).
    pub summary: Option<HeldManipulationSummary>,
    /// The thresholds of `failed`.
    pub limits: ManipulationLimits,
}

/// One row of `manipulation.csv` (world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct ManipulationSample {
    /// Time (s).
    pub t: f64,
    /// The object pose reached (through the first finger's chain).
    pub object: Isometry3,
    /// The desired object pose.
    pub desired: Isometry3,
    /// Pose error `‖e_o‖`, largest over the fingers.
    pub pose_error: f64,
    /// Closed-chain residual.
    pub closure_residual: f64,
    /// Smallest joint-limit margin (rad).
    pub min_limit_margin: f64,
    /// The object's lowest surface point above the table (m), over the points that were above
    /// the table when grasped (the reconstruction extends under it, where no camera sees).
    pub table_clearance: f64,
    /// Each contact's position (m).
    pub contacts: Vec<Point3>,
    /// The hand's full configuration.
    pub q: Vec<f64>,
}

/// A held manipulation's result.
#[derive(Debug, Clone)]
pub struct HeldManipulation {
    /// `manipulation.json`.
    pub file: HeldManipulationFile,
    /// The sampled rows (empty when nothing ran).
    pub samples: Vec<ManipulationSample>,
    /// The hand's joint names (the order of `q`).
    pub joint_names: Vec<String>,
    /// The hand's base link (the frame of `joint_trajectory.json`).
    pub base_frame: String,
    /// What `manipulation.glb` draws besides the motion: the reconstructed surface and the
    /// contacts (`world`), the palm pose.
    pub scene: ManipulationScene,
}

/// The static part of `manipulation.glb` (`world`, m).
#[derive(Debug, Clone, Default)]
pub struct ManipulationScene {
    /// The surface's points.
    pub points: Vec<Point3>,
    /// Its outward normals.
    pub normals: Vec<grasp_core::Unit<Vector3>>,
    /// Its triangles.
    pub triangles: Vec<[usize; 3]>,
    /// The contacts: finger, point, outward unit normal.
    pub contacts: Vec<(String, Point3, grasp_core::Unit<Vector3>)>,
    /// `T_world_palm`.
    pub palm_pose: Isometry3,
}

impl HeldManipulation {
    /// Whether the manipulation succeeded.
    pub fn accepted(&self) -> bool {
        self.file.status == GraspStatus::Ok
    }

    /// Why not, in one line.
    pub fn why(&self) -> String {
        self.file
            .reasons
            .iter()
            .map(|r| format!("{}: {}", r.code, r.message))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

fn reason(code: &'static str, message: impl Into<String>) -> ManipulationReason {
    ManipulationReason {
        code,
        message: message.into(),
    }
}

/// The surface in the object frame (origin at the centre of mass, `world` axes).
fn object_frame_grid(grid: &SurfaceGrid, com: &Point3) -> SurfaceGrid {
    SurfaceGrid {
        points: grid.points.iter().map(|p| Point3::from(p - com)).collect(),
        normals: grid.normals.clone(),
        neighbours: grid.neighbours.clone(),
    }
}

/// Runs `params.task` on the grasp of `folder` with `hand` (the hand it was planned with).
/// Errors only on inputs that do not fit together (a hand other than the grasp's, joint
/// names the hand does not have); a task the hand cannot do is a `failed` result.
pub fn manipulate_planned_grasp(
    folder: &PlannedGraspFolder,
    hand: &Hand,
    params: &HeldManipulationParams,
) -> Result<HeldManipulation, PipelineError> {
    if hand.name() != folder.hand {
        return Err(PipelineError::Usage {
            message: format!(
                "{}: the grasp was planned with the hand `{}`, not `{}`: pass its URDF with --hand",
                folder.dir.display(),
                folder.hand,
                hand.name()
            ),
        });
    }
    if !(params.sample_period.is_finite() && params.sample_period > 0.0) {
        return Err(PipelineError::Usage {
            message: format!("sample period {} s: must be > 0", params.sample_period),
        });
    }
    let names: Vec<String> = hand.joint_names().iter().map(|s| s.to_string()).collect();
    let base_frame = hand.links()[hand.root_link()].name.clone();
    let fingers: Vec<String> = folder.contacts.iter().map(|(f, _, _)| f.clone()).collect();
    let mut file = HeldManipulationFile {
        label: folder.label.clone(),
        grasp: folder.dir.display().to_string(),
        status: GraspStatus::Failed,
        reasons: Vec::new(),
        task: params.task.clone(),
        fingers: fingers.clone(),
        contacts: Vec::new(),
        summary: None,
        limits: params.limits,
    };
    let scene = ManipulationScene {
        points: folder.surface.grid.points.clone(),
        normals: folder.surface.grid.normals.clone(),
        triangles: folder.surface.triangles.clone(),
        contacts: folder
            .contacts
            .iter()
            .map(|(f, p, n)| (f.clone(), *p, grasp_core::Unit::new_normalize(*n)))
            .collect(),
        palm_pose: folder.palm_pose,
    };
    let done = |file: HeldManipulationFile, samples| HeldManipulation {
        file,
        samples,
        joint_names: names.clone(),
        base_frame: base_frame.clone(),
        scene: scene.clone(),
    };
    if !folder.accepted {
        file.reasons.push(reason(
            "grasp_not_accepted",
            format!(
                "the grasp failed its own acceptance test ({})",
                folder.reasons.join("; ")
            ),
        ));
        return Ok(done(file, Vec::new()));
    }
    let hold = match PlannedHold::new(folder, hand, &params.patch) {
        Ok(h) => h,
        Err(PlannedHoldError::Input(e)) => return Err(e),
        Err(PlannedHoldError::Patch(message)) => {
            file.reasons.push(reason("not_held", message));
            return Ok(done(file, Vec::new()));
        }
    };
    let PlannedHold {
        held,
        base_in_world: t_wb,
        patches,
        tip_radii,
        object_grid: grid,
        ..
    } = hold;
    let motion = params
        .task
        .motion(&t_wb.rotation, params.segment_duration, params.pause);
    let (scenario, seat) = match HandScenario::holding(hand.clone(), held, &motion, &params.held) {
        Ok(s) => s,
        Err(e @ clik_scenarios::ScenarioError::InvalidParameter { .. })
        | Err(e @ clik_scenarios::ScenarioError::NonFinite { .. }) => {
            return Err(PipelineError::Usage {
                message: format!("the task: {e}"),
            });
        }
        Err(e) => {
            file.reasons.push(reason("not_held", e.to_string()));
            return Ok(done(file, Vec::new()));
        }
    };
    file.contacts = contact_entries(&fingers, &patches, &scenario, &seat);
    let start = Instant::now();
    let history = match scenario.run(true) {
        Ok(h) => h,
        Err(e) => {
            file.reasons.push(reason("clik_failed", e.to_string()));
            return Ok(done(file, Vec::new()));
        }
    };
    let run_ms = start.elapsed().as_secs_f64() * 1e3;
    let samples = sample_run(
        &scenario,
        &history,
        (&patches, &tip_radii),
        &grid,
        folder.table_z,
        &t_wb,
        params,
    )?;
    let summary = summarize(&scenario, &history, &samples, run_ms);
    file.reasons = judge(&scenario, &history, &samples, &params.limits);
    file.status = if file.reasons.is_empty() {
        GraspStatus::Ok
    } else {
        GraspStatus::Failed
    };
    file.summary = Some(summary);
    Ok(done(file, samples))
}

/// A planned grasp made ready for the CLIK: the [`HeldGrasp`] (configuration at the end of
/// the trajectory, object pose in the hand's base frame, one [`QuadricPatch`] per contact)
/// and the frames around it.
#[derive(Debug)]
pub struct PlannedHold {
    /// The grasp for [`HandScenario::holding`].
    pub held: HeldGrasp,
    /// The hand's base frame in `world`.
    pub base_in_world: Isometry3,
    /// The object frame in `world` (origin at the centre of mass, `world`'s axes).
    pub object_in_world: Isometry3,
    /// Each contact's patch (object frame), `held.contacts` order: fitted to the
    /// reconstructed surface offset outward by the finger's tip radius, the surface its tip
    /// centre (the forward kinematics' tip point) moves on.
    pub patches: Vec<QuadricPatch>,
    /// Each finger's tip radius (m; grasp-planner's [`tip_radius`]).
    pub tip_radii: Vec<f64>,
    /// The reconstructed surface in the object frame.
    pub object_grid: SurfaceGrid,
}

/// Why a [`PlannedHold`] could not be made.
#[derive(Debug)]
pub enum PlannedHoldError {
    /// The folder and the hand do not fit together.
    Input(PipelineError),
    /// No patch could be fitted at a contact (its message).
    Patch(String),
}

impl PlannedHold {
    /// The hold of `folder`'s grasp by `hand` (the hand it was planned with; its joints
    /// named as in `trajectory.json`).
    pub fn new(
        folder: &PlannedGraspFolder,
        hand: &Hand,
        patch: &QuadricPatchParams,
    ) -> Result<Self, PlannedHoldError> {
        let input = PlannedHoldError::Input;
        let names = hand.joint_names();
        let mut q = hand.mid_configuration();
        for (name, value) in &folder.joint_positions {
            let d = names.iter().position(|n| n == name).ok_or_else(|| {
                input(PipelineError::Usage {
                    message: format!(
                        "{}: trajectory joint `{name}` is not a joint of the hand `{}`",
                        folder.dir.display(),
                        hand.name()
                    ),
                })
            })?;
            q[d] = *value;
        }
        let com = folder.center_of_mass;
        let object_in_world =
            Isometry3::from_parts(Translation3::from(com.coords), UnitQuaternion::identity());
        let poses = hand
            .link_poses(&q)
            .map_err(|e| input(PipelineError::from(e)))?;
        let base_in_world = hand.base_in_world(&poses, &folder.palm_pose);
        let object_grid = object_frame_grid(&folder.surface.grid, &com);
        let mut patches = Vec::new();
        let mut tip_radii = Vec::new();
        let mut seats = Vec::new();
        for (finger, p, n) in &folder.contacts {
            // The tip centre moves on the surface offset by the tip radius (the planner's
            // touching point, Sec. 3.5): the patch is fitted to that offset reticulum.
            let f = hand.finger_index(finger).ok_or_else(|| {
                input(PipelineError::Usage {
                    message: format!(
                        "{}: finger `{finger}` is not a finger of the hand `{}`",
                        folder.dir.display(),
                        hand.name()
                    ),
                })
            })?;
            let r = tip_radius(hand, f);
            let offset = SurfaceGrid {
                points: object_grid
                    .points
                    .iter()
                    .zip(&object_grid.normals)
                    .map(|(q, m)| q + m.into_inner() * r)
                    .collect(),
                ..object_grid.clone()
            };
            let seat = Point3::from(p - com) + n * r;
            let patch = QuadricPatch::fit(&offset, &seat, patch).map_err(|e| {
                PlannedHoldError::Patch(format!(
                    "no surface patch can be fitted at the {finger}'s contact: {e}"
                ))
            })?;
            patches.push(patch);
            tip_radii.push(r);
            seats.push(seat);
        }
        let held = HeldGrasp {
            q,
            object_pose: base_in_world.inverse() * object_in_world,
            contacts: folder
                .contacts
                .iter()
                .zip(&patches)
                .zip(&seats)
                .map(|(((f, _, _), p), seat)| HeldContact {
                    finger: f.clone(),
                    chart: Box::new(*p) as Box<dyn SurfaceChart>,
                    contact: Some(*seat),
                })
                .collect(),
        };
        Ok(Self {
            held,
            base_in_world,
            object_in_world,
            patches,
            tip_radii,
            object_grid,
        })
    }
}

impl ManipulationTask {
    /// The task as an [`ObjectMotion`] of the hand's base frame (`base_in_world`: that frame
    /// in `world`), each segment `segment_duration` s after a `pause`.
    pub fn motion_in_base(
        &self,
        base_in_world: &Isometry3,
        segment_duration: f64,
        pause: f64,
    ) -> ObjectMotion {
        self.motion(&base_in_world.rotation, segment_duration, pause)
    }
}

fn contact_entries(
    fingers: &[String],
    patches: &[QuadricPatch],
    scenario: &HandScenario,
    seat: &SeatInfo,
) -> Vec<ContactPatchEntry> {
    fingers
        .iter()
        .zip(patches)
        .zip(scenario.contact_coordinates())
        .zip(&seat.distances)
        .map(|(((f, p), xi), &d)| {
            let offset = xi[0].hypot(xi[1]);
            ContactPatchEntry {
                finger: f.clone(),
                patch_rms_residual_m: p.rms_residual,
                patch_radius_m: p.domain_radius,
                contact_offset_m: offset,
                left_patch: offset > p.domain_radius,
                seat_distance_m: d,
            }
        })
        .collect()
}

/// The rows of `manipulation.csv`: every `sample_period` and the last state.
fn sample_run(
    scenario: &HandScenario,
    history: &HandHistory,
    (patches, radii): (&[QuadricPatch], &[f64]),
    grid: &SurfaceGrid,
    table_z: f64,
    t_wb: &Isometry3,
    params: &HeldManipulationParams,
) -> Result<Vec<ManipulationSample>, PipelineError> {
    let every = ((params.sample_period / params.held.clik.dt).round() as usize).max(1);
    // The surface the cameras saw: a reconstruction extends below the table where no camera
    // sees the object's bottom, and those points are not the object.
    let start = t_wb * scenario.initial_object_pose();
    let seen: Vec<&Point3> = grid
        .points
        .iter()
        .filter(|p| (start * *p).z >= table_z)
        .collect();
    let last = history.rows.len().saturating_sub(1);
    let points: Vec<Point3> = scenario
        .contact_coordinates()
        .iter()
        .zip(patches)
        .zip(radii)
        .map(|((xi, p), r)| {
            // The contact on the object: the tip centre's chart point, one tip radius in.
            contact_kinematics::GaussFrame::new(p, &nalgebra::Vector2::new(xi[0], xi[1]))
                .map(|g| g.point - g.normal() * *r)
        })
        .collect::<Result<_, _>>()
        .map_err(clik_scenarios::ScenarioError::from)?;
    let mut out = Vec::new();
    for (k, row) in history.rows.iter().enumerate() {
        if k % every != 0 && k != last {
            continue;
        }
        let x = nalgebra::DVector::from_column_slice(&row.x);
        let object = t_wb * scenario.object_poses(&x)?[0];
        let desired = t_wb * scenario.desired(row.t).0;
        let lowest = seen
            .iter()
            .map(|p| (object * *p).z)
            .fold(f64::INFINITY, f64::min);
        out.push(ManipulationSample {
            t: row.t,
            object,
            desired,
            pose_error: row.pose_error,
            closure_residual: row.closure_residual,
            min_limit_margin: row.min_limit_margin,
            table_clearance: lowest - table_z,
            contacts: points.iter().map(|c| object * c).collect(),
            q: scenario.hand_configuration_at(&x),
        });
    }
    Ok(out)
}

fn summarize(
    scenario: &HandScenario,
    history: &HandHistory,
    samples: &[ManipulationSample],
    run_ms: f64,
) -> HeldManipulationSummary {
    let mut s = HeldManipulationSummary {
        min_limit_margin: f64::INFINITY,
        min_table_clearance_m: f64::INFINITY,
        steps: scenario.steps(),
        duration_s: scenario.duration(),
        run_ms,
        us_per_step: run_ms * 1e3 / scenario.steps().max(1) as f64,
        ..HeldManipulationSummary::default()
    };
    for r in &history.rows {
        s.max_pose_error = s.max_pose_error.max(r.pose_error);
        s.max_closure_residual = s.max_closure_residual.max(r.closure_residual);
        s.min_limit_margin = s.min_limit_margin.min(r.min_limit_margin);
    }
    s.final_pose_error = history.rows.last().map_or(0.0, |r| r.pose_error);
    if let Some(first) = samples.first() {
        for m in samples {
            s.min_table_clearance_m = s.min_table_clearance_m.min(m.table_clearance);
            for (c, c0) in m.contacts.iter().zip(&first.contacts) {
                s.max_contact_travel_m = s.max_contact_travel_m.max((c - c0).norm());
            }
        }
    }
    s
}

/// The failed checks of a run, first time each happens.
fn judge(
    scenario: &HandScenario,
    history: &HandHistory,
    samples: &[ManipulationSample],
    limits: &ManipulationLimits,
) -> Vec<ManipulationReason> {
    let mut reasons = Vec::new();
    if let Some(r) = history
        .rows
        .iter()
        .find(|r| r.pose_error.is_nan() || r.pose_error > limits.pose_error)
    {
        reasons.push(reason(
            "tracking_lost",
            format!(
                "the object's pose error reached {:.2e} (limit {:.0e}) at t = {:.2} s: the task \
                 leaves the hand's reach",
                r.pose_error, limits.pose_error, r.t
            ),
        ));
    }
    let worst = history
        .rows
        .iter()
        .min_by(|a, b| a.min_limit_margin.total_cmp(&b.min_limit_margin));
    if let Some(r) = worst.filter(|r| r.min_limit_margin < -limits.joint_limit) {
        let (col, _, _) = scenario
            .joint_columns()
            .iter()
            .copied()
            .min_by(|a, b| {
                let m = |&(c, lo, up): &(usize, f64, f64)| (r.x[c] - lo).min(up - r.x[c]);
                m(a).total_cmp(&m(b))
            })
            .unwrap_or((0, 0.0, 0.0));
        reasons.push(reason(
            "joint_limit",
            format!(
                "joint {} passed its limit by {:.3} rad (the most, at t = {:.2} s; the limit \
                 tasks act in the null space of the object's motion and could not hold it)",
                scenario.variable_names()[col],
                -r.min_limit_margin,
                r.t
            ),
        ));
    }
    if let Some(r) = history
        .rows
        .iter()
        .find(|r| r.closure_residual.is_nan() || r.closure_residual > limits.closure_residual)
    {
        reasons.push(reason(
            "closure_lost",
            format!(
                "the fingers' chains opened by {:.2e} (limit {:.0e}) at t = {:.2} s",
                r.closure_residual, limits.closure_residual, r.t
            ),
        ));
    }
    let lowest = samples
        .iter()
        .min_by(|a, b| a.table_clearance.total_cmp(&b.table_clearance));
    if let Some(m) = lowest.filter(|m| m.table_clearance < -limits.table_clearance) {
        reasons.push(reason(
            "object_below_table",
            format!(
                "the object would go {:.1} mm into the table (the most, at t = {:.2} s; lift it \
                 first)",
                -m.table_clearance * 1e3,
                m.t
            ),
        ));
    }
    reasons
}

fn pose_columns(w: &mut impl Write, p: &Isometry3) -> std::io::Result<()> {
    let t = p.translation.vector;
    let r = p.rotation;
    write!(
        w,
        ",{},{},{},{},{},{},{}",
        t.x, t.y, t.z, r.w, r.i, r.j, r.k
    )
}

fn write_samples_csv(run: &HeldManipulation, path: &Path) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(fs::File::create(path)?);
    writeln!(
        w,
        "# world frame (m; quaternions w,x,y,z); object = reached through the first finger's chain"
    )?;
    write!(
        w,
        "t,pose_error,closure_residual,min_limit_margin,table_clearance,\
         object_x,object_y,object_z,object_qw,object_qx,object_qy,object_qz,\
         desired_x,desired_y,desired_z,desired_qw,desired_qx,desired_qy,desired_qz"
    )?;
    for f in &run.file.fingers {
        write!(w, ",contact_{f}_x,contact_{f}_y,contact_{f}_z")?;
    }
    writeln!(w)?;
    for s in &run.samples {
        write!(
            w,
            "{},{:e},{:e},{},{}",
            s.t, s.pose_error, s.closure_residual, s.min_limit_margin, s.table_clearance
        )?;
        pose_columns(&mut w, &s.object)?;
        pose_columns(&mut w, &s.desired)?;
        for c in &s.contacts {
            write!(w, ",{},{},{}", c.x, c.y, c.z)?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// The sampled configurations as a ROS 2 `JointTrajectory` (velocities by central
/// differences, zero at both ends).
pub fn manipulation_joint_trajectory(run: &HeldManipulation) -> JointTrajectoryMsg {
    let n = run.samples.len();
    let points = (0..n)
        .map(|k| {
            let s = &run.samples[k];
            let velocities = if k == 0 || k + 1 == n {
                vec![0.0; s.q.len()]
            } else {
                let (a, b) = (&run.samples[k - 1], &run.samples[k + 1]);
                a.q.iter()
                    .zip(&b.q)
                    .map(|(qa, qb)| (qb - qa) / (b.t - a.t))
                    .collect()
            };
            JointTrajectoryPoint {
                positions: s.q.clone(),
                velocities,
                accelerations: Vec::new(),
                effort: Vec::new(),
                time_from_start: RosDuration::from_secs_f64(s.t),
            }
        })
        .collect();
    JointTrajectoryMsg {
        header: RosHeader {
            stamp: RosTime::default(),
            frame_id: run.base_frame.clone(),
        },
        joint_names: run.joint_names.clone(),
        points,
    }
}

const PLOT_SIZE: (u32, u32) = (900, 500);
const COLOURS: [(u8, u8, u8); 4] = [BLUE_RGB, ORANGE_RGB, GREEN_RGB, RED_RGB];

/// Writes `manipulation.json` and, when the hand ran, `manipulation.csv`,
/// `joint_trajectory.json`, the plots and `manipulation.glb` into `out` (module docs);
/// returns the files. `hand` is the hand that ran.
pub fn write_held_manipulation(
    run: &HeldManipulation,
    hand: &Hand,
    out: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = Vec::new();
    let path = out.join("manipulation.json");
    write_summary(&run.file, &path)?;
    files.push(path);
    if run.samples.is_empty() {
        return Ok(files);
    }
    let path = out.join("manipulation.csv");
    write_samples_csv(run, &path).map_err(io_err(&path))?;
    files.push(path);
    let path = out.join("joint_trajectory.json");
    write_summary(&manipulation_joint_trajectory(run), &path)?;
    files.push(path);
    let series = |label: &str, rgb, f: &dyn Fn(&ManipulationSample) -> f64| PlotSeries {
        label: label.into(),
        points: run.samples.iter().map(|s| (s.t, f(s))).collect(),
        rgb,
        dash: LineDash::Solid,
    };
    let title = &run.file.label;
    let plots = [
        (
            "pose_error.png",
            LinePlot {
                title: format!("{title}: object pose error"),
                x_label: "t (s)".into(),
                y_label: "max ‖e_oi‖ (m, rad)".into(),
                series: vec![series("pose error", BLUE_RGB, &|s| s.pose_error)],
                reference_lines: vec![],
            },
        ),
        (
            "limit_margin.png",
            LinePlot {
                title: format!("{title}: smallest joint-limit margin"),
                x_label: "t (s)".into(),
                y_label: "margin (rad)".into(),
                series: vec![series("with tasks", BLUE_RGB, &|s| s.min_limit_margin)],
                reference_lines: vec![(0.0, "limit".into())],
            },
        ),
        (
            "contact_heights.png",
            LinePlot {
                title: format!("{title}: contact heights"),
                x_label: "t (s)".into(),
                y_label: "z (m, world)".into(),
                series: run
                    .file
                    .fingers
                    .iter()
                    .enumerate()
                    .map(|(i, f)| series(f, COLOURS[i % COLOURS.len()], &|s| s.contacts[i].z))
                    .collect(),
                reference_lines: vec![],
            },
        ),
    ];
    for (name, plot) in plots {
        let path = out.join(name);
        plot.write_png(&path, PLOT_SIZE.0, PLOT_SIZE.1)?;
        files.push(path);
    }
    let path = out.join("manipulation.glb");
    write_manipulation_scene(run, hand, &path)?;
    files.push(path);
    Ok(files)
}

/// `manipulation.glb`: the surface, the contacts and the hand at the start, animated
/// (`crate::grasp_scene`, Motion).
fn write_manipulation_scene(
    run: &HeldManipulation,
    hand: &Hand,
    path: &Path,
) -> Result<(), PipelineError> {
    let start = run.samples[0].object.inverse();
    let motion = SceneMotion {
        times: run.samples.iter().map(|s| s.t).collect(),
        q: run.samples.iter().map(|s| s.q.clone()).collect(),
        object: run.samples.iter().map(|s| s.object * start).collect(),
    };
    let sc = &run.scene;
    let fingers: Vec<SceneFinger> = sc
        .contacts
        .iter()
        .map(|(f, p, n)| SceneFinger {
            name: f.as_str(),
            visits: &[],
            contact: (*p, *n),
            path: &[],
        })
        .collect();
    write_scene_glb(
        &GraspScene {
            surface_points: &sc.points,
            surface_normals: &sc.normals,
            surface_triangles: &sc.triangles,
            fingers: &fingers,
            delta_f: 0.0,
            hand,
            q: &run.samples[0].q,
            palm_pose: sc.palm_pose,
            motion: Some(&motion),
        },
        path,
    )
    .map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}
