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
    HandReport, PipelineError, ViewSummary, VisualPreshapeParams, ellipsoid_overlay,
    fraction_inside, silhouette_picture, visual_preshape,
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
