//! `grasp views --object MESH --out DIR`: the acquisition views rendered, segmented and
//! preshaped (thesis Sec. 3.2); writes `view_NN.png`, `silhouette_NN.png`,
//! `ellipsoid_NN.png` and `preshape.json` ([`PreshapeFile`]); with `--save-views DIR`, also
//! the views as a photo set that `grasp plan --views` reads.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use grasp_pipeline::grasp_core::{Ellipsoid, Point3};
use grasp_pipeline::preshape::EnlargementInfo;
use grasp_pipeline::vision;
use grasp_pipeline::{
    PipelineError, PreshapeTimings, VisualPreshapeParams, preshape, visual_preshape,
};
use grasp_reports::{ellipsoid_overlay, silhouette_picture};
use serde::Serialize;

use grasp_reports::{io_err, pretty_json, save_png, write_text};

use crate::outcome::Outcome;

/// Arguments of `grasp views`.
#[derive(Debug, Args)]
pub struct ViewsArgs {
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
    /// Also write the acquisition views as a photo set that `grasp plan --views` reads:
    /// `cameras.toml`, `camera_info.yaml` (ROS), `view_NN.jpg`, and the exact object masks
    /// `masks/view_NN.png` (for `--mask-dir`), the world moved so that the table is at z = 0;
    /// with `--look photo`, also the empty-table photos `empty/view_NN.jpg` (`background` in
    /// the camera file).
    #[arg(long)]
    save_views: Option<PathBuf>,
    /// What the views look like: `grey`, the thesis' renders; `photo`, colour photos of a
    /// blue object on a striped wooden table (uneven light, soft shadow, noise, blur, JPEG),
    /// segmented by colour.
    #[arg(long, value_enum, default_value_t = Look::Grey)]
    look: Look,
    /// The object's colour in `--look photo`: three reflectances in [0, 1], red, green,
    /// blue (default 0.10,0.25,0.75, blue).
    #[arg(long, value_delimiter = ',', value_name = "R,G,B")]
    object_colour: Option<Vec<f64>>,
    /// The saved camera file's poses carry a calibration error of this many millimetres
    /// (each pose moved this far in a seeded random direction); the views are rendered from
    /// the true poses.
    #[arg(long, default_value_t = 0.0)]
    pose_error_mm: f64,
    /// The saved camera file's poses are also turned by this many degrees about a seeded
    /// random axis through the camera centre (the rotation part of the calibration error).
    #[arg(long, default_value_t = 0.0)]
    pose_error_deg: f64,
}

/// What the rendered views look like.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Look {
    /// The thesis' grey renders.
    Grey,
    /// Photo-like colour views (`vision::PhotoLook::default()`).
    Photo,
}

/// An ellipsoid in `world` (m): centre, principal axes as rows (unit vectors), semi-axes.
#[derive(Debug, Clone, Serialize)]
pub struct EllipsoidReport {
    center: [f64; 3],
    axes: [[f64; 3]; 3],
    semi_axes: [f64; 3],
}

impl EllipsoidReport {
    fn new(e: &Ellipsoid) -> Self {
        let m = &e.axes;
        Self {
            center: p3(&e.center),
            axes: [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]),
            semi_axes: [e.semi_axes[0], e.semi_axes[1], e.semi_axes[2]],
        }
    }
}

/// One contact of the initial grasp: position (m) and outward normal in `world`.
#[derive(Debug, Clone, Serialize)]
struct InitialContact {
    position: [f64; 3],
    normal: [f64; 3],
}

/// How much of the object's mesh the preshape bounds (ground truth, known here).
#[derive(Debug, Clone, Copy, Serialize)]
struct GroundTruth {
    mesh_vertices_inside_ellipsoid: f64,
    mesh_vertices_inside_polyhedron: f64,
}

/// Per-view figures of the preshape's silhouettes.
#[derive(Debug, Clone, Serialize)]
struct ViewSummary {
    /// Bounding box of the silhouette.
    bbox: vision::BoundingBox,
    /// Silhouette area (pixels).
    area: usize,
    /// Otsu threshold (grey views; 127 on a colour view's mask).
    threshold: u8,
    /// Whether the silhouette touches the image border.
    touches_border: bool,
}

/// The content of `preshape.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PreshapeFile {
    object: String,
    fit_scale: f64,
    detected_table_point: [f64; 3],
    centroid: [f64; 3],
    centroid_rms_ray_distance: f64,
    ellipsoid: EllipsoidReport,
    raw_ellipsoid: EllipsoidReport,
    enlargement: f64,
    enlargement_info: EnlargementInfo,
    polyhedron_vertices: Vec<[f64; 3]>,
    initial_grasp: Vec<InitialContact>,
    views: Vec<ViewSummary>,
    ground_truth: GroundTruth,
    timing_ms: PreshapeTimings,
}

/// What `grasp views` prints.
#[derive(Debug, Clone, Serialize)]
struct ViewsSummary<'a> {
    out: String,
    views: usize,
    centroid: [f64; 3],
    ellipsoid: &'a EllipsoidReport,
    enlargement: f64,
    ground_truth: GroundTruth,
    timing_ms: PreshapeTimings,
}

fn p3(p: &Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// JPEG quality of a saved photo set.
const PHOTO_JPEG_QUALITY: u8 = 92;

/// Writes `image` as a JPEG of [`PHOTO_JPEG_QUALITY`].
fn save_jpeg<I>(
    image: &image::ImageBuffer<I, Vec<u8>>,
    path: &std::path::Path,
) -> Result<(), PipelineError>
where
    I: image::PixelWithColorType + image::Pixel<Subpixel = u8>,
{
    let file = grasp_reports::create_file(path)?;
    image::codecs::jpeg::JpegEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        PHOTO_JPEG_QUALITY,
    )
    .encode(image.as_raw(), image.width(), image.height(), I::COLOR_TYPE)
    .map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// Writes `views` taken by `cameras` as a photo set in `dir` (`cameras.toml`,
/// `camera_info.yaml`, `view_NN.jpg`, `masks/view_NN.png`, `empty/view_NN.jpg` for colour
/// views with an empty-table twin), with `world` moved down by `table_height` so that the
/// table is at z = 0, as the camera file's convention says, and each pose as `error`
/// reports it.
fn save_photo_set(
    dir: &std::path::Path,
    cameras: &[vision::CameraModel],
    views: &[vision::RenderedView],
    table_height: f64,
    error: &vision::CalibrationError,
) -> Result<(), PipelineError> {
    let camera = cameras.first().ok_or(PipelineError::Usage {
        message: "no views to save".into(),
    })?;
    let masks = dir.join("masks");
    std::fs::create_dir_all(&masks).map_err(io_err(&masks))?;
    let mut entries = Vec::with_capacity(views.len());
    for (i, (v, cam)) in views.iter().zip(cameras).enumerate() {
        let name = format!("view_{i:02}.jpg");
        match &v.colour {
            Some(colour) => save_jpeg(colour, &dir.join(&name))?,
            None => save_jpeg(&v.image, &dir.join(&name))?,
        }
        let background = match &v.empty_table {
            Some(empty) => {
                let empty_dir = dir.join("empty");
                std::fs::create_dir_all(&empty_dir).map_err(io_err(&empty_dir))?;
                save_jpeg(empty, &empty_dir.join(&name))?;
                Some(format!("empty/{name}"))
            }
            None => None,
        };
        let mut pose = error.apply(&cam.pinhole.pose, i)?;
        pose.translation.vector.z -= table_height;
        entries.push(vision::CameraFileView {
            image: name,
            background,
            pose,
        });
        let mask = masks.join(format!("view_{i:02}.png"));
        v.mask.save(&mask).map_err(|e| PipelineError::Io {
            path: mask.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
    }
    write_text(
        &dir.join("camera_info.yaml"),
        &camera.to_camera_info_yaml("floatgrasp_eye_in_hand"),
    )?;
    write_text(
        &dir.join("cameras.toml"),
        &vision::camera_file_toml(camera, Some("camera_info.yaml"), &entries),
    )?;
    Ok(())
}

/// Renders, segments and preshapes; writes the pictures and `preshape.json`.
pub fn run(args: &ViewsArgs) -> Result<Outcome, PipelineError> {
    let mut mesh = triangle_mesh::TriangleMesh::load(&args.object)?;
    let scale = match args.fit_size {
        Some(s) => mesh.fit_size(s)?,
        None => 1.0,
    };
    let (lo, _) = mesh.bounds();
    let mut params = VisualPreshapeParams::default();
    params.scene.seed = args.seed;
    match (args.look, &args.object_colour) {
        (Look::Photo, colour) => {
            let mut look = vision::PhotoLook::default();
            match colour.as_deref() {
                Some(&[r, g, b]) => look.object_albedo = [r, g, b],
                Some(other) => {
                    return Err(PipelineError::Usage {
                        message: format!(
                            "--object-colour takes three reflectances R,G,B in [0, 1], got {} value(s)",
                            other.len()
                        ),
                    });
                }
                None => {}
            }
            params.scene.look = vision::SceneLook::Photo(look);
        }
        (Look::Grey, Some(_)) => {
            return Err(PipelineError::Usage {
                message: "--object-colour goes with --look photo".into(),
            });
        }
        (Look::Grey, None) => {}
    }
    let error = vision::CalibrationError {
        translation: args.pose_error_mm * 1e-3,
        rotation: args.pose_error_deg.to_radians(),
        seed: args.seed,
    };
    // Checked before anything is rendered.
    error.apply(&grasp_pipeline::grasp_core::Pose::identity(), 0)?;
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
        match &v.colour {
            Some(colour) => colour.save(&p),
            None => v.image.save(&p),
        }
        .map_err(|e| PipelineError::Io {
            path: p.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        save_png(
            &silhouette_picture(s),
            &args.out.join(format!("silhouette_{i:02}.png")),
        )?;
        save_png(
            &ellipsoid_overlay(&v.image, cam, s, &result.preshape.ellipsoid),
            &args.out.join(format!("ellipsoid_{i:02}.png")),
        )?;
    }
    if let Some(dir) = &args.save_views {
        save_photo_set(dir, &result.cameras, &result.views, lo.z, &error)?;
    }
    let e = &result.preshape.ellipsoid;
    let inside_polyhedron = mesh
        .vertices
        .iter()
        .filter(|v| result.preshape.halfspaces.max_violation(v) <= 1e-9)
        .count() as f64
        / mesh.vertices.len() as f64;
    let report = PreshapeFile {
        object: args.object.display().to_string(),
        fit_scale: scale,
        detected_table_point: p3(&result.detected_table_point),
        centroid: p3(&result.centroid.point),
        centroid_rms_ray_distance: result.centroid.rms_distance,
        ellipsoid: EllipsoidReport::new(e),
        raw_ellipsoid: EllipsoidReport::new(&result.preshape.raw_ellipsoid),
        enlargement: result.preshape.enlargement.factor,
        enlargement_info: result.preshape.enlargement,
        polyhedron_vertices: result.preshape.polyhedron.vertices.iter().map(p3).collect(),
        initial_grasp: grasp
            .iter()
            .map(|(p, n)| InitialContact {
                position: p3(p),
                normal: [n.x, n.y, n.z],
            })
            .collect(),
        views: result
            .silhouettes
            .iter()
            .map(|s| ViewSummary {
                bbox: s.bbox,
                area: s.area,
                threshold: s.threshold,
                touches_border: s.touches_border,
            })
            .collect(),
        ground_truth: GroundTruth {
            mesh_vertices_inside_ellipsoid: e.fraction_inside(&mesh.vertices),
            mesh_vertices_inside_polyhedron: inside_polyhedron,
        },
        timing_ms: result.timing_ms,
    };
    write_text(&args.out.join("preshape.json"), &pretty_json(&report)?)?;
    Outcome::json(&ViewsSummary {
        out: args.out.display().to_string(),
        views: result.views.len(),
        centroid: report.centroid,
        ellipsoid: &report.ellipsoid,
        enlargement: report.enlargement,
        ground_truth: report.ground_truth,
        timing_ms: report.timing_ms,
    })
}
