//! One object to grasp, as a mesh file and the options of `grasp plan` a dataset varies
//! ([`ObjectGraspRequest`]), and [`plan_object`], which checks it, plans and writes its
//! grasp folder exactly as `grasp plan --object` does. The dataset runner, the Python
//! bindings and the command line share it, so the same request gives the same
//! `grasp.json` whichever way it is asked.

use std::path::{Path, PathBuf};

use grasp_pipeline::grasp_planner::TableIndex;
use grasp_pipeline::{FeedMode, GraspApproach, IndexRefinement, PipelineError, VisualGraspParams};
use serde::{Deserialize, Serialize};

use crate::plan_checks::{
    check_fingers, check_kcm, check_points, check_writable, load_hand, load_object,
};
use crate::planned_grasp_files::{GraspFile, GraspSource, write_grasp};

/// The grasp's approach (`approach` of a request, `--approach` of `grasp plan`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ApproachKind {
    /// Reconstruction and local planner at once (thesis Sec. 3.1).
    #[default]
    Parallel,
    /// The full reconstruction, then the global search maximising Q3.
    Serial,
}

/// How the parallel planner sees the shrinking surface (`feed`, `--feed`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedKind {
    /// The latest snapshot whenever the planner asks (the thesis; timing-dependent).
    #[default]
    FreeRunning,
    /// Every snapshot in order, the reconstruction waiting for the planner (deterministic).
    LockStep,
}

/// The pipeline's approach for `approach` with the snapshot feed `feed` (the serial search
/// maximises Q3; lock-step runs through a FIFO of 4 snapshots).
pub fn grasp_approach(approach: ApproachKind, feed: FeedKind) -> GraspApproach {
    let feed = match feed {
        FeedKind::FreeRunning => FeedMode::FreeRunning,
        FeedKind::LockStep => FeedMode::LockStep { capacity: 4 },
    };
    match approach {
        ApproachKind::Parallel => GraspApproach::Parallel { feed },
        ApproachKind::Serial => GraspApproach::Serial {
            index: TableIndex::Epsilon,
        },
    }
}

/// The grip tolerance of the index-driven rules: 1 cm when the centre of mass is enforced
/// (k_cm > 0), free otherwise.
pub fn grip_tolerance(k_cm: f64) -> Option<f64> {
    (k_cm > 0.0).then_some(0.01)
}

/// One object to grasp: a mesh and the options of `grasp plan` (defaults as there). The
/// JSON form is one line of a dataset manifest; unknown fields are rejected.
///
/// ```
/// let r: grasp_reports::ObjectGraspRequest =
///     serde_json::from_str(r#"{"mesh": "objects/koala.obj", "fit_size": 0.14}"#).unwrap();
/// assert_eq!((r.fingers, r.kcm, r.points), (3, 1.0, 1500));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectGraspRequest {
    /// The object mesh (OBJ or STL) in its own frame, z up; the table lies at its lowest z.
    pub mesh: PathBuf,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_size: Option<f64>,
    /// Hand URDF (default: the bundled DEXMART-like hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<PathBuf>,
    /// Fingers that grasp (3 ..= the hand's; default 3).
    #[serde(default = "default_fingers")]
    pub fingers: usize,
    /// Gain k_cm of eq. (3.2)'s centre-of-mass term (default 1).
    #[serde(default = "default_kcm")]
    pub kcm: f64,
    /// `parallel` (default) or `serial`.
    #[serde(default)]
    pub approach: ApproachKind,
    /// `free-running` (default) or `lock-step`.
    #[serde(default)]
    pub feed: FeedKind,
    /// Reticulum points n_s (default 1500, the thesis').
    #[serde(default = "default_points")]
    pub points: usize,
}

fn default_fingers() -> usize {
    3
}
fn default_kcm() -> f64 {
    1.0
}
fn default_points() -> usize {
    1500
}

impl ObjectGraspRequest {
    /// The request for `mesh` with every option at its default.
    pub fn new(mesh: impl Into<PathBuf>) -> Self {
        Self {
            mesh: mesh.into(),
            fit_size: None,
            hand: None,
            fingers: default_fingers(),
            kcm: default_kcm(),
            approach: ApproachKind::default(),
            feed: FeedKind::default(),
            points: default_points(),
        }
    }

    /// The pipeline's parameters for this request: `grasp plan`'s defaults (force field
    /// refined by Q3 on the final surface, the global-search fallback) with its fingers,
    /// k_cm, approach, feed and n_s.
    pub fn params(&self) -> VisualGraspParams {
        let mut params = VisualGraspParams {
            fingers: self.fingers,
            approach: grasp_approach(self.approach, self.feed),
            refinement: Some(IndexRefinement {
                index: TableIndex::Epsilon,
                grip_tolerance: grip_tolerance(self.kcm),
                ..IndexRefinement::default()
            }),
            ..VisualGraspParams::default()
        };
        params.planner.force_field.k_cm = self.kcm;
        params.reconstruction.recon.n_points = self.points;
        params
    }
}

/// Checks `request` (points, k_cm, fingers against its hand, `out` writable: each error
/// names the field and the fix, before any work), plans its grasp and writes the grasp
/// folder into `out` as `grasp plan --object` does. A run that finds no accepted grasp is
/// an `Ok` [`GraspFile`] with status `failed` and its reasons; bad input is an `Err`.
pub fn plan_object(request: &ObjectGraspRequest, out: &Path) -> Result<GraspFile, PipelineError> {
    check_points("points", request.points)?;
    check_kcm("kcm", request.kcm)?;
    if let Some(s) = request.fit_size
        && !(s.is_finite() && s > 0.0)
    {
        return Err(PipelineError::Usage {
            message: format!("fit_size {s}: expected a size in metres > 0, e.g. 0.15"),
        });
    }
    let hand = load_hand(request.hand.as_deref())?;
    check_fingers("fingers", request.fingers, &hand, false)?;
    check_writable("out", out)?;
    let mesh = load_object(&request.mesh, request.fit_size)?;
    write_grasp(
        GraspSource::Mesh(&mesh),
        &hand,
        &request.params(),
        out,
        &request.mesh.display().to_string(),
    )
}
