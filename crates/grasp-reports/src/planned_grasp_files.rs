//! One planned (or refused) grasp written as files, shared by `grasp plan` and `grasp run`:
//! `grasp.json` ([`GraspFile`]) with its `status` and `reasons` — also when planning found
//! no grasp at all — and, for a planned grasp, `trajectory.json`, `trajectory.csv`,
//! `fingertips.csv`, `surface.ply`, `grasp.png` (like Fig. 3.11) and `scene.glb` (the grasp
//! as a glTF 2.0 scene).

use std::io::BufWriter;
use std::path::Path;

use grasp_pipeline::grasp_core::{Point3, Vector3};
use grasp_pipeline::grasp_planner::{IteratedSearchInfo, SubGridInfo};
use grasp_pipeline::hand_model::Hand;
use grasp_pipeline::recon::mesh_export::write_ply;
use grasp_pipeline::{
    AcceptanceChecks, Acquisition, GraspApproach, GraspIterations, GraspStatus, PipelineError,
    RejectReason, Stage, StageTimings, VisualGrasp, VisualGraspParams, grasp_quality, visual_grasp,
    visual_grasp_from_acquisition,
};
use serde::Serialize;

use crate::oblique_camera::{oblique_photo, oblique_view};
use crate::report_files::{create_file, io_err, pretty_json, save_png, write_text};
use crate::{
    GraspAnnotations, GraspScene, SceneError, SceneFinger, annotate_grasp_picture, grasp_picture,
    write_scene_glb,
};

/// One reason a grasp was not accepted: a failed check's code (docs/conventions.md) or
/// `no_grasp_planned`, and the message with the measured value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReasonEntry {
    /// The check's code.
    pub code: &'static str,
    /// What failed.
    pub message: String,
}

impl From<&RejectReason> for ReasonEntry {
    fn from(r: &RejectReason) -> Self {
        Self {
            code: r.code.as_str(),
            message: r.message.clone(),
        }
    }
}

/// A contact of the grasp: the finger, its position (m) and the surface's outward normal,
/// in `world`.
#[derive(Debug, Clone, Serialize)]
pub struct ContactEntry {
    finger: String,
    position: [f64; 3],
    normal: [f64; 3],
}

/// The grasp's indices (conventions in `conventions`).
#[derive(Debug, Clone, Serialize)]
pub struct QualityEntry {
    /// Q1, the smallest singular value of the planar grasp matrix.
    pub q1_min_singular_value: f64,
    /// Q2, the volume of the planar grasp ellipsoid.
    pub q2_ellipsoid_volume: f64,
    /// Q3, the planar Ferrari–Canny epsilon.
    pub q3_epsilon: f64,
    cei_deg: Option<f64>,
    eegi_deg: Option<f64>,
    conventions: &'static str,
}

const QUALITY_CONVENTIONS: &str = "Q1, Q2: planar frictionless grasp matrix in the contacts' least-squares plane; Q3: planar Ferrari-Canny epsilon, hard fingers, mu = 0.5; torques scaled by 1/rho (rho = largest centre-of-mass-to-contact distance)";

/// The palm's pose in `world`: translation (m) and unit quaternion (w, x, y, z).
#[derive(Debug, Clone, Serialize)]
struct PalmPoseEntry {
    translation: [f64; 3],
    quaternion_wxyz: [f64; 4],
}

/// The reconstruction the grasp was planned on.
#[derive(Debug, Clone, Serialize)]
struct ReconEntry {
    points: usize,
    iterations: usize,
    converged: bool,
}

/// The trajectory's summary, or why there is none.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
enum TrajectoryEntry {
    Written {
        duration_s: f64,
        samples: usize,
        max_ik_residual_m: f64,
        max_tracking_error_m: f64,
        files: [&'static str; 3],
    },
    Failed {
        error: String,
    },
}

/// A planned grasp's details (absent from `grasp.json` when no grasp was planned).
#[derive(Debug, Clone, Serialize)]
pub struct PlannedEntry {
    acceptance: AcceptanceChecks,
    /// The fingers used, by name.
    pub fingers: Vec<String>,
    contacts: Vec<ContactEntry>,
    center_of_mass: [f64; 3],
    /// The indices of the grasp.
    pub quality: QualityEntry,
    palm_pose: PalmPoseEntry,
    /// The hand's name (its URDF's `<robot name>`): `grasp manipulate --grasp` checks it.
    hand: String,
    /// The table plane's height in `world` (m): nothing of the grasp lies below it.
    table_z_m: f64,
    /// Wall-clock ms per stage.
    pub timing_ms: StageTimings,
    iterations: GraspIterations,
    reachable: bool,
    sub_grid: Option<SubGridInfo>,
    iterated_search: Option<IteratedSearchInfo>,
    /// When the parallel approach's own grasp failed the acceptance test and the global
    /// search on the final surface gave this one: the first grasp's codes, its Q3, the time.
    fallback: Option<grasp_pipeline::FallbackUse>,
    recon: ReconEntry,
    trajectory: TrajectoryEntry,
}

/// The content of `grasp.json`.
#[derive(Debug, Clone, Serialize)]
pub struct GraspFile {
    /// What was grasped.
    pub label: String,
    approach: GraspApproach,
    /// `ok` or `failed`.
    pub status: GraspStatus,
    /// Why not `ok` (empty when accepted).
    pub reasons: Vec<ReasonEntry>,
    /// The planned grasp, when one was planned.
    #[serde(flatten)]
    pub planned: Option<PlannedEntry>,
}

impl GraspFile {
    /// Whether the grasp was accepted.
    pub fn accepted(&self) -> bool {
        self.status == GraspStatus::Ok
    }

    /// Why not, in one line (empty when accepted): the reasons' codes and messages.
    pub fn why(&self) -> String {
        self.reasons
            .iter()
            .map(|r| format!("{}: {}", r.code, r.message))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Whether a pipeline error means "the run found no grasp" (exit 3) rather than bad input.
fn is_planning_failure(e: &PipelineError) -> bool {
    match e {
        PipelineError::Planner(_) => true,
        PipelineError::Stage { stage, source } => {
            matches!(stage, Stage::Plan | Stage::Trajectories) || is_planning_failure(source)
        }
        _ => false,
    }
}

/// What a grasp is planned from.
#[derive(Debug, Clone, Copy)]
pub enum GraspSource<'a> {
    /// A mesh, rendered by the simulated eye-in-hand camera, on the table at its lowest point.
    Mesh(&'a grasp_pipeline::triangle_mesh::TriangleMesh),
    /// Photos with their calibrated cameras (`grasp plan --views`), the table at z = 0.
    Photos(&'a Acquisition),
}

/// Plans the grasp of `source` and writes its files into `out`. Input errors are errors; a
/// run that plans no grasp is a [`GraspFile`] with status `failed`.
pub fn write_grasp(
    source: GraspSource<'_>,
    hand: &Hand,
    params: &VisualGraspParams,
    out: &Path,
    label: &str,
) -> Result<GraspFile, PipelineError> {
    let table_z = match source {
        GraspSource::Mesh(mesh) => mesh.bounds().0.z,
        GraspSource::Photos(_) => 0.0,
    };
    let planned = match source {
        GraspSource::Mesh(mesh) => visual_grasp(mesh, table_z, hand, params),
        GraspSource::Photos(acq) => visual_grasp_from_acquisition(acq, table_z, hand, params),
    };
    let g = match planned {
        Ok(g) => g,
        Err(e) if is_planning_failure(&e) => {
            let file = GraspFile {
                label: label.to_string(),
                approach: params.approach,
                status: GraspStatus::Failed,
                reasons: vec![ReasonEntry {
                    code: "no_grasp_planned",
                    message: e.to_string(),
                }],
                planned: None,
            };
            write_text(&out.join("grasp.json"), &pretty_json(&file)?)?;
            return Ok(file);
        }
        Err(e) => return Err(e),
    };
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let file = grasp_file(&g, hand, params, label, table_z);
    write_text(&out.join("grasp.json"), &pretty_json(&file)?)?;
    if let Ok(t) = &g.trajectory {
        t.write_json(BufWriter::new(create_file(&out.join("trajectory.json"))?))?;
        t.write_joint_csv(BufWriter::new(create_file(&out.join("trajectory.csv"))?))?;
        t.write_fingertip_csv(BufWriter::new(create_file(&out.join("fingertips.csv"))?))?;
    }
    write_ply(
        create_file(&out.join("surface.ply"))?,
        &g.surface.points,
        &g.surface.normals,
        &g.triangles,
    )?;
    // The Fig. 3.11 picture: from an oblique camera over a mesh, over the most oblique photo.
    let (cam, view, view_note) = match source {
        GraspSource::Mesh(mesh) => {
            let (cam, view) = oblique_view(
                mesh,
                Vector3::new(0.7, -0.6, 0.8),
                &params.reconstruction.preshape.scene,
            )?;
            let eye = cam.center();
            let note = format!(
                "view from ({:.2}, {:.2}, {:.2}) m toward the object (world, z up)",
                eye.x, eye.y, eye.z
            );
            (cam, view, note)
        }
        GraspSource::Photos(acq) => {
            let k = oblique_photo(&acq.cameras);
            let eye = acq.cameras[k].center();
            let note = format!(
                "photo {k}, camera at ({:.2}, {:.2}, {:.2}) m (world, z up)",
                eye.x, eye.y, eye.z
            );
            (acq.cameras[k], acq.views[k].image.clone(), note)
        }
    };
    let mut picture = grasp_picture(
        &view,
        &cam,
        (&g.surface.points, &g.triangles),
        &g.history,
        &g.contacts,
        params.planner.reach.delta_f,
    );
    let names: Vec<&str> = g
        .fingers
        .iter()
        .map(|&f| hand.fingers()[f].name.as_str())
        .collect();
    annotate_grasp_picture(
        &mut picture,
        &cam,
        &g.contacts,
        &GraspAnnotations {
            finger_names: &names,
            hand_skeleton: &hand_skeleton(hand, &g.q, &g.palm_pose)?,
            scale_at: g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center),
            view: &view_note,
        },
    );
    save_png(&picture, &out.join("grasp.png"))?;
    write_scene(&g, hand, params, &out.join("scene.glb"))?;
    Ok(file)
}

/// The hand at `q` with its palm at `palm_pose`, as `world` segments: each joint's parent
/// link origin to its child's, and each finger's last link to its tip.
fn hand_skeleton(
    hand: &Hand,
    q: &[f64],
    palm_pose: &grasp_pipeline::grasp_core::Isometry3,
) -> Result<Vec<(Point3, Point3)>, PipelineError> {
    let poses = hand.link_poses(q)?;
    let place = hand.base_in_world(&poses, palm_pose);
    let origin = |l: usize| place * Point3::from(poses[l].translation.vector);
    let mut segments: Vec<(Point3, Point3)> = hand
        .joints()
        .iter()
        .map(|j| (origin(j.parent), origin(j.child)))
        .collect();
    for (f, finger) in hand.fingers().iter().enumerate() {
        if let Some(&last) = finger.links.last() {
            let tip = place * Point3::from(hand.fingertip_pose(f, q)?.translation.vector);
            segments.push((origin(last), tip));
        }
    }
    Ok(segments)
}

/// `scene.glb`: the grasp as a glTF 2.0 scene (`grasp_reports::scene_glb`).
fn write_scene(
    g: &VisualGrasp,
    hand: &Hand,
    params: &VisualGraspParams,
    path: &Path,
) -> Result<(), PipelineError> {
    let paths = |f: usize| -> &[grasp_pipeline::grasp_core::Point3] {
        g.trajectory
            .as_ref()
            .ok()
            .and_then(|t| t.fingertips.iter().find(|ft| ft.finger == f))
            .map_or(&[], |ft| ft.positions.as_slice())
    };
    let no_visits = Vec::new();
    let fingers: Vec<SceneFinger> = g
        .fingers
        .iter()
        .enumerate()
        .map(|(k, &f)| SceneFinger {
            name: hand.fingers()[f].name.as_str(),
            visits: g.history.get(k).unwrap_or(&no_visits),
            contact: g.contacts[k],
            path: paths(f),
        })
        .collect();
    write_scene_glb(
        &GraspScene {
            surface_points: &g.surface.points,
            surface_normals: &g.surface.normals,
            surface_triangles: &g.triangles,
            fingers: &fingers,
            delta_f: params.planner.reach.delta_f,
            hand,
            q: &g.q,
            palm_pose: g.palm_pose,
            motion: None,
        },
        path,
    )
    .map_err(|e| match e {
        SceneError::Io { path, source } => PipelineError::Io { path, source },
        SceneError::Hand(e) => PipelineError::Hand(e),
        other => PipelineError::Internal {
            what: format!("the grasp's scene: {other}"),
        },
    })
}

/// The content of `grasp.json` for a planned grasp `g`.
fn grasp_file(
    g: &VisualGrasp,
    hand: &Hand,
    params: &VisualGraspParams,
    label: &str,
    table_z: f64,
) -> GraspFile {
    let com = g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center);
    let (cei_deg, eegi_deg) = if g.contacts.len() == 3 {
        let pos: Vec<_> = g.contacts.iter().map(|c| c.0).collect();
        let nrm: Vec<_> = g.contacts.iter().map(|c| c.1).collect();
        match grasp_quality::evaluate_mirtich_canny(
            &grasp_quality::MirtichCannyParams::default(),
            &pos,
            &nrm,
        ) {
            Ok(e) => (Some(e.cei_deg), Some(e.eegi_deg)),
            Err(_) => (None, None),
        }
    } else {
        (None, None)
    };
    let finger_name = |f: usize| hand.fingers()[f].name.clone();
    let t = g.palm_pose.translation.vector;
    let r = g.palm_pose.rotation;
    GraspFile {
        label: label.to_string(),
        approach: params.approach,
        status: g.acceptance.status,
        reasons: g.acceptance.reasons.iter().map(ReasonEntry::from).collect(),
        planned: Some(PlannedEntry {
            acceptance: g.acceptance.checks,
            fingers: g.fingers.iter().map(|&f| finger_name(f)).collect(),
            contacts: g
                .fingers
                .iter()
                .zip(&g.contacts)
                .map(|(&f, (p, n))| ContactEntry {
                    finger: finger_name(f),
                    position: [p.x, p.y, p.z],
                    normal: [n.x, n.y, n.z],
                })
                .collect(),
            center_of_mass: [com.x, com.y, com.z],
            quality: QualityEntry {
                q1_min_singular_value: g.quality.q1_min_singular_value,
                q2_ellipsoid_volume: g.quality.q2_ellipsoid_volume,
                q3_epsilon: g.quality.q3_epsilon,
                cei_deg,
                eegi_deg,
                conventions: QUALITY_CONVENTIONS,
            },
            palm_pose: PalmPoseEntry {
                translation: [t.x, t.y, t.z],
                quaternion_wxyz: [r.w, r.i, r.j, r.k],
            },
            hand: hand.name().to_string(),
            table_z_m: table_z,
            timing_ms: g.timing_ms.clone(),
            iterations: g.iterations,
            reachable: g.reachable,
            sub_grid: g.sub_grid,
            iterated_search: g.iterated_search,
            fallback: g.fallback.clone(),
            recon: ReconEntry {
                points: g.recon_info.points,
                iterations: g.recon_info.iterations,
                converged: g.recon_info.converged,
            },
            trajectory: match &g.trajectory {
                Ok(t) => TrajectoryEntry::Written {
                    duration_s: t.times.last().copied().unwrap_or(0.0),
                    samples: t.times.len(),
                    max_ik_residual_m: t.info.max_ik_residual,
                    max_tracking_error_m: t.info.max_tracking_error,
                    files: ["trajectory.json", "trajectory.csv", "fingertips.csv"],
                },
                Err(e) => TrajectoryEntry::Failed {
                    error: e.to_string(),
                },
            },
        }),
    }
}
