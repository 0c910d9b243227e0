//! One reconstruction written as files, shared by `grasp reconstruct` and the Python
//! bindings: `surface.ply`, `surface.obj`, `reticulum_step_NNNNN.png` (like Fig. 3.10) and
//! `report.json` ([`ReconstructionFile`]), which compares the surface with the object and
//! with the carved visual hull when there is a mesh (photos have no ground truth).
//! [`write_reconstruction`] does the whole job for a mesh file ([`ReconstructionRequest`]);
//! [`write_reconstruction_files`] writes the files of a reconstruction already run.

use std::path::{Path, PathBuf};

use grasp_pipeline::grasp_core::Vector3;
use grasp_pipeline::recon::{self, ACCURACY_SAMPLING, MAX_HULL_CORNERS, ReconInfo, StopReason};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::vision::{self, SceneParams};
use grasp_pipeline::{
    PipelineError, ReconstructionTimings, VisualReconstruction, VisualReconstructionParams,
    check_object_fits, visual_reconstruction,
};
use serde::{Deserialize, Serialize};

use crate::oblique_camera::{oblique_photo, oblique_view_framing};
use crate::plan_checks::{check_points, load_object};
use crate::report_files::{create_file, io_err, pretty_json, save_png, write_text};
use crate::{caption_picture, reticulum_picture};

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

/// The number of rendered views (option `name`): 3 ..= [`vision::MAX_VIEWS`].
pub fn check_view_count(name: &str, view_count: usize) -> Result<(), PipelineError> {
    if !(3..=vision::MAX_VIEWS).contains(&view_count) {
        return Err(PipelineError::Usage {
            message: format!(
                "{name} {view_count}: at least 3 views are needed (a top view and one on each \
                 circle), at most {}",
                vision::MAX_VIEWS
            ),
        });
    }
    Ok(())
}

/// The visual hull's grid spacing (option `name`, m) against the box it is carved in
/// (`box_side`, m): at most [`MAX_HULL_CORNERS`] voxels.
pub fn check_hull_voxel(
    name: &str,
    hull_voxel: f64,
    box_side: Vector3,
) -> Result<(), PipelineError> {
    let voxels: f64 = box_side
        .iter()
        .map(|s| (s / hull_voxel).ceil().max(1.0) + 2.0)
        .product();
    if !(hull_voxel.is_finite() && hull_voxel > 0.0)
        || voxels.is_nan()
        || voxels > MAX_HULL_CORNERS as f64
    {
        return Err(PipelineError::Usage {
            message: format!(
                "{name} {hull_voxel}: must be > 0 and give at most {MAX_HULL_CORNERS} voxels over \
                 the object's box (MAX_HULL_CORNERS); this one gives {voxels:.3e}: use a coarser \
                 voxel"
            ),
        });
    }
    Ok(())
}

/// The box the visual hull of `mesh` is carved in: its bounding box grown by half its
/// diagonal.
pub fn hull_box_side(mesh: &TriangleMesh) -> Vector3 {
    let (lo, hi) = mesh.bounds();
    (hi - lo) + Vector3::repeat((hi - lo).norm() * 0.5)
}

/// Writes the files of the reconstruction `r` into `out`: the surface, the accuracy
/// against `mesh` and its visual hull on a grid of `hull_voxel` (m) when there is a mesh,
/// six pictures of the reticulum over an oblique view (rendered under `scene`) or the most
/// oblique photo, and `report.json`, whose content is returned. `label` names the object.
pub fn write_reconstruction_files(
    r: &VisualReconstruction,
    mesh: Option<&TriangleMesh>,
    label: &str,
    hull_voxel: f64,
    scene: &SceneParams,
    out: &Path,
) -> Result<ReconstructionFile, PipelineError> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let normals = &r.surface.normals;
    recon::mesh_export::write_ply(
        create_file(&out.join("surface.ply"))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;
    recon::mesh_export::write_obj(
        create_file(&out.join("surface.obj"))?,
        &r.surface.points,
        normals,
        &r.triangles,
    )?;

    // Accuracy against the object, and the carved visual hull as the silhouettes' best.
    let (acc, visual_hull) = match mesh {
        Some(mesh) => (
            Some(r.accuracy_against(mesh, ACCURACY_SAMPLES)?),
            Some(hull_comparison(r, mesh, hull_voxel, ACCURACY_SAMPLES)?),
        ),
        None => (None, None),
    };

    // Pictures: the reticulum at several times (like Fig. 3.10), over a side view of the
    // mesh framing it and the first (largest) snapshot, or over the most oblique photo.
    let first = r
        .snapshots
        .first()
        .map_or(&[][..], |(_, pts)| pts.as_slice());
    let (cam, view) = match mesh {
        Some(mesh) => {
            let (mut lo_box, mut hi_box) = mesh.bounds();
            for p in first {
                lo_box = lo_box.inf(p);
                hi_box = hi_box.sup(p);
            }
            oblique_view_framing(mesh, (lo_box, hi_box), Vector3::new(0.7, -0.6, 0.4), scene)?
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
        save_png(&picture, &out.join(&name))?;
        pictures.push(name);
    }

    let mm = |m: f64| m * 1e3;
    let c = r.preshape.centroid.point;
    let report = ReconstructionFile {
        object: label.to_string(),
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
    write_text(&out.join("report.json"), &pretty_json(&report)?)?;
    Ok(report)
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

/// One mesh to reconstruct, with the options of `grasp reconstruct` (defaults as there).
/// Unknown fields are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReconstructionRequest {
    /// The object mesh (OBJ or STL) in its own frame, z up; the table lies at its lowest z.
    pub mesh: PathBuf,
    /// Scale the mesh about its origin so its largest bounding-box side is this many metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_size: Option<f64>,
    /// Reticulum points n_s (default 1500; rounded to n² + 2, the real count is reported).
    #[serde(default = "default_points")]
    pub points: usize,
    /// Rendered views n_img (the top view plus two circles; default 13, at least 3).
    #[serde(default = "default_views")]
    pub view_count: usize,
    /// Grid spacing (m) of the visual hull the surface is also compared with (default 1 mm).
    #[serde(default = "default_voxel")]
    pub hull_voxel: f64,
}

fn default_points() -> usize {
    1500
}
fn default_views() -> usize {
    13
}
fn default_voxel() -> f64 {
    0.001
}

/// Checks `request` (each error names the field), renders the mesh's views, preshapes,
/// shrinks the reticulum onto the visual hull and writes the files into `out`
/// ([`write_reconstruction_files`]); returns `report.json`'s content.
pub fn write_reconstruction(
    request: &ReconstructionRequest,
    out: &Path,
) -> Result<ReconstructionFile, PipelineError> {
    check_points("points", request.points)?;
    check_view_count("view_count", request.view_count)?;
    let mesh = load_object(&request.mesh, request.fit_size)?;
    let mut params = VisualReconstructionParams::default();
    params.recon.n_points = request.points;
    let rest = request.view_count - 1;
    params.preshape.stations.n1 = rest.div_ceil(2);
    params.preshape.stations.n2 = rest / 2;
    let table = mesh.bounds().0.z;
    check_object_fits(&mesh, table, &params.preshape)?;
    check_hull_voxel("hull_voxel", request.hull_voxel, hull_box_side(&mesh))?;
    let r = visual_reconstruction(&mesh, table, &params)?;
    write_reconstruction_files(
        &r,
        Some(&mesh),
        &request.mesh.display().to_string(),
        request.hull_voxel,
        &params.preshape.scene,
        out,
    )
}
