//! `grasp reconstruct --object MESH --out DIR` (or `--views CAMERA_FILE`, photos): views,
//! preshape, and the elastic reticulum shrunk onto the visual hull (thesis Sec. 3.3); writes
//! `surface.ply`, `surface.obj`, `reticulum_step_NNNNN.png` (like Fig. 3.10) and
//! `report.json` (grasp-reports' `ReconstructionFile`), which compares the surface with the object and
//! with the carved visual hull when there is a mesh (photos have no ground truth).

use std::path::PathBuf;

use clap::Args;
use grasp_pipeline::{
    PipelineError, VisualReconstruction, VisualReconstructionParams, check_object_fits,
    preshape_from_acquisition, reconstruction_from_preshape, report_progress,
    visual_reconstruction,
};
use grasp_reports::{
    check_hull_voxel, check_points, check_view_count, hull_box_side, write_reconstruction_files,
};
use triangle_mesh::TriangleMesh;

use crate::outcome::Outcome;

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
    check_view_count("--view-count", args.view_count)?;
    let (mesh, _) = crate::checks::load_object(args.object.as_deref(), args.fit_size)?;
    let lo = mesh.bounds().0;
    let rest = args.view_count - 1;
    params.preshape.stations.n1 = rest.div_ceil(2);
    params.preshape.stations.n2 = rest / 2;
    // The object's size first (its message names the fix for a mesh in millimetres), then
    // the carved hull's grid (the box below), before any work.
    check_object_fits(&mesh, lo.z, &params.preshape)?;
    check_hull_voxel("--hull-voxel", args.hull_voxel, hull_box_side(&mesh))?;
    Ok((visual_reconstruction(&mesh, lo.z, params)?, Some(mesh)))
}

/// Reconstructs, writes the surface, the pictures and `report.json`.
pub fn run(args: &ReconstructArgs) -> Result<Outcome, PipelineError> {
    check_points("--points", args.points)?;
    let mut params = VisualReconstructionParams::default();
    params.recon.n_points = args.points;
    // Progress over the command's parts: reconstruction, then files, accuracy and pictures.
    let task = "reconstruct: parts";
    report_progress(task, 0, 2);
    let (r, mesh) = reconstruct(args, &mut params)?;
    report_progress(task, 1, 2);
    let label = args
        .object
        .as_ref()
        .or(args.views.as_ref())
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    let report = write_reconstruction_files(
        &r,
        mesh.as_ref(),
        &label,
        args.hull_voxel,
        &params.preshape.scene,
        &args.out,
    )?;
    report_progress(task, 2, 2);
    Outcome::json(&report)
}
