//! The `grasp` command-line tool.
//!
//! `grasp hand [--urdf FILE] [--q FILE | --zero | --mid]` prints the hand's JSON report
//! (design.md §4); without `--urdf` it reports the bundled DEXMART-like hand.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::{
    HandReport, PipelineError, ViewSummary, VisualPreshapeParams, VisualReconstructionParams,
    carve_hull, ellipsoid_overlay, fraction_inside, nearest_point_distances,
    point_to_mesh_distances, reticulum_picture, sample_surface, silhouette_picture,
    visual_preshape, visual_reconstruction,
};

/// floatgrasp: visual grasp planning and manipulation with a multi-fingered hand.
#[derive(Debug, Parser)]
#[command(name = "grasp", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
    let report = HandReport::new(&hand, &q).map_err(|e| e.to_string())?;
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
    if args.views < 3 {
        return Err(PipelineError::Usage {
            message: format!(
                "--views {} : at least 3 views are needed (a top view and one on each circle)",
                args.views
            ),
        });
    }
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

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Hand(args) => hand_command(args),
        Command::Views(args) => views_command(args).map_err(|e| e.to_string()),
        Command::Reconstruct(args) => reconstruct_command(args).map_err(|e| e.to_string()),
    };
    match result {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
