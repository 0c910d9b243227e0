//! The "unseen objects" benchmark: the visual grasp on a set of varied objects nothing was
//! tuned on, several free-running parallel runs each against the serial search on the same
//! object ([`unseen_objects_benchmark`]); the set is the real meshes of
//! `fixtures/third_party` and vision's procedural shapes.
//!
//! Every object is scaled so its largest bounding-box side is [`UNSEEN_SIZE`] (about its own
//! origin) and set on the table at its lowest point, in the pose its file has; the
//! DEXMART-like hand grasps it with 3 fingers and k_cm = 1. Every accepted grasp is then
//! manipulated (`grasp manipulate --grasp`, in memory) by each of [`manipulation_tasks`].

use std::path::Path;

use grasp_planner::TableIndex;
use grasp_reports::{
    HeldManipulationParams, HoldContacts, ManipulationTask, PlannedGraspFolder,
    manipulate_planned_grasp,
};
use hand_model::Hand;
use serde::Serialize;
use triangle_mesh::TriangleMesh;

use grasp_pipeline::{
    FeedMode, GraspApproach, GraspStatus, PipelineError, VisualGrasp, VisualGraspParams,
    visual_grasp,
};
use triangle_mesh::procedural_shapes;

/// Largest bounding-box side (m) every object of the set is scaled to.
pub const UNSEEN_SIZE: f64 = triangle_mesh::PROCEDURAL_OBJECT_SIZE;

/// The whole set: the real meshes of `fixtures/third_party` under `fixtures` (scaled to
/// [`UNSEEN_SIZE`]) and the [`procedural_shapes`].
pub fn unseen_object_set(fixtures: &Path) -> Result<Vec<(String, TriangleMesh)>, PipelineError> {
    let mut set = Vec::new();
    for (name, file) in [
        ("YCB mustard bottle", "ycb_006_mustard_bottle.obj"),
        ("koala", "koala_low_resolution.obj"),
        ("scorpion", "scorpion_low_resolution.obj"),
        ("Demosthenes bust", "demosthenes-low-res.obj"),
        ("toy boat", "boat.obj"),
        ("cube", "cube.obj"),
    ] {
        let mut mesh = TriangleMesh::load(&fixtures.join(file))?;
        mesh.fit_size(UNSEEN_SIZE)?;
        set.push((name.to_string(), mesh));
    }
    set.extend(procedural_shapes()?);
    Ok(set)
}

/// One run of one approach on one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnseenRun {
    /// `ok`, `failed`, or `None` when no grasp was planned at all (the error is in `reason`).
    pub status: Option<GraspStatus>,
    /// Planar Q3 of the grasp (0 without one).
    pub q3: f64,
    /// Total wall-clock ms.
    pub total_ms: f64,
    /// The failed checks' codes or the planning error, empty when accepted.
    pub reason: String,
    /// An accepted run whose contacts an independent [`grasp_quality::QualityRequest`]
    /// (3-D, hard fingers, μ = 0.5, about the surface's centroid) finds not force closure.
    pub false_success: bool,
    /// When the global-search fallback replaced the parallel approach's own failed grasp:
    /// that grasp's acceptance codes (`grasp_pipeline::FallbackUse`).
    pub fallback: Option<String>,
    /// The manipulations of an accepted grasp ([`manipulation_tasks`] order; empty
    /// otherwise).
    pub manipulations: Vec<UnseenManipulation>,
}

/// One manipulation of an accepted grasp (`grasp manipulate --grasp`, in memory).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnseenManipulation {
    /// Whether it succeeded.
    pub ok: bool,
    /// The failed checks' codes, empty when it succeeded.
    pub codes: Vec<&'static str>,
    /// Largest object pose error (NaN when the hand could not hold the object).
    pub max_pose_error: f64,
}

/// The manipulations each accepted grasp of the unseen set is put through: `grasp run`'s
/// 5 mm lift, a 1 cm lift and a 10° turn about the vertical with hard fingers, and the last
/// two again with sliding contacts.
pub fn manipulation_tasks() -> [(&'static str, ManipulationTask, HoldContacts); 5] {
    let turn = ManipulationTask::Rotate {
        axis: [0.0, 0.0, 1.0],
        angle: 10f64.to_radians(),
    };
    let lift = ManipulationTask::Lift { height: 0.01 };
    [
        (
            "lift 5 mm",
            ManipulationTask::Lift { height: 0.005 },
            HoldContacts::HardFinger,
        ),
        ("lift 1 cm", lift.clone(), HoldContacts::HardFinger),
        ("lift 1 cm, sliding", lift, HoldContacts::Sliding),
        ("turn 10°", turn.clone(), HoldContacts::HardFinger),
        ("turn 10°, sliding", turn, HoldContacts::Sliding),
    ]
}

fn manipulate_all(
    g: &VisualGrasp,
    hand: &Hand,
    table_z: f64,
) -> Result<Vec<UnseenManipulation>, PipelineError> {
    let folder = PlannedGraspFolder::from_grasp(g, hand, table_z, "unseen", Path::new("unseen"))?;
    manipulation_tasks()
        .into_iter()
        .map(|(_, task, contacts)| {
            let params = HeldManipulationParams {
                task,
                contacts,
                ..HeldManipulationParams::default()
            };
            let run = manipulate_planned_grasp(&folder, hand, &params)?;
            Ok(UnseenManipulation {
                ok: run.accepted(),
                codes: run.file.reasons.iter().map(|r| r.code).collect(),
                max_pose_error: run.file.summary.map_or(f64::NAN, |s| s.max_pose_error),
            })
        })
        .collect()
}

/// Every run on one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnseenObject {
    /// The object's name.
    pub name: String,
    /// The free-running parallel runs.
    pub parallel: Vec<UnseenRun>,
    /// The serial run.
    pub serial: UnseenRun,
}

impl UnseenObject {
    /// Serial Q3 when the serial grasp was accepted.
    pub fn serial_q3(&self) -> Option<f64> {
        (self.serial.status == Some(GraspStatus::Ok) && self.serial.q3 > 0.0)
            .then_some(self.serial.q3)
    }

    /// Parallel Q3 over serial Q3, run by run (accepted serial grasps only).
    pub fn ratios(&self) -> Vec<f64> {
        self.serial_q3()
            .map(|s| self.parallel.iter().map(|r| r.q3 / s).collect())
            .unwrap_or_default()
    }

    /// `(max − min)` of the parallel runs' Q3 over the serial Q3.
    pub fn spread(&self) -> Option<f64> {
        let s = self.serial_q3()?;
        let (lo, hi) = self
            .parallel
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.q3), hi.max(r.q3))
            });
        Some((hi - lo) / s)
    }
}

/// The 3-D hard-finger force closure of `g`'s contacts through the JSON contract of `grasp
/// quality` (the path a user would check a grasp with).
fn independently_force_closure(g: &VisualGrasp) -> Result<bool, PipelineError> {
    let com = g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center);
    let request = grasp_quality::QualityRequest {
        contacts: g
            .contacts
            .iter()
            .map(|(p, n)| grasp_quality::ContactSpec {
                position: [p.x, p.y, p.z],
                normal: [n.x, n.y, n.z],
            })
            .collect(),
        contact_model: "hard_finger".into(),
        friction: 0.5,
        torsional_friction: 0.0,
        cone_edges: 8,
        center: [com.x, com.y, com.z],
        object_radius: None,
        torque_scale: None,
        planar: false,
        plane_normal: [0.0, 0.0, 1.0],
        linf: false,
    };
    Ok(request
        .evaluate(&mut grasp_quality::QualityWorkspace::new())?
        .force_closure)
}

fn run_once(
    mesh: &TriangleMesh,
    hand: &Hand,
    params: &VisualGraspParams,
) -> Result<UnseenRun, PipelineError> {
    let lo = mesh.bounds().0.z;
    Ok(match visual_grasp(mesh, lo, hand, params) {
        Ok(g) => UnseenRun {
            false_success: g.acceptance.is_ok() && !independently_force_closure(&g)?,
            status: Some(g.acceptance.status),
            q3: g.quality.q3_epsilon,
            total_ms: g.timing_ms.total,
            reason: g
                .acceptance
                .reasons
                .iter()
                .map(|r| r.code.as_str())
                .collect::<Vec<_>>()
                .join(","),
            fallback: g.fallback.as_ref().map(|f| f.rejected.join(",")),
            manipulations: if g.acceptance.is_ok() {
                manipulate_all(&g, hand, lo)?
            } else {
                Vec::new()
            },
        },
        Err(e @ (PipelineError::Stage { .. } | PipelineError::Planner(_))) => UnseenRun {
            status: None,
            q3: 0.0,
            total_ms: f64::NAN,
            reason: e.to_string(),
            false_success: false,
            fallback: None,
            manipulations: Vec::new(),
        },
        Err(e) => return Err(e),
    })
}

/// Runs every object of `set` `runs` times free-running (parallel approach, 3 fingers,
/// k_cm = 1, defaults otherwise) and once serially (global search for Q3), alternating per
/// object. A planning failure is recorded as a run without a grasp; any other error (bad
/// input) ends the benchmark.
pub fn unseen_objects_benchmark(
    set: &[(String, TriangleMesh)],
    hand: &Hand,
    runs: usize,
) -> Result<Vec<UnseenObject>, PipelineError> {
    let parallel = VisualGraspParams {
        fingers: 3,
        approach: GraspApproach::Parallel {
            feed: FeedMode::FreeRunning,
        },
        ..VisualGraspParams::default()
    };
    let serial = VisualGraspParams {
        approach: GraspApproach::Serial {
            index: TableIndex::Epsilon,
        },
        ..parallel.clone()
    };
    let mut out = Vec::with_capacity(set.len());
    for (k, (name, mesh)) in set.iter().enumerate() {
        let serial_run = run_once(mesh, hand, &serial)?;
        let mut par = Vec::with_capacity(runs);
        for _ in 0..runs {
            par.push(run_once(mesh, hand, &parallel)?);
        }
        grasp_pipeline::report_progress("unseen objects", k + 1, set.len());
        out.push(UnseenObject {
            name: name.clone(),
            parallel: par,
            serial: serial_run,
        });
    }
    Ok(out)
}
