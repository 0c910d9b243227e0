//! The oblique camera the pictures of `reconstruct` and `plan` are drawn from.

use grasp_pipeline::PipelineError;
use grasp_pipeline::grasp_core::{Camera, Point3, Vector3};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::vision::{self, CameraModel, SceneParams, VisionError};

/// A 640 × 480 pinhole camera (f = 525 px) looking at the centre of the object's bounding
/// box from `direction` (world frame, need not be unit), 1.6 box diagonals away, and its
/// rendered view of `mesh` under `scene`.
pub fn oblique_view(
    mesh: &TriangleMesh,
    direction: Vector3,
    scene: &SceneParams,
) -> Result<(CameraModel, image::GrayImage), PipelineError> {
    oblique_view_framing(mesh, mesh.bounds(), direction, scene)
}

/// [`oblique_view`] framing the box `(lo, hi)` (`world`, m) instead of the mesh's: e.g. the
/// mesh and the larger preshaped ellipsoid, so the first reticulum pictures are not
/// clipped.
pub fn oblique_view_framing(
    mesh: &TriangleMesh,
    (lo, hi): (Point3, Point3),
    direction: Vector3,
    scene: &SceneParams,
) -> Result<(CameraModel, image::GrayImage), PipelineError> {
    let mid: Point3 = nalgebra::center(&lo, &hi);
    let reach = 1.6 * (hi - lo).norm();
    let pose = vision::look_at(&(mid + direction.normalize() * reach), &mid)?;
    let cam = CameraModel::pinhole(
        Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, pose).map_err(VisionError::from)?,
    );
    let mut views = vision::render_views(mesh, &[cam], scene)?;
    let view = views.pop().ok_or_else(|| PipelineError::Internal {
        what: "the renderer returned no view for one camera".into(),
    })?;
    Ok((cam, view.image))
}

/// The photo the grasp picture is drawn over: the one whose optical axis is nearest to 45°
/// below the horizon (a view that shows the object's side and top, as the oblique render).
pub fn oblique_photo(cameras: &[CameraModel]) -> usize {
    let tilt = |c: &CameraModel| {
        let axis = c.pinhole.pose.rotation * Vector3::z();
        let below = (-axis.z).clamp(-1.0, 1.0).asin();
        (below - std::f64::consts::FRAC_PI_4).abs()
    };
    (0..cameras.len())
        .min_by(|&a, &b| tilt(&cameras[a]).total_cmp(&tilt(&cameras[b])))
        .unwrap_or(0)
}
