//! `grasp plan --object MESH --out DIR` or `grasp plan --views CAMERA_FILE --out DIR`: the
//! visual grasp of a mesh or of photos (thesis Sec. 3.1–3.6),
//! parallel (the thesis' approach) or serial, written by [`write_grasp`]. Exit code 3 when
//! the grasp is not accepted.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use grasp_pipeline::grasp_planner::TableIndex;
use grasp_pipeline::{
    FailureFallback, GraspApproach, IndexRefinement, PipelineError, PlannerRule, VisualGraspParams,
    grasp_quality,
};

use grasp_reports::{
    ApproachKind, FeedKind, GraspSource, check_fingers, check_kcm, check_points, check_writable,
    grasp_approach, grip_tolerance, load_hand, pretty_json, write_grasp,
};

use crate::outcome::Outcome;

/// What moves the fingertips in the parallel approach (`--rule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RuleArg {
    /// The force field of eq. (3.2) (the thesis).
    ForceField,
    /// The discretised Mirtich–Canny rule (App. A; Φ_CEI = 15°, Φ_EEGI = 10°; 3 fingers).
    MirtichCanny,
    /// Steepest ascent of Q1 (Table 3.1).
    Q1,
    /// Steepest ascent of Q2 (Table 3.1).
    Q2,
    /// Steepest ascent of Q3 (Table 3.1).
    Q3,
}

/// The index that refines the force field's rest point on the final surface (`--refine`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RefineArg {
    /// Q1 by steepest ascent with 2-ring steps.
    Q1,
    /// Q2 by steepest ascent with 2-ring steps.
    Q2,
    /// Q3 by steepest ascent with 2-ring steps.
    Q3,
    /// The thesis' planner alone (the rest point refined between grid points instead).
    None,
}

/// `--approach`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ApproachArg {
    /// Reconstruction and local planner at once (Sec. 3.1).
    Parallel,
    /// Full reconstruction, then the global search maximising Q3.
    Serial,
}

/// `--feed`: how the parallel planner sees the shrinking surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FeedArg {
    /// The latest snapshot whenever the planner asks (the thesis; timing-dependent).
    FreeRunning,
    /// Every snapshot in order, the reconstruction waiting for the planner (deterministic).
    LockStep,
}

/// `--fallback`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FallbackArg {
    /// The global search for Q3 on the final surface when the parallel grasp fails or is weak.
    GlobalSearch,
    /// No fallback.
    None,
}

/// Arguments of `grasp plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Object mesh (OBJ or STL), placed in its own frame (z up; the table at its lowest z),
    /// seen by the simulated eye-in-hand camera.
    #[arg(long, required_unless_present = "views", conflicts_with = "views")]
    object: Option<PathBuf>,
    /// Photos instead of a mesh: a camera file (TOML: `[camera]` intrinsics or `camera_info =
    /// "…yaml"`, one `[[view]]` per photo with `image`, `position`, `quaternion` [x, y, z, w]
    /// of R_world_camera in the optical frame; world = the table frame, z up, the table at
    /// z = 0; optional `background`, the empty table from the same pose). `grasp views
    /// --save-views DIR` writes one.
    #[arg(long, value_name = "CAMERA_FILE")]
    views: Option<PathBuf>,
    /// With --views: the object masks of a segmentation of your own, one PNG per photo
    /// named after it (`DIR/view_00.png` for `view_00.jpg`), the object bright on a dark
    /// background; used instead of segmenting the photos.
    #[arg(long)]
    mask_dir: Option<PathBuf>,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[arg(long, conflicts_with = "views")]
    fit_size: Option<f64>,
    /// Hand URDF (default: the bundled DEXMART-like hand).
    #[arg(long)]
    hand: Option<PathBuf>,
    /// Number of fingers (3 ..= the hand's; exactly 3 with `--rule mirtich-canny`).
    #[arg(long, default_value_t = 3)]
    fingers: usize,
    /// Gain k_cm of the centre-of-mass term of eq. (3.2) (1: the grasp plane through the
    /// centre of mass; 0: free).
    #[arg(long, default_value_t = 1.0)]
    kcm: f64,
    /// `parallel` (the thesis' approach) or `serial` (full reconstruction, then the global
    /// search maximising Q3).
    #[arg(long, value_enum, default_value_t = ApproachArg::Parallel)]
    approach: ApproachArg,
    /// Snapshot feed of the parallel approach: `free-running` or `lock-step` (deterministic).
    #[arg(long, value_enum, default_value_t = FeedArg::FreeRunning)]
    feed: FeedArg,
    /// What moves the fingertips in the parallel approach: `force-field` (eq. (3.2), the
    /// thesis), `mirtich-canny` (App. A, Φ_CEI = 15°, Φ_EEGI = 10°, three fingers), or
    /// `q1`, `q2`, `q3` (the Table 3.1 index itself by steepest ascent; with --kcm > 0 the
    /// centre of grip stays within 1 cm of the centre of mass).
    #[arg(long, value_enum, default_value_t = RuleArg::ForceField)]
    rule: RuleArg,
    /// With the force field: the index that refines its rest point on the final surface
    /// (`q1`, `q2`, `q3`; steepest ascent with 2-ring steps), or `none` for the thesis'
    /// planner alone (then the rest point is refined between grid points instead).
    #[arg(long, value_enum, default_value_t = RefineArg::Q3)]
    refine: RefineArg,
    /// Parallel approach: when its grasp fails the acceptance test or its planar Q3 is below
    /// 0.3, `global-search` runs the serial approach's global search for Q3 on the final
    /// surface with the same fingers and keeps that grasp if it is accepted and better
    /// (`"fallback"` in grasp.json says so); `none` reports the parallel grasp as it is (the
    /// thesis' parallel approach alone).
    #[arg(long, value_enum, default_value_t = FallbackArg::GlobalSearch)]
    fallback: FallbackArg,
    /// Reticulum points n_s.
    #[arg(long, default_value_t = 1500)]
    points: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

impl RuleArg {
    /// The planner rule.
    pub fn rule(self, k_cm: f64) -> PlannerRule {
        let table = |index| PlannerRule::Table {
            index,
            grip_tolerance: grip_tolerance(k_cm),
        };
        match self {
            RuleArg::ForceField => PlannerRule::ForceField,
            RuleArg::MirtichCanny => PlannerRule::MirtichCanny(grasp_quality::MirtichCannyParams {
                phi_cei_deg: 15.0,
                phi_eegi_deg: 10.0,
            }),
            RuleArg::Q1 => table(TableIndex::MinSingularValue),
            RuleArg::Q2 => table(TableIndex::EllipsoidVolume),
            RuleArg::Q3 => table(TableIndex::Epsilon),
        }
    }
}

impl RefineArg {
    /// The refinement, `None` for the thesis' planner alone.
    pub fn refinement(self, k_cm: f64) -> Option<IndexRefinement> {
        let index = match self {
            RefineArg::None => return None,
            RefineArg::Q1 => TableIndex::MinSingularValue,
            RefineArg::Q2 => TableIndex::EllipsoidVolume,
            RefineArg::Q3 => TableIndex::Epsilon,
        };
        Some(IndexRefinement {
            index,
            grip_tolerance: grip_tolerance(k_cm),
            ..IndexRefinement::default()
        })
    }
}

/// The approach of `--approach` with the feed of `--feed`.
pub fn approach(approach: ApproachArg, feed: FeedArg) -> GraspApproach {
    let approach = match approach {
        ApproachArg::Parallel => ApproachKind::Parallel,
        ApproachArg::Serial => ApproachKind::Serial,
    };
    let feed = match feed {
        FeedArg::FreeRunning => FeedKind::FreeRunning,
        FeedArg::LockStep => FeedKind::LockStep,
    };
    grasp_approach(approach, feed)
}

/// The object of `grasp plan`: a mesh, or photos with their cameras; with what `grasp.json`
/// calls it (the file given).
enum GraspInput {
    Mesh(triangle_mesh::TriangleMesh, String),
    Photos(grasp_pipeline::Acquisition, String),
}

impl GraspInput {
    fn load(args: &PlanArgs) -> Result<Self, PipelineError> {
        if let Some(views) = &args.views {
            let photos = crate::photo_input::photo_acquisition(views, args.mask_dir.as_deref())?;
            return Ok(Self::Photos(photos, views.display().to_string()));
        }
        if args.mask_dir.is_some() {
            return Err(PipelineError::Usage {
                message: "--mask-dir goes with --views (the masks of the photos); a mesh \
                          is segmented from its own renders"
                    .into(),
            });
        }
        let (mesh, object) = crate::checks::load_object(args.object.as_deref(), args.fit_size)?;
        Ok(Self::Mesh(mesh, object.display().to_string()))
    }

    fn source(&self) -> GraspSource<'_> {
        match self {
            Self::Mesh(mesh, _) => GraspSource::Mesh(mesh),
            Self::Photos(photos, _) => GraspSource::Photos(photos),
        }
    }

    fn label(&self) -> &str {
        match self {
            Self::Mesh(_, label) | Self::Photos(_, label) => label,
        }
    }
}

/// Checks the arguments, plans, writes and prints `grasp.json`.
pub fn run(args: &PlanArgs) -> Result<Outcome, PipelineError> {
    let hand = load_hand(args.hand.as_deref())?;
    check_fingers(
        "--fingers",
        args.fingers,
        &hand,
        args.rule == RuleArg::MirtichCanny,
    )?;
    check_kcm("--kcm", args.kcm)?;
    check_points("--points", args.points)?;
    check_writable("--out", &args.out)?;
    let input = GraspInput::load(args)?;
    let mut params = VisualGraspParams {
        fingers: args.fingers,
        approach: approach(args.approach, args.feed),
        rule: args.rule.rule(args.kcm),
        refinement: args.refine.refinement(args.kcm),
        fallback: match args.fallback {
            FallbackArg::GlobalSearch => VisualGraspParams::default().fallback,
            FallbackArg::None => FailureFallback::None,
        },
        ..VisualGraspParams::default()
    };
    params.planner.force_field.k_cm = args.kcm;
    params.reconstruction.recon.n_points = args.points;
    let file = write_grasp(input.source(), &hand, &params, &args.out, input.label())?;
    Ok(Outcome {
        stdout: pretty_json(&file)?,
        rejected: (!file.accepted()).then(|| {
            format!(
                "no accepted grasp ({}/grasp.json): {}",
                args.out.display(),
                file.why()
            )
        }),
    })
}
