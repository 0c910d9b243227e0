//! `grasp reconstruct --object MESH --out DIR` (or `--views CAMERA_FILE`, photos): views,
//! preshape, and the elastic reticulum shrunk onto the visual hull (thesis Sec. 3.3); writes
//! `surface.ply`, `surface.obj`, `reticulum_step_NNNNN.png` (like Fig. 3.10) and
//! `report.json` ([`ReconstructionFile`]), which compares the surface with the object and
//! with the carved visual hull when there is a mesh (photos have no ground truth).

use std::path::PathBuf;

use clap::Args;
use grasp_pipeline::grasp_core::Vector3;
use grasp_pipeline::recon::{self, ACCURACY_SAMPLING, MAX_HULL_CORNERS, ReconInfo, StopReason};
use grasp_pipeline::{
    PipelineError, ReconstructionTimings, VisualReconstruction, VisualReconstructionParams,
    check_object_fits, preshape_from_acquisition, reconstruction_from_preshape, report_progress,
    vision, visual_reconstruction,
};
use grasp_reports::{caption_picture, reticulum_picture};
use serde::Serialize;
use triangle_mesh::TriangleMesh;

use crate::checks::{check_points, create_file, io_err, save_png, write_text};
use crate::oblique_camera::{oblique_photo, oblique_view_framing};
use crate::outcome::{Outcome, pretty_json};

/// Arguments of `grasp reconstruct`.
#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// Object mesh (OBJ or STL), placed in its own frame (z up; the table at its lowest z),
    /// seen by the simulated eye-in-hand camera.
    #[arg(long, required_unless_present = "views", conflicts_with = "views")]
    object: Option<PathBuf>,
    /// Photos instead of a mesh: a camera file (the format of `grasp plan --views`; `grasp
    /// views --save-views DIR` writes one). Without a mesh nothing reports accuracy.
    #[arg(long, value_name = "CAMERA_FILE")]
    views: Option<PathBuf>,
    /// With --views: the object masks of a segmentation of your own (`DIR/view_00.png` for
    /// `view_00.jpg`), used instead of segmenting the photos.
    #[arg(long, requires = "views")]
    mask_dir: Option<PathBuf>,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[arg(long, conflicts_with = "views")]
    fit_size: Option<f64>,
    /// Reticulum points n_s (rounded to n² + 2; the real count is reported).
    #[arg(long, default_value_t = 1500)]
    points: usize,
    /// Number of rendered views n_img of the mesh (the top view plus two circles; at least 3).
    #[arg(long, default_value_t = 13, conflicts_with = "views")]
    view_count: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Grid spacing (m) of the visual hull's boundary mesh the result is also compared with
    /// (marching tetrahedra, vertices bisected onto the hull).
    #[arg(long, default_value_t = 0.001)]
    hull_voxel: f64,
}

/// How the surface and the object compare with the visual hull's boundary (mm).
#[derive(Debug, Clone, Serialize)]
struct HullComparison {
    grid_mm: f64,
    hull_triangles: usize,
    /// Grid corners on the hull's box that were inside (0: the box held the whole hull).
    clipped_corners: usize,
    hull_vs_object_chamfer_mm: f64,
    hull_vs_object_hausdorff_mm: f64,
    recon_vs_hull_chamfer_mm: f64,
    recon_vs_hull_hausdorff_mm: f64,
    /// `chamfer_mm / hull_vs_object_chamfer_mm`: how far from the silhouettes' limit.
    recon_over_hull: f64,
    sampling: &'static str,
}

/// The content of `report.json` (also printed).
#[derive(Debug, Clone, Serialize)]
pub struct ReconstructionFile {
    object: String,
    points: usize,
    requested_points: usize,
    views: usize,
    iterations: usize,
    converged: bool,
    reason: StopReason,
    recon_info: ReconInfo,
    wrap_factor: f64,
    timing_ms: ReconstructionTimings,
    /// `null` without a mesh (photos: no ground truth), as the next two.
    chamfer_mm: Option<f64>,
    hausdorff_mm: Option<f64>,
    /// The two directions `chamfer_mm` averages: surface → object, object → surface.
    mean_to_object_mm: Option<f64>,
    mean_from_object_mm: Option<f64>,
    accuracy_sampling: String,
    visual_hull: Option<HullComparison>,
    centroid: [f64; 3],
    pictures: Vec<String>,
}

/// Area samples each way for every figure of the report.
const ACCURACY_SAMPLES: usize = 20_000;
const NO_GROUND_TRUTH: &str = "no ground truth: reconstructed from photos, the object's shape is not known, so no accuracy is reported";
const HULL_SAMPLING: &str = "hull boundary = marching tetrahedra on a grid of grid_mm over the initial reticulum's box, each vertex bisected onto the hull to grid/2^24; hull↔object and recon↔hull as chamfer_mm (area-uniform both ways)";

/// `--view-count`: 3 ..= [`vision::MAX_VIEWS`].
fn check_view_count(args: &ReconstructArgs) -> Result<(), PipelineError> {
    if !(3..=vision::MAX_VIEWS).contains(&args.view_count) {
        return Err(PipelineError::Usage {
            message: format!(
                "--view-count {}: at least 3 views are needed (a top view and one on each \
                 circle), at most {}",
                args.view_count,
                vision::MAX_VIEWS
            ),
        });
    }
    Ok(())
}

/// `--hull-voxel`: at most [`MAX_HULL_CORNERS`] over the object's padded box of sides
/// `box_side` (m).
fn check_hull_voxel(args: &ReconstructArgs, box_side: Vector3) -> Result<(), PipelineError> {
    let voxels: f64 = box_side
        .iter()
        .map(|s| (s / args.hull_voxel).ceil().max(1.0) + 2.0)
        .product();
    if !(args.hull_voxel.is_finite() && args.hull_voxel > 0.0)
        || voxels.is_nan()
        || voxels > MAX_HULL_CORNERS as f64
    {
        return Err(PipelineError::Usage {
            message: format!(
                "--hull-voxel {}: must be > 0 and give at most {} voxels over the object's box \
                 (MAX_HULL_CORNERS); this one gives {voxels:.3e}: use a coarser voxel",
                args.hull_voxel, MAX_HULL_CORNERS
            ),
        });
    }
    Ok(())
}

/// The reconstruction of `--object` (rendered views) or of `--views` (photos), with the
/// mesh when there is one.
fn reconstruct(
    args: &ReconstructArgs,
    params: &mut VisualReconstructionParams,
) -> Result<(VisualReconstruction, Option<TriangleMesh>), PipelineError> {
    if let Some(views) = &args.views {
        let photos = crate::photo_input::photo_acquisition(views, args.mask_dir.as_deref())?;
        // Photos put the table at z = 0 of `world`.
        let table = *params.table_height.get_or_insert(0.0);
        params.preshape.preshape.table_height.get_or_insert(table);
        let pre = preshape_from_acquisition(photos, &params.preshape)?;
        return Ok((reconstruction_from_preshape(pre, params)?, None));
    }
    check_view_count(args)?;
    let (mesh, _) = crate::checks::load_object(args.object.as_deref(), args.fit_size)?;
    let (lo, hi) = mesh.bounds();
    let rest = args.view_count - 1;
    params.preshape.stations.n1 = rest.div_ceil(2);
    params.preshape.stations.n2 = rest / 2;
    // The object's size first (its message names the fix for a mesh in millimetres), then
    // the carved hull's grid (the box below), before any work.
    check_object_fits(&mesh, lo.z, &params.preshape)?;
    check_hull_voxel(args, (hi - lo) + Vector3::repeat((hi - lo).norm() * 0.5))?;
    Ok((visual_reconstruction(&mesh, lo.z, params)?, Some(mesh)))
}

/// Reconstructs, writes the surface, the pictures and `report.json`.
pub fn run(args: &ReconstructArgs) -> Result<Outcome, PipelineError> {
    check_points(args.points)?;
    let mut params = VisualReconstructionParams::default();
    params.recon.n_points = args.points;
    // Progress over the command's parts: reconstruction, files and accuracy, pictures.
    let task = "reconstruct: parts";
    report_progress(task, 0, 3);
    let (r, mesh) = reconstruct(args, &mut params)?;
    report_progress(task, 1, 3);
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;
    let normals = &r.surface.normals;
    recon::mesh_export::write_ply(
        create_file(&args.out.join("surface.ply"))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;
    recon::mesh_export::write_obj(
        create_file(&args.out.join("surface.obj"))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;

    // Accuracy against the object, and the carved visual hull as the silhouettes' best.
    let (acc, visual_hull) = match &mesh {
        Some(mesh) => (
            Some(r.accuracy_against(mesh, ACCURACY_SAMPLES)?),
            Some(hull_comparison(
                &r,
                mesh,
                args.hull_voxel,
                ACCURACY_SAMPLES,
            )?),
        ),
        None => (None, None),
    };

    report_progress(task, 2, 3);
    // Pictures: the reticulum at several times (like Fig. 3.10), over a side view of the
    // mesh framing it and the first (largest) snapshot, or over the most oblique photo.
    let first = r
        .snapshots
        .first()
        .map_or(&[][..], |(_, pts)| pts.as_slice());
    let (cam, view) = match &mesh {
        Some(mesh) => {
            let (mut lo_box, mut hi_box) = mesh.bounds();
            for p in first {
                lo_box = lo_box.inf(p);
                hi_box = hi_box.sup(p);
            }
            oblique_view_framing(
                mesh,
                (lo_box, hi_box),
                Vector3::new(0.7, -0.6, 0.4),
                &params.preshape.scene,
            )?
        }
        None => {
            let k = oblique_photo(&r.preshape.cameras);
            (r.preshape.cameras[k], r.preshape.views[k].image.clone())
        }
    };
    let picks = 6.min(r.snapshots.len());
    let mut pictures = Vec::new();
    for k in 0..picks {
        let idx = if picks == 1 {
            0
        } else {
            k * (r.snapshots.len() - 1) / (picks - 1)
        };
        let (step, pts) = &r.snapshots[idx];
        let name = format!("reticulum_step_{step:05}.png");
        let mut picture = reticulum_picture(&view, &cam, pts, &r.triangles);
        caption_picture(
            &mut picture,
            &[&format!(
                "step {step} of {}, t = {:.3} s (simulated, dt = {:.2e} s)",
                r.info.iterations,
                *step as f64 * r.info.dt,
                r.info.dt
            )],
        );
        save_png(&picture, &args.out.join(&name))?;
        pictures.push(name);
    }

    let mm = |m: f64| m * 1e3;
    let c = r.preshape.centroid.point;
    let report = ReconstructionFile {
        object: args
            .object
            .as_ref()
            .or(args.views.as_ref())
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
        points: r.info.points,
        requested_points: r.info.requested_points,
        views: r.preshape.cameras.len(),
        iterations: r.info.iterations,
        converged: r.info.converged,
        reason: r.info.reason,
        recon_info: r.info.clone(),
        wrap_factor: r.wrap_factor,
        timing_ms: r.timing_ms,
        chamfer_mm: acc.as_ref().map(|a| mm(a.chamfer)),
        hausdorff_mm: acc.as_ref().map(|a| mm(a.hausdorff)),
        mean_to_object_mm: acc.as_ref().map(|a| mm(a.mean_to_reference)),
        mean_from_object_mm: acc.as_ref().map(|a| mm(a.mean_from_reference)),
        accuracy_sampling: if mesh.is_some() {
            format!("{ACCURACY_SAMPLING}; N = {ACCURACY_SAMPLES}")
        } else {
            NO_GROUND_TRUTH.to_string()
        },
        visual_hull,
        centroid: [c.x, c.y, c.z],
        pictures,
    };
    let text = pretty_json(&report)?;
    write_text(&args.out.join("report.json"), &text)?;
    report_progress(task, 3, 3);
    Ok(Outcome::done(text))
}

/// The object and the reconstruction against the visual hull's boundary on a grid of
/// `spacing` (m) (mm; sampling in [`HULL_SAMPLING`]).
fn hull_comparison(
    r: &VisualReconstruction,
    mesh: &TriangleMesh,
    spacing: f64,
    samples: usize,
) -> Result<HullComparison, PipelineError> {
    let h = r.hull_accuracy(mesh, spacing, samples)?;
    let recon = r.accuracy_against(mesh, samples)?;
    let mm = |m: f64| m * 1e3;
    Ok(HullComparison {
        grid_mm: mm(spacing),
        hull_triangles: h.surface.triangles.len(),
        clipped_corners: h.surface.clipped_corners,
        hull_vs_object_chamfer_mm: mm(h.hull_vs_object.chamfer),
        hull_vs_object_hausdorff_mm: mm(h.hull_vs_object.hausdorff),
        recon_vs_hull_chamfer_mm: mm(h.recon_vs_hull.chamfer),
        recon_vs_hull_hausdorff_mm: mm(h.recon_vs_hull.hausdorff),
        recon_over_hull: recon.chamfer / h.hull_vs_object.chamfer,
        sampling: HULL_SAMPLING,
    })
}
