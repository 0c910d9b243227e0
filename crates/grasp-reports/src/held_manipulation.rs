//! `grasp manipulate --grasp DIR`: the hand that planned a grasp of a reconstructed object
//! moves that object — the second half of the thesis' system (Ch. 4) on the output of the
//! first.
//!
//! **Model.** The object frame has its origin at the reconstructed surface's centre of mass
//! and `world`'s axes. Each contact gets a chart: a [`QuadricPatch`] (a Monge patch, eq. (4.1)'s
//! `c^o(ξ)`) fitted around the contact to the reconstructed reticulum offset outward by the
//! finger's tip radius — the surface the tip centre, the forward kinematics' tip point, moves
//! on ([`PlannedHold`]). The hand starts at the end of the grasp's trajectory (the floating
//! points, δ_f off the surface), is seated onto the planned touching points
//! ([`clik_scenarios::held_grasp`]) and follows the task with the CLIK of
//! [`clik_scenarios::hand_object`]: the object pose task first (eq. (4.10), `K = 100 I`,
//! 1 kHz), then joint limits and manipulability in the null space (eq. (4.13)). Contacts
//! ([`HoldContacts`]) are hard fingers by default: each keeps its material point ξ, so its
//! patch is fitted once and the contact cannot leave it. Sliding contacts (point contacts
//! without friction, Sec. 4.5 c) leave ξ free as well: the null-space tasks may move a contact
//! over the surface, the lowest-priority sliding-contact task holds it near its planned
//! point, and a contact nearing the edge of its patch gets a new one fitted where it is
//! ([`clik_scenarios::sliding_contact`]; each re-fit is in the report). The report gives each
//! contact's first patch (fit residual, valid radius), its re-fits and how far it slid.
//!
//! **Task** ([`ManipulationTask`], `world` axes, about the object's centre of mass): lift by
//! a height, rotate about an axis, lift then turn, or a sampled path from a file. Each
//! quintic segment lasts [`HeldManipulationParams::segment_duration`] after a pause.
//!
//! **Outcome** (the visual grasp's rules): `ok`, or `failed` with reasons — `grasp_not_accepted`
//! (the folder's grasp failed its own test), `not_held` (a fingertip cannot be seated on its
//! patch, a patch cannot be fitted), `clik_failed` (a step failed: a singular Jacobian, a
//! re-closure that diverged), `contact_left_surface` (a sliding contact slid off the
//! reconstructed surface: the patch fitted where it is lies farther than 1 mm from it),
//! `tracking_lost` (the pose error passed
//! [`ManipulationLimits::pose_error`]: the task leaves the hand's reach), `joint_limit` (a
//! joint passed its limit), `closure_lost`, `object_below_table`.
//!
//! **Files** ([`crate::write_held_manipulation`]): `manipulation.json` ([`HeldManipulationFile`]),
//! `manipulation.csv` (every [`HeldManipulationParams::sample_period`]: object pose desired and
//! reached, contacts, errors, the object's clearance above the table), `joint_trajectory.json`
//! (ROS 2 `JointTrajectory`, the hand's full configuration), the plots `pose_error.png`,
//! `limit_margin.png`, `contact_heights.png` (like Figs. 4.5–4.7), and `manipulation.glb`, the
//! motion as an animated glTF scene (the surface and contacts moving with the object, the hand's
//! links with the joints).

use std::time::Instant;

use clik_scenarios::hand_object::{HandHistory, HandScenario};
use clik_scenarios::held_grasp::{HeldGraspParams, SeatInfo};
use clik_scenarios::sliding_contact::PatchRefit;
use contact_kinematics::{QuadricPatch, QuadricPatchParams};
use grasp_core::{Isometry3, Point3, SurfaceGrid, Vector3};
use grasp_pipeline::{GraspStatus, PipelineError};
use hand_model::Hand;
use serde::Serialize;

use crate::manipulation_task::ManipulationTask;
use crate::planned_grasp_folder::PlannedGraspFolder;
use crate::planned_hold::{HoldContacts, PlannedHold, PlannedHoldError};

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
    /// Hard-finger or sliding contacts. Default hard fingers.
    pub contacts: HoldContacts,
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
            contacts: HoldContacts::default(),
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
    /// Distance of the seated contact's ξ from the patch centre (m).
    pub contact_offset_m: f64,
    /// Whether the seated contact lies outside its patch's valid disc.
    pub left_patch: bool,
    /// How many times a sliding contact got a new patch (0 for a hard finger).
    pub patch_refits: usize,
    /// Largest straight-line distance of the tip centre's point on its chart (the surface
    /// offset by the tip radius) from where it was seated (object frame, m; 0 for a hard
    /// finger).
    pub max_slide_m: f64,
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
    /// How the fingertips held the object.
    pub contact_model: HoldContacts,
    /// Each contact's patch.
    pub contacts: Vec<ContactPatchEntry>,
    /// Every patch re-fit of a sliding contact, in time order.
    pub patch_refits: Vec<PatchRefit>,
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
        contact_model: params.contacts,
        contacts: Vec::new(),
        patch_refits: Vec::new(),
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
    let hold = match PlannedHold::new(folder, hand, &params.patch, params.contacts) {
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
        .motion_in_base(&t_wb, params.segment_duration, params.pause);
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
        Err(e @ clik_scenarios::ScenarioError::ContactLeftSurface { .. }) => {
            file.reasons
                .push(reason("contact_left_surface", e.to_string()));
            return Ok(done(file, Vec::new()));
        }
        Err(e) => {
            file.reasons.push(reason("clik_failed", e.to_string()));
            return Ok(done(file, Vec::new()));
        }
    };
    let run_ms = start.elapsed().as_secs_f64() * 1e3;
    record_slides(&mut file, &history);
    let samples = sample_run(
        &scenario,
        &history,
        &tip_radii,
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

/// Each contact's re-fits and farthest slide (object frame), and the re-fit list.
fn record_slides(file: &mut HeldManipulationFile, history: &HandHistory) {
    if let Some(first) = history.rows.first() {
        for (k, entry) in file.contacts.iter_mut().enumerate() {
            let p0 = Point3::from(first.contact_points[k]);
            entry.max_slide_m = history
                .rows
                .iter()
                .map(|r| (Point3::from(r.contact_points[k]) - p0).norm())
                .fold(0.0, f64::max);
            entry.patch_refits = history
                .refits
                .iter()
                .filter(|r| r.finger == entry.finger)
                .count();
        }
    }
    file.patch_refits = history.refits.clone();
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
                patch_refits: 0,
                max_slide_m: 0.0,
                seat_distance_m: d,
            }
        })
        .collect()
}

/// The rows of `manipulation.csv`: every `sample_period` and the last state.
fn sample_run(
    scenario: &HandScenario,
    history: &HandHistory,
    radii: &[f64],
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
    let mut out = Vec::new();
    for (k, row) in history.rows.iter().enumerate() {
        if k % every != 0 && k != last {
            continue;
        }
        let x = nalgebra::DVector::from_column_slice(&row.x);
        let object = t_wb * row.object_pose;
        // The contact on the object: the tip centre's chart point, one tip radius in.
        let points: Vec<Point3> = row
            .contact_points
            .iter()
            .zip(&row.contact_normals)
            .zip(radii)
            .map(|((p, n), r)| Point3::from(*p) - Vector3::from(*n) * *r)
            .collect();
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
