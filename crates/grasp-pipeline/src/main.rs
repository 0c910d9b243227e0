//! The `grasp` command-line tool.
//!
//! `grasp hand [--urdf FILE] [--q FILE | --zero | --mid]` prints the hand's JSON report
//! (docs/conventions.md, File contracts); without `--urdf` it reports the bundled DEXMART-like hand.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::{
    FeedMode, GraspApproach, PlannerRule, VisualGraspParams, bottle_like_mesh, grasp_picture,
    grasp_planner::TableIndex, grasp_quality, vision, visual_grasp,
};
use grasp_pipeline::{
    HandReport, PipelineError, ViewSummary, VisualPreshapeParams, VisualReconstructionParams,
    carve_hull, check_object_fits, ellipsoid_overlay, fraction_inside, nearest_point_distances,
    point_to_mesh_distances, reticulum_picture, sample_surface, silhouette_picture,
    visual_preshape, visual_reconstruction,
};

/// floatgrasp: visual grasp planning and manipulation with a multi-fingered hand.
#[derive(Debug, Parser)]
#[command(
    name = "grasp",
    version,
    about,
    after_help = "Exit codes: 0 = success (for `plan` and `run`: every grasp accepted); \
                  2 = usage or input error (the message names the fix); 3 = the run found \
                  no accepted grasp (`grasp.json` has \"status\": \"failed\" and its \
                  \"reasons\"; one line on stderr says why)."
)]
struct Cli {
    /// Without a subcommand, `grasp` runs the main job (`grasp run`).
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load a hand and print fingers, joints, limits, fingertip poses and Jacobians as JSON.
    Hand(HandArgs),
    /// Render the acquisition views of a mesh, segment them and preshape the ellipsoid
    /// (thesis Sec. 3.2); writes pictures and `preshape.json` into `--out`.
    Views(ViewsArgs),
    /// Render the views of a mesh, preshape, and shrink the elastic reticulum onto the
    /// visual hull (thesis Sec. 3.3); writes `surface.ply`, `surface.obj`, `report.json` and
    /// pictures into `--out`.
    Reconstruct(ReconstructArgs),
    /// The visual grasp of a mesh (thesis Sec. 3.1-3.6): views, preshape, reconstruction and
    /// the local planner in parallel (or the serial global search), trajectories; writes
    /// `grasp.json`, `trajectory.json`, `trajectory.csv`, `fingertips.csv`, `surface.ply`
    /// and `grasp.png` into `--out`.
    Plan(PlanArgs),
    /// The main job on the embedded default scene (a bottle-like object, the DEXMART-like
    /// hand, 13 views): the parallel visual grasp with 3 and 4 fingers; writes a report
    /// folder (`report.json` and one sub-folder per grasp).
    Run(RunArgs),
    /// Classic and thesis quality indices of given contacts (the JSON of docs/conventions.md, File contracts); with
    /// `--batch`, JSON Lines in, JSON Lines out.
    Quality(QualityArgs),
    /// CLIK manipulation scenarios (thesis Ch. 4): `planar-bimanual` (the case study of
    /// Sec. 4.5), `hand-sphere`, `hand-ellipsoid`; writes `history.csv`, `summary.json` and
    /// PNG plots into `--out`.
    Manipulate(ManipulateArgs),
    /// Regenerate the benchmark report (used by `cargo xtask bench`).
    #[command(hide = true)]
    Bench(BenchArgs),
}

#[derive(Debug, Args)]
struct PlanArgs {
    /// Object mesh (OBJ or STL), placed in its own frame (z up; the table at its lowest z).
    #[arg(long)]
    object: PathBuf,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[arg(long)]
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
    #[arg(long, default_value = "parallel")]
    approach: String,
    /// Snapshot feed of the parallel approach: `free-running` or `lock-step` (deterministic).
    #[arg(long, default_value = "free-running")]
    feed: String,
    /// What moves the fingertips in the parallel approach: `force-field` (eq. (3.2), the
    /// thesis), `mirtich-canny` (App. A, Φ_CEI = 15°, Φ_EEGI = 10°, three fingers), or
    /// `q1`, `q2`, `q3` (the Table 3.1 index itself by steepest ascent; with --kcm > 0 the
    /// centre of grip stays within 1 cm of the centre of mass).
    #[arg(long, default_value = "force-field")]
    rule: String,
    /// With the force field: the index that refines its rest point on the final surface
    /// (`q1`, `q2`, `q3`; steepest ascent with 2-ring steps), or `none` for the thesis'
    /// planner alone (then the rest point is refined between grid points instead).
    #[arg(long, default_value = "q3")]
    refine: String,
    /// Reticulum points n_s.
    #[arg(long, default_value_t = 1500)]
    points: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct RunArgs {
    /// Output folder.
    #[arg(long, default_value = "grasp-report")]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct QualityArgs {
    /// The request (JSON; with `--batch`, JSON Lines).
    #[arg(long)]
    input: PathBuf,
    /// Read JSON Lines and write one JSON line per request (errors as lines too).
    #[arg(long)]
    batch: bool,
}

#[derive(Debug, Args)]
struct ManipulateArgs {
    /// `planar-bimanual`, `hand-sphere` or `hand-ellipsoid`.
    #[arg(long)]
    scenario: String,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct BenchArgs {
    /// Folder receiving `bench.md` and `bench/` figures.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// A reduced run (for tests).
    #[arg(long)]
    quick: bool,
}

#[derive(Debug, Args)]
struct ReconstructArgs {
    /// Object mesh (OBJ or STL), placed in its own frame (z up; the table at its lowest z).
    #[arg(long)]
    object: PathBuf,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[arg(long)]
    fit_size: Option<f64>,
    /// Reticulum points n_s (rounded to n² + 2; the real count is reported).
    #[arg(long, default_value_t = 1500)]
    points: usize,
    /// Number of views n_img (the top view plus two circles; at least 3).
    #[arg(long, default_value_t = 13)]
    views: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Voxel size (m) of the carved visual hull the result is also compared with.
    #[arg(long, default_value_t = 0.001)]
    hull_voxel: f64,
}

#[derive(Debug, Args)]
struct ViewsArgs {
    /// Object mesh (OBJ or STL), placed in its own frame (z up; the table at its lowest z).
    #[arg(long)]
    object: PathBuf,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[arg(long)]
    fit_size: Option<f64>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Fingers of the initial grasp configuration (2..5).
    #[arg(long, default_value_t = 3)]
    fingers: usize,
    /// Noise seed of the rendered views.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Debug, Args)]
struct HandArgs {
    /// URDF file (default: the bundled DEXMART-like hand).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Palm link (the base frame); default: the URDF root.
    #[arg(long)]
    palm: Option<String>,
    /// Fingertip links, comma separated; default: found automatically.
    #[arg(long, value_delimiter = ',')]
    tips: Option<Vec<String>>,
    /// `package://NAME` mapping, `NAME=DIR` (repeatable).
    #[arg(long = "package", value_name = "NAME=DIR")]
    packages: Vec<String>,
    #[command(flatten)]
    configuration: ConfigurationArgs,
}

#[derive(Debug, Args)]
#[group(multiple = false)]
struct ConfigurationArgs {
    /// JSON object mapping joint names to values (rad or m); omitted joints are 0, omitted
    /// mimic joints follow their masters.
    #[arg(long, value_name = "FILE")]
    q: Option<PathBuf>,
    /// Every joint at 0 (the default).
    #[arg(long)]
    zero: bool,
    /// Every joint at the middle of its range.
    #[arg(long)]
    mid: bool,
}

fn read_q(hand: &Hand, path: &Path) -> Result<Vec<f64>, PipelineError> {
    let text = std::fs::read_to_string(path).map_err(|source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let map: HashMap<String, f64> =
        serde_json::from_str(&text).map_err(|e| PipelineError::Json {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(hand.configuration_from_map(&map)?)
}

fn hand_command(args: &HandArgs) -> Result<String, String> {
    let mut packages = HashMap::new();
    for p in &args.packages {
        let (name, dir) = p
            .split_once('=')
            .ok_or_else(|| format!("--package expects NAME=DIR, got `{p}`"))?;
        packages.insert(name.to_string(), PathBuf::from(dir));
    }
    let options = HandOptions {
        palm_link: args.palm.clone(),
        tip_links: args.tips.clone(),
        packages,
        base_dir: None,
    };
    let hand = match &args.urdf {
        Some(path) => Hand::from_urdf_file(path, &options),
        None => Hand::from_urdf_str(grasp_pipeline::hand_model::DEXMART_LIKE_URDF, &options),
    }
    .map_err(|e| e.to_string())?;
    let q = match (&args.configuration.q, args.configuration.mid) {
        (Some(path), _) => read_q(&hand, path).map_err(|e| e.to_string())?,
        (None, true) => hand.mid_configuration(),
        (None, false) => {
            let mut q = vec![0.0; hand.dof()];
            hand.apply_mimic(&mut q);
            q
        }
    };
    let mut report = HandReport::new(&hand, &q).map_err(|e| e.to_string())?;
    // Values outside a joint's limits are reported (the kinematics are still computed).
    for (d, &value) in q.iter().enumerate() {
        let joint = hand.dof_joint(d);
        let l = joint.limits;
        if !(l.lower..=l.upper).contains(&value) {
            let w = format!(
                "joint `{}` = {value} is outside its limits [{}, {}]",
                joint.name, l.lower, l.upper
            );
            tracing::warn!("{w}");
            report.warnings.push(w);
        }
    }
    serde_json::to_string_pretty(&report).map_err(|e| e.to_string())
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn save(img: &image::RgbImage, path: &Path) -> Result<(), PipelineError> {
    img.save(path).map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

fn views_command(args: &ViewsArgs) -> Result<String, PipelineError> {
    use grasp_pipeline::{preshape, vision};
    let mut mesh = vision::TriangleMesh::load(&args.object)?;
    let scale = match args.fit_size {
        Some(s) => mesh.fit_size(s)?,
        None => 1.0,
    };
    let (lo, _) = mesh.bounds();
    let mut params = VisualPreshapeParams::default();
    params.scene.seed = args.seed;
    let result = visual_preshape(&mesh, lo.z, &params)?;
    let grasp = preshape::initial_grasp(&result.preshape.ellipsoid, args.fingers)?;
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;
    for (i, ((v, s), cam)) in result
        .views
        .iter()
        .zip(&result.silhouettes)
        .zip(&result.cameras)
        .enumerate()
    {
        let p = args.out.join(format!("view_{i:02}.png"));
        v.image.save(&p).map_err(|e| PipelineError::Io {
            path: p.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        save(
            &silhouette_picture(s),
            &args.out.join(format!("silhouette_{i:02}.png")),
        )?;
        save(
            &ellipsoid_overlay(&v.image, cam, s, &result.preshape.ellipsoid),
            &args.out.join(format!("ellipsoid_{i:02}.png")),
        )?;
    }
    let e = &result.preshape.ellipsoid;
    let rows = |m: &grasp_pipeline::grasp_core::Matrix3| -> Vec<[f64; 3]> {
        (0..3).map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]).collect()
    };
    let p3 = |p: &grasp_pipeline::grasp_core::Point3| [p.x, p.y, p.z];
    let inside_polyhedron = mesh
        .vertices
        .iter()
        .filter(|v| result.preshape.halfspaces.max_violation(v) <= 1e-9)
        .count() as f64
        / mesh.vertices.len() as f64;
    let report = serde_json::json!({
        "object": args.object.display().to_string(),
        "fit_scale": scale,
        "detected_table_point": p3(&result.detected_table_point),
        "centroid": p3(&result.centroid.point),
        "centroid_rms_ray_distance": result.centroid.rms_distance,
        "ellipsoid": { "center": p3(&e.center), "axes": rows(&e.axes), "semi_axes": [e.semi_axes[0], e.semi_axes[1], e.semi_axes[2]] },
        "raw_ellipsoid": {
            "center": p3(&result.preshape.raw_ellipsoid.center),
            "axes": rows(&result.preshape.raw_ellipsoid.axes),
            "semi_axes": [result.preshape.raw_ellipsoid.semi_axes[0], result.preshape.raw_ellipsoid.semi_axes[1], result.preshape.raw_ellipsoid.semi_axes[2]],
        },
        "enlargement": result.preshape.enlargement.factor,
        "enlargement_info": result.preshape.enlargement,
        "polyhedron_vertices": result.preshape.polyhedron.vertices.iter().map(p3).collect::<Vec<_>>(),
        "initial_grasp": grasp.iter().map(|(p, n)| serde_json::json!({ "position": p3(p), "normal": [n.x, n.y, n.z] })).collect::<Vec<_>>(),
        "views": result.silhouettes.iter().map(|s| ViewSummary { bbox: s.bbox, area: s.area, threshold: s.threshold, touches_border: s.touches_border }).collect::<Vec<_>>(),
        "ground_truth": {
            "mesh_vertices_inside_ellipsoid": fraction_inside(e, &mesh.vertices),
            "mesh_vertices_inside_polyhedron": inside_polyhedron,
        },
        "timing_ms": result.timing_ms,
    });
    let text = serde_json::to_string_pretty(&report).expect("serialisable");
    let path = args.out.join("preshape.json");
    std::fs::write(&path, &text).map_err(io_err(&path))?;
    Ok(serde_json::to_string_pretty(&serde_json::json!({
        "out": args.out.display().to_string(),
        "views": result.views.len(),
        "centroid": report["centroid"],
        "ellipsoid": report["ellipsoid"],
        "enlargement": report["enlargement"],
        "ground_truth": report["ground_truth"],
        "timing_ms": report["timing_ms"],
    }))
    .expect("serialisable"))
}

fn reconstruct_command(args: &ReconstructArgs) -> Result<String, PipelineError> {
    use grasp_pipeline::grasp_core::VisualHull;
    use grasp_pipeline::{recon, vision};
    if !(3..=grasp_pipeline::vision::MAX_VIEWS).contains(&args.views) {
        return Err(PipelineError::Usage {
            message: format!(
                "--views {}: at least 3 views are needed (a top view and one on each circle), \
                 at most {}",
                args.views,
                grasp_pipeline::vision::MAX_VIEWS
            ),
        });
    }
    check_points(args.points)?;
    let mut mesh = vision::TriangleMesh::load(&args.object)?;
    if let Some(s) = args.fit_size {
        mesh.fit_size(s)?;
    }
    let (lo, hi) = mesh.bounds();
    let mut params = VisualReconstructionParams::default();
    let rest = args.views - 1;
    params.preshape.stations.n1 = rest.div_ceil(2);
    params.preshape.stations.n2 = rest / 2;
    params.recon.n_points = args.points;
    // The object's size first (its message names the fix for a mesh in millimetres), then
    // the carved hull's grid (the box below), before any work.
    check_object_fits(&mesh, lo.z, &params.preshape)?;
    let box_side = (hi - lo) + grasp_pipeline::grasp_core::Vector3::repeat((hi - lo).norm() * 0.5);
    let voxels: f64 = box_side
        .iter()
        .map(|s| (s / args.hull_voxel).ceil().max(1.0) + 2.0)
        .product();
    if !(args.hull_voxel.is_finite() && args.hull_voxel > 0.0)
        || voxels.is_nan()
        || voxels > grasp_pipeline::MAX_HULL_VOXELS as f64
    {
        return Err(PipelineError::Usage {
            message: format!(
                "--hull-voxel {}: must be > 0 and give at most {} voxels over the object's box \
                 (MAX_HULL_VOXELS); this one gives {voxels:.3e}: use a coarser voxel",
                args.hull_voxel,
                grasp_pipeline::MAX_HULL_VOXELS
            ),
        });
    }
    let r = visual_reconstruction(&mesh, lo.z, &params)?;
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;
    let normals = &r.surface.normals;
    let ply = args.out.join("surface.ply");
    recon::mesh_export::write_ply(
        std::fs::File::create(&ply).map_err(io_err(&ply))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;
    let obj = args.out.join("surface.obj");
    recon::mesh_export::write_obj(
        std::fs::File::create(&obj).map_err(io_err(&obj))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;

    // Accuracy against the object, and the carved visual hull as the silhouettes' best.
    let tri_u32 = r.triangles_u32();
    let acc = r.accuracy_against(&mesh, 20_000)?;
    let margin = (hi - lo).norm() * 0.25;
    let pad = grasp_pipeline::grasp_core::Vector3::repeat(margin);
    let carved = carve_hull(
        &r.hull as &dyn VisualHull,
        &(lo - pad),
        &(hi + pad),
        args.hull_voxel,
    )?;
    let object_samples = sample_surface(&mesh.vertices, &mesh.triangles, 20_000, 11);
    let (hull_to_obj, hull_to_obj_max) =
        point_to_mesh_distances(&carved.boundary, &mesh.vertices, &mesh.triangles)?;
    let (obj_to_hull, obj_to_hull_max) =
        nearest_point_distances(&object_samples, &carved.boundary)?;
    let (recon_to_hull, recon_to_hull_max) =
        nearest_point_distances(&r.surface.points, &carved.boundary)?;
    let (hull_to_recon, hull_to_recon_max) =
        point_to_mesh_distances(&carved.boundary, &r.surface.points, &tri_u32)?;

    // Pictures: the reticulum over a side view at several times (like Fig. 3.10).
    let mid = nalgebra::center(&lo, &hi);
    let reach = 1.6 * (hi - lo).norm();
    let side = vision::look_at(
        &(mid + grasp_pipeline::grasp_core::Vector3::new(0.7, -0.6, 0.4).normalize() * reach),
        &mid,
    )?;
    let cam = vision::CameraModel::pinhole(
        grasp_pipeline::grasp_core::Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, side)
            .map_err(vision::VisionError::from)?,
    );
    let view = vision::render_views(&mesh, &[cam], &params.preshape.scene)?;
    let picks = 6.min(r.snapshots.len());
    let mut pictures = Vec::new();
    for k in 0..picks {
        let idx = if picks == 1 {
            0
        } else {
            k * (r.snapshots.len() - 1) / (picks - 1)
        };
        let (step, pts) = &r.snapshots[idx];
        let path = args.out.join(format!("reticulum_step_{step:05}.png"));
        save(
            &reticulum_picture(&view[0].image, &cam, pts, &r.triangles),
            &path,
        )?;
        pictures.push(
            path.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
    }

    let mm = |m: f64| m * 1e3;
    let report = serde_json::json!({
        "object": args.object.display().to_string(),
        "points": r.info.points,
        "requested_points": r.info.requested_points,
        "views": r.preshape.cameras.len(),
        "iterations": r.info.iterations,
        "converged": r.info.converged,
        "reason": r.info.reason,
        "recon_info": r.info,
        "wrap_factor": r.wrap_factor,
        "timing_ms": r.timing_ms,
        "chamfer_mm": mm(acc.chamfer),
        "hausdorff_mm": mm(acc.hausdorff),
        "accuracy_sampling": "recon→object: every reticulum vertex, exact point-to-mesh distance; object→recon: 20000 area-uniform samples of the mesh (seed 7), point-to-mesh distance to the triangulated reticulum; chamfer = mean of the two means, hausdorff = max of the two maxima",
        "visual_hull": {
            "voxel_mm": mm(args.hull_voxel),
            "boundary_voxels": carved.boundary.len(),
            "hull_vs_object_chamfer_mm": mm(0.5 * (hull_to_obj + obj_to_hull)),
            "hull_vs_object_hausdorff_mm": mm(hull_to_obj_max.max(obj_to_hull_max)),
            "recon_vs_hull_chamfer_mm": mm(0.5 * (recon_to_hull + hull_to_recon)),
            "recon_vs_hull_hausdorff_mm": mm(recon_to_hull_max.max(hull_to_recon_max)),
            "sampling": "hull boundary = centres of inside voxels with an outside 6-neighbour; hull→object exact point-to-mesh; object→hull and recon↔hull nearest boundary voxel centre (accurate to half a voxel)",
        },
        "centroid": [r.preshape.centroid.point.x, r.preshape.centroid.point.y, r.preshape.centroid.point.z],
        "pictures": pictures,
    });
    let text = serde_json::to_string_pretty(&report).expect("serialisable");
    let path = args.out.join("report.json");
    std::fs::write(&path, &text).map_err(io_err(&path))?;
    Ok(text)
}

fn bench_command(args: &BenchArgs) -> Result<String, PipelineError> {
    let markdown = grasp_pipeline::bench_report(
        &args.out,
        &grasp_pipeline::BenchOptions { quick: args.quick },
    )?;
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;
    let path = args.out.join("bench.md");
    std::fs::write(&path, &markdown).map_err(io_err(&path))?;
    Ok(serde_json::json!({ "written": path.display().to_string() }).to_string())
}

fn manipulate_command(args: &ManipulateArgs) -> Result<String, PipelineError> {
    let scenario: grasp_pipeline::ManipulationScenario =
        args.scenario.parse().map_err(|e: PipelineError| e)?;
    let report = grasp_pipeline::run_manipulation(scenario, &args.out)?;
    Ok(serde_json::to_string_pretty(&serde_json::json!({
        "scenario": args.scenario,
        "summary": report.summary,
        "files": report.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    }))
    .expect("serialisable"))
}

fn load_hand(path: Option<&Path>) -> Result<Hand, PipelineError> {
    Ok(match path {
        Some(p) => Hand::from_urdf_file(p, &HandOptions::default())?,
        None => Hand::from_urdf_str(
            grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
            &HandOptions::default(),
        )?,
    })
}

fn parse_rule(rule: &str, k_cm: f64) -> Result<PlannerRule, PipelineError> {
    let table = |index| PlannerRule::Table {
        index,
        grip_tolerance: (k_cm > 0.0).then_some(0.01),
    };
    match rule {
        "force-field" => Ok(PlannerRule::ForceField),
        "mirtich-canny" => Ok(PlannerRule::MirtichCanny(
            grasp_quality::MirtichCannyParams {
                phi_cei_deg: 15.0,
                phi_eegi_deg: 10.0,
            },
        )),
        "q1" => Ok(table(TableIndex::MinSingularValue)),
        "q2" => Ok(table(TableIndex::EllipsoidVolume)),
        "q3" => Ok(table(TableIndex::Epsilon)),
        other => Err(PipelineError::Usage {
            message: format!("--rule {other}: expected force-field, mirtich-canny, q1, q2 or q3"),
        }),
    }
}

fn parse_refinement(
    refine: &str,
    k_cm: f64,
) -> Result<Option<grasp_pipeline::IndexRefinement>, PipelineError> {
    let index = match refine {
        "none" => return Ok(None),
        "q1" => TableIndex::MinSingularValue,
        "q2" => TableIndex::EllipsoidVolume,
        "q3" => TableIndex::Epsilon,
        other => {
            return Err(PipelineError::Usage {
                message: format!("--refine {other}: expected q1, q2, q3 or none"),
            });
        }
    };
    Ok(Some(grasp_pipeline::IndexRefinement {
        index,
        grip_tolerance: (k_cm > 0.0).then_some(0.01),
        ..grasp_pipeline::IndexRefinement::default()
    }))
}

fn parse_approach(approach: &str, feed: &str) -> Result<GraspApproach, PipelineError> {
    let feed = match feed {
        "free-running" => FeedMode::FreeRunning,
        "lock-step" => FeedMode::LockStep { capacity: 4 },
        other => {
            return Err(PipelineError::Usage {
                message: format!("--feed {other}: expected free-running or lock-step"),
            });
        }
    };
    match approach {
        "parallel" => Ok(GraspApproach::Parallel { feed }),
        "serial" => Ok(GraspApproach::Serial {
            index: TableIndex::Epsilon,
        }),
        other => Err(PipelineError::Usage {
            message: format!("--approach {other}: expected parallel or serial"),
        }),
    }
}

/// One planned (or failed) grasp: its `grasp.json` content and whether it was accepted.
struct WrittenGrasp {
    report: serde_json::Value,
    accepted: bool,
    /// Why not, in one line (empty when accepted).
    why: String,
}

/// Whether a pipeline error means "the run found no grasp" (exit 3) rather than bad input.
fn is_planning_failure(e: &PipelineError) -> bool {
    match e {
        PipelineError::Planner(_) => true,
        PipelineError::Stage { stage, source } => {
            matches!(
                stage,
                grasp_pipeline::Stage::Plan | grasp_pipeline::Stage::Trajectories
            ) || is_planning_failure(source)
        }
        _ => false,
    }
}

/// Plans and writes one grasp into `out`: `grasp.json` with `status` and `reasons` (also
/// when planning itself found no grasp), and the trajectory, surface and picture files of a
/// planned grasp. Input errors are returned as errors.
fn write_grasp(
    mesh: &vision::TriangleMesh,
    hand: &Hand,
    params: &VisualGraspParams,
    out: &Path,
    label: &str,
) -> Result<WrittenGrasp, PipelineError> {
    let (lo, hi) = mesh.bounds();
    let g = match visual_grasp(mesh, lo.z, hand, params) {
        Ok(g) => g,
        Err(e) if is_planning_failure(&e) => {
            let why = e.to_string();
            let report = serde_json::json!({
                "label": label,
                "approach": params.approach,
                "status": grasp_pipeline::GraspStatus::Failed,
                "reasons": [{"code": "no_grasp_planned", "message": why}],
            });
            let path = out.join("grasp.json");
            std::fs::write(
                &path,
                serde_json::to_string_pretty(&report).expect("serialisable"),
            )
            .map_err(io_err(&path))?;
            return Ok(WrittenGrasp {
                report,
                accepted: false,
                why: format!("no_grasp_planned: {why}"),
            });
        }
        Err(e) => return Err(e),
    };
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let com = g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center);
    let contacts: Vec<serde_json::Value> = g
        .fingers
        .iter()
        .zip(&g.contacts)
        .map(|(&f, (p, n))| {
            serde_json::json!({
                "finger": hand.fingers()[f].name,
                "position": [p.x, p.y, p.z],
                "normal": [n.x, n.y, n.z],
            })
        })
        .collect();
    let (cei, eegi) = if g.contacts.len() == 3 {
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
    let t = g.palm_pose.translation.vector;
    let r = g.palm_pose.rotation;
    let report = serde_json::json!({
        "label": label,
        "approach": params.approach,
        "status": g.acceptance.status,
        "reasons": g.acceptance.reasons,
        "acceptance": g.acceptance.checks,
        "fingers": g.fingers.iter().map(|&f| hand.fingers()[f].name.clone()).collect::<Vec<_>>(),
        "contacts": contacts,
        "center_of_mass": [com.x, com.y, com.z],
        "quality": {
            "q1_min_singular_value": g.quality.q1_min_singular_value,
            "q2_ellipsoid_volume": g.quality.q2_ellipsoid_volume,
            "q3_epsilon": g.quality.q3_epsilon,
            "cei_deg": cei,
            "eegi_deg": eegi,
            "conventions": "Q1, Q2: planar frictionless grasp matrix in the contacts' least-squares plane; Q3: planar Ferrari-Canny epsilon, hard fingers, mu = 0.5; torques scaled by 1/rho (rho = largest centre-of-mass-to-contact distance)",
        },
        "palm_pose": {"translation": [t.x, t.y, t.z], "quaternion_wxyz": [r.w, r.i, r.j, r.k]},
        "timing_ms": g.timing_ms,
        "iterations": g.iterations,
        "reachable": g.reachable,
        "sub_grid": g.sub_grid,
        "iterated_search": g.iterated_search,
        "recon": {"points": g.recon_info.points, "iterations": g.recon_info.iterations, "converged": g.recon_info.converged},
        "trajectory": match &g.trajectory {
            Ok(t) => serde_json::json!({
                "duration_s": t.times.last().copied().unwrap_or(0.0),
                "samples": t.times.len(),
                "max_ik_residual_m": t.info.max_ik_residual,
                "max_tracking_error_m": t.info.max_tracking_error,
                "files": ["trajectory.json", "trajectory.csv", "fingertips.csv"],
            }),
            Err(e) => serde_json::json!({ "error": e }),
        },
    });
    let text = serde_json::to_string_pretty(&report).expect("serialisable");
    let path = out.join("grasp.json");
    std::fs::write(&path, &text).map_err(io_err(&path))?;
    let file = |name: &str| -> Result<std::fs::File, PipelineError> {
        let p = out.join(name);
        std::fs::File::create(&p).map_err(io_err(&p))
    };
    if let Ok(t) = &g.trajectory {
        t.write_json(std::io::BufWriter::new(file("trajectory.json")?))?;
        t.write_joint_csv(std::io::BufWriter::new(file("trajectory.csv")?))?;
        t.write_fingertip_csv(std::io::BufWriter::new(file("fingertips.csv")?))?;
    }
    grasp_pipeline::recon::mesh_export::write_ply(
        file("surface.ply")?,
        &g.surface.points,
        &g.surface.normals,
        &g.triangles,
    )?;
    // The Fig. 3.11 picture from an oblique camera.
    let mid = nalgebra::center(&lo, &hi);
    let reach = 1.6 * (hi - lo).norm();
    let side = vision::look_at(
        &(mid + grasp_pipeline::grasp_core::Vector3::new(0.7, -0.6, 0.8).normalize() * reach),
        &mid,
    )?;
    let cam = vision::CameraModel::pinhole(
        grasp_pipeline::grasp_core::Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, side)
            .map_err(vision::VisionError::from)?,
    );
    let view = vision::render_views(mesh, &[cam], &params.reconstruction.preshape.scene)?;
    save(
        &grasp_picture(
            &view[0].image,
            &cam,
            (&g.surface.points, &g.triangles),
            &g.history,
            &g.contacts,
            params.planner.reach.delta_f,
        ),
        &out.join("grasp.png"),
    )?;
    Ok(WrittenGrasp {
        report,
        accepted: g.acceptance.is_ok(),
        why: g.acceptance.summary(),
    })
}

/// What a command produced: its stdout text, and — for a run that found no accepted
/// grasp — the one line saying why (exit code 3).
struct Outcome {
    stdout: String,
    rejected: Option<String>,
}

impl Outcome {
    fn done(stdout: String) -> Self {
        Self {
            stdout,
            rejected: None,
        }
    }
}

/// The fixes a user can make before anything runs: `--fingers` against the hand and the
/// rule, and a writable `--out`.
fn check_fingers(fingers: usize, hand: &Hand, rule: &str) -> Result<(), PipelineError> {
    let available = hand.fingers().len();
    if rule == "mirtich-canny" && fingers != 3 {
        return Err(PipelineError::Usage {
            message: format!(
                "--fingers {fingers} with --rule mirtich-canny: the Mirtich-Canny index is \
                 defined for exactly 3 fingers; use --fingers 3 or another --rule"
            ),
        });
    }
    if !(3..=available).contains(&fingers) {
        return Err(PipelineError::Usage {
            message: format!(
                "--fingers {fingers}: expected 3 ..= {available} (this hand has {available} \
                 fingers; fewer than 3 hard-finger contacts are never force closure in 3-D)"
            ),
        });
    }
    Ok(())
}

/// Creates `out` and writes and removes a probe file in it, so an unwritable folder is
/// reported before any computation.
fn check_writable(out: &Path) -> Result<(), PipelineError> {
    let fix = |source: std::io::Error| PipelineError::Usage {
        message: format!(
            "--out {}: cannot write there ({source}); choose a writable folder",
            out.display()
        ),
    };
    std::fs::create_dir_all(out).map_err(fix)?;
    let probe = out.join(".grasp-write-probe");
    std::fs::write(&probe, b"").map_err(fix)?;
    std::fs::remove_file(&probe).map_err(fix)?;
    Ok(())
}

fn plan_command(args: &PlanArgs) -> Result<Outcome, PipelineError> {
    let hand = load_hand(args.hand.as_deref())?;
    check_fingers(args.fingers, &hand, &args.rule)?;
    if !(args.kcm.is_finite() && args.kcm >= 0.0) {
        return Err(PipelineError::Usage {
            message: format!("--kcm {}: expected a finite value >= 0", args.kcm),
        });
    }
    check_points(args.points)?;
    check_writable(&args.out)?;
    let mut mesh = vision::TriangleMesh::load(&args.object)?;
    if let Some(s) = args.fit_size {
        mesh.fit_size(s)?;
    }
    let mut params = VisualGraspParams {
        fingers: args.fingers,
        approach: parse_approach(&args.approach, &args.feed)?,
        ..VisualGraspParams::default()
    };
    params.planner.force_field.k_cm = args.kcm;
    params.rule = parse_rule(&args.rule, args.kcm)?;
    params.reconstruction.recon.n_points = args.points;
    params.refinement = parse_refinement(&args.refine, args.kcm)?;
    let written = write_grasp(
        &mesh,
        &hand,
        &params,
        &args.out,
        &args.object.display().to_string(),
    )?;
    Ok(Outcome {
        stdout: serde_json::to_string_pretty(&written.report).expect("serialisable"),
        rejected: (!written.accepted).then(|| {
            format!(
                "no accepted grasp ({}/grasp.json): {}",
                args.out.display(),
                written.why
            )
        }),
    })
}

fn run_command(args: &RunArgs) -> Result<Outcome, PipelineError> {
    check_writable(&args.out)?;
    let mesh = bottle_like_mesh(64, 64)?;
    let hand = load_hand(None)?;
    let mut grasps = Vec::new();
    let mut failed = Vec::new();
    for fingers in [3, 4] {
        let params = VisualGraspParams {
            fingers,
            ..VisualGraspParams::default()
        };
        let out = args.out.join(format!("grasp_{fingers}_fingers"));
        check_writable(&out)?;
        let written = write_grasp(
            &mesh,
            &hand,
            &params,
            &out,
            &format!("bottle-like, {fingers} fingers"),
        )?;
        if !written.accepted {
            failed.push(format!("{fingers} fingers: {}", written.why));
        }
        grasps.push(written.report);
    }
    let report = serde_json::json!({
        "scene": "embedded bottle-like object (12 cm, body radius 3 cm) on a table at z = 0; DEXMART-like hand; 13 views",
        "grasps": grasps,
    });
    let text = serde_json::to_string_pretty(&report).expect("serialisable");
    let path = args.out.join("report.json");
    std::fs::write(&path, &text).map_err(io_err(&path))?;
    Ok(Outcome {
        stdout: run_summary(&report, &path),
        rejected: (!failed.is_empty()).then(|| failed.join("; ")),
    })
}

/// The human summary of `grasp run`: one table row per grasp.
fn run_summary(report: &serde_json::Value, path: &Path) -> String {
    let mut text = String::from(
        "grasp  fingers                        Q1       Q2       Q3     status  total ms\n",
    );
    let num = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.4}"));
    for g in report["grasps"].as_array().into_iter().flatten() {
        let names: Vec<&str> = g["fingers"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|f| f.as_str())
            .collect();
        let q = &g["quality"];
        text.push_str(&format!(
            "{:<6} {:<30} {:<8} {:<8} {:<6} {:<7} {}\n",
            format!("{}f", names.len()),
            names.join(","),
            num(&q["q1_min_singular_value"]),
            num(&q["q2_ellipsoid_volume"]),
            g["quality"]["q3_epsilon"]
                .as_f64()
                .map_or("-".to_string(), |x| format!("{x:.3}")),
            g["status"].as_str().unwrap_or("-"),
            g["timing_ms"]["total"]
                .as_f64()
                .map_or("-".to_string(), |x| format!("{x:.1}")),
        ));
    }
    text.push_str(&format!("full report: {}", path.display()));
    text
}

fn quality_command(args: &QualityArgs) -> Result<String, PipelineError> {
    let path = &args.input;
    if path.is_dir() {
        return Err(PipelineError::Usage {
            message: format!(
                "--input {}: is a directory, not a request file",
                path.display()
            ),
        });
    }
    if args.batch {
        // Streamed: one line in memory at a time (MAX_BATCH_LINE_BYTES), answers written as
        // they are ready; a closed pipe (`| head`) ends the batch quietly.
        let file = std::fs::File::open(path).map_err(io_err(path))?;
        let out = std::io::BufWriter::new(std::io::stdout().lock());
        return match grasp_quality::evaluate_batch(std::io::BufReader::new(file), out) {
            Ok(_) => Ok(String::new()),
            Err(grasp_quality::QualityError::Io(e))
                if e.kind() == std::io::ErrorKind::BrokenPipe =>
            {
                Ok(String::new())
            }
            Err(e) => Err(e.into()),
        };
    }
    let limit = grasp_quality::MAX_BATCH_LINE_BYTES as u64;
    let size = std::fs::metadata(path).map_err(io_err(path))?.len();
    if size > limit {
        return Err(PipelineError::Usage {
            message: format!(
                "--input {}: {size} bytes; a request is at most {limit} bytes (the largest \
                 admissible request is far smaller); for many requests use --batch",
                path.display()
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let request = grasp_quality::QualityRequest::from_json(text)?;
    let report = request.evaluate(&mut grasp_quality::QualityWorkspace::new())?;
    Ok(serde_json::to_string_pretty(&report).expect("serialisable"))
}

/// `--points` against the reticulum's range, before any work.
fn check_points(points: usize) -> Result<(), PipelineError> {
    use grasp_pipeline::recon::Reticulum;
    if !(Reticulum::MIN_POINTS..=Reticulum::MAX_POINTS).contains(&points) {
        return Err(PipelineError::Usage {
            message: format!(
                "--points {points}: the reticulum takes {} ..= {} points (the thesis uses 1500)",
                Reticulum::MIN_POINTS,
                Reticulum::MAX_POINTS
            ),
        });
    }
    Ok(())
}

/// Writes `text` and a newline to stdout (nothing for an empty `text`).
fn write_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    if text.is_empty() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")?;
    out.flush()
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    let cli = Cli::parse();
    let default = Command::Run(RunArgs {
        out: PathBuf::from("grasp-report"),
    });
    let done = |r: Result<String, PipelineError>| r.map(Outcome::done).map_err(|e| e.to_string());
    let result = match cli.command.as_ref().unwrap_or(&default) {
        Command::Hand(args) => hand_command(args).map(Outcome::done),
        Command::Views(args) => done(views_command(args)),
        Command::Reconstruct(args) => done(reconstruct_command(args)),
        Command::Plan(args) => plan_command(args).map_err(|e| e.to_string()),
        Command::Run(args) => run_command(args).map_err(|e| e.to_string()),
        Command::Quality(args) => done(quality_command(args)),
        Command::Bench(args) => done(bench_command(args)),
        Command::Manipulate(args) => done(manipulate_command(args)),
    };
    match result {
        Ok(outcome) => {
            // A closed pipe (`grasp hand | head -1`) is not an error: the reader has what it
            // wanted.
            if let Err(e) = write_stdout(&outcome.stdout)
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                eprintln!("error: writing the output: {e}");
                return ExitCode::from(EXIT_INPUT_ERROR);
            }
            match outcome.rejected {
                None => ExitCode::SUCCESS,
                Some(why) => {
                    eprintln!("failed: {why}");
                    ExitCode::from(EXIT_NO_GRASP)
                }
            }
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(EXIT_INPUT_ERROR)
        }
    }
}

/// Exit code of a usage or input error (as clap's own usage errors).
const EXIT_INPUT_ERROR: u8 = 2;
/// Exit code of a run that found no accepted grasp (`status: failed` in `grasp.json`).
const EXIT_NO_GRASP: u8 = 3;
