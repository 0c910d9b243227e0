//! Reading back a `grasp plan` / `grasp run` output folder (docs/conventions.md, File
//! contracts): `grasp.json` (status, fingers, contacts, palm pose, hand, table), the end of
//! `trajectory.json` (the configuration touching the contacts) and `surface.ply` (the
//! reconstructed surface the grasp was planned on).

use std::path::{Path, PathBuf};

use grasp_core::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use grasp_pipeline::PipelineError;
use grasp_pipeline::grasp_planner::trajectory::JointTrajectoryMsg;
use recon::mesh_import::{SurfaceMesh, read_surface_ply};
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct ReasonJson {
    code: String,
    message: String,
}

#[derive(Debug, Deserialize)]
struct ContactJson {
    finger: String,
    position: [f64; 3],
    normal: [f64; 3],
}

#[derive(Debug, Deserialize)]
struct PalmJson {
    translation: [f64; 3],
    quaternion_wxyz: [f64; 4],
}

#[derive(Debug, Deserialize)]
struct GraspJson {
    label: String,
    status: String,
    #[serde(default)]
    reasons: Vec<ReasonJson>,
    #[serde(default)]
    contacts: Vec<ContactJson>,
    center_of_mass: Option<[f64; 3]>,
    palm_pose: Option<PalmJson>,
    hand: Option<String>,
    table_z_m: Option<f64>,
}

/// A planned grasp as its folder holds it. Positions in `world` (m).
#[derive(Debug, Clone)]
pub struct PlannedGraspFolder {
    /// The folder.
    pub dir: PathBuf,
    /// What was grasped (`grasp.json`'s `label`).
    pub label: String,
    /// Whether `grasp.json` says `"status": "ok"`.
    pub accepted: bool,
    /// Its reasons when not (`code: message`).
    pub reasons: Vec<String>,
    /// The hand's name the grasp was planned with.
    pub hand: String,
    /// The grasping fingers with their contact points and the surface's outward unit
    /// normals there, in `grasp.json` order.
    pub contacts: Vec<(String, Point3, Vector3)>,
    /// The reconstructed surface's centre of mass (the object frame's origin).
    pub center_of_mass: Point3,
    /// `T_world_palm` of the grasp.
    pub palm_pose: Isometry3,
    /// The table plane's height (m).
    pub table_z: f64,
    /// `trajectory.json`'s joint names and its last point's positions (the fingertips on
    /// the contacts).
    pub joint_positions: Vec<(String, f64)>,
    /// `surface.ply`.
    pub surface: SurfaceMesh,
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, PipelineError> {
    let text = std::fs::read_to_string(path).map_err(|source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| PipelineError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn missing(path: &Path, what: &str) -> PipelineError {
    PipelineError::Json {
        path: path.to_path_buf(),
        message: format!(
            "no `{what}`: not written by this version of `grasp plan` (plan the grasp again)"
        ),
    }
}

impl PlannedGraspFolder {
    /// The folder `grasp plan` would write for `g`, in memory (`dir` is only its name in
    /// messages): what [`PlannedGraspFolder::load`] would read back, without the files.
    /// Errors when `g` has no trajectory (the hand never reaches the grasp).
    pub fn from_grasp(
        g: &grasp_pipeline::VisualGrasp,
        hand: &hand_model::Hand,
        table_z: f64,
        label: &str,
        dir: &Path,
    ) -> Result<Self, PipelineError> {
        let trajectory = g.trajectory.as_ref().map_err(|e| PipelineError::Usage {
            message: format!("{label}: no trajectory was planned ({e}): nothing to manipulate"),
        })?;
        let last = trajectory
            .positions
            .last()
            .ok_or_else(|| PipelineError::Internal {
                what: format!("{label}: an empty trajectory"),
            })?;
        let com = g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center);
        Ok(Self {
            dir: dir.to_path_buf(),
            label: label.to_string(),
            accepted: g.acceptance.is_ok(),
            reasons: g
                .acceptance
                .reasons
                .iter()
                .map(|r| format!("{}: {}", r.code.as_str(), r.message))
                .collect(),
            hand: hand.name().to_string(),
            contacts: g
                .fingers
                .iter()
                .zip(&g.contacts)
                .map(|(&f, (p, n))| (hand.fingers()[f].name.clone(), *p, n.into_inner()))
                .collect(),
            center_of_mass: com,
            palm_pose: g.palm_pose,
            table_z,
            joint_positions: trajectory
                .joint_names
                .iter()
                .cloned()
                .zip(last.iter().copied())
                .collect(),
            surface: SurfaceMesh {
                grid: g.surface.clone(),
                triangles: g.triangles.clone(),
            },
        })
    }

    /// Reads `dir`. A grasp whose status is `failed` loads with `accepted` false when it has
    /// its files; errors name the file and what is missing or malformed (a folder that is
    /// not a `grasp plan` output, a failed grasp with no planned grasp at all, a
    /// `surface.ply` that is not a reticulum).
    pub fn load(dir: &Path) -> Result<Self, PipelineError> {
        if !dir.is_dir() {
            return Err(PipelineError::Usage {
                message: format!(
                    "--grasp {}: not a folder (give the --out folder of `grasp plan`, or a \
                     grasp_N_fingers folder of `grasp run`)",
                    dir.display()
                ),
            });
        }
        let path = dir.join("grasp.json");
        let g: GraspJson = read_json(&path)?;
        let reasons: Vec<String> = g
            .reasons
            .iter()
            .map(|r| format!("{}: {}", r.code, r.message))
            .collect();
        if g.contacts.is_empty() {
            return Err(PipelineError::Usage {
                message: format!(
                    "{}: no grasp was planned ({}), so there is nothing to manipulate",
                    path.display(),
                    reasons.join("; ")
                ),
            });
        }
        let palm = g.palm_pose.ok_or_else(|| missing(&path, "palm_pose"))?;
        let [w, x, y, z] = palm.quaternion_wxyz;
        let palm_pose = Isometry3::from_parts(
            Translation3::from(grasp_core::Vector3::from(palm.translation)),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        );
        let com = g
            .center_of_mass
            .ok_or_else(|| missing(&path, "center_of_mass"))?;
        let hand = g.hand.ok_or_else(|| missing(&path, "hand"))?;
        let table_z = g.table_z_m.ok_or_else(|| missing(&path, "table_z_m"))?;
        let tpath = dir.join("trajectory.json");
        if !tpath.is_file() {
            return Err(PipelineError::Usage {
                message: format!(
                    "{}: no trajectory was written for this grasp ({}), so the hand never \
                     reaches it and there is nothing to manipulate",
                    tpath.display(),
                    reasons.join("; ")
                ),
            });
        }
        let t: JointTrajectoryMsg = read_json(&tpath)?;
        let last = t.points.last().ok_or_else(|| missing(&tpath, "points"))?;
        if last.positions.len() != t.joint_names.len() {
            return Err(PipelineError::Json {
                path: tpath,
                message: format!(
                    "the last point has {} positions for {} joint names",
                    last.positions.len(),
                    t.joint_names.len()
                ),
            });
        }
        let surface = read_surface_ply(&dir.join("surface.ply"))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            label: g.label,
            accepted: g.status == "ok",
            reasons,
            hand,
            contacts: g
                .contacts
                .into_iter()
                .map(|c| {
                    let n = Vector3::from(c.normal);
                    (c.finger, Point3::from(c.position), n / n.norm().max(1e-300))
                })
                .collect(),
            center_of_mass: Point3::from(com),
            palm_pose,
            table_z,
            joint_positions: t
                .joint_names
                .into_iter()
                .zip(last.positions.iter().copied())
                .collect(),
            surface,
        })
    }
}
