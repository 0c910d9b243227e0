//! Detection (thesis Sec. 3.2): blob analysis on a top view finds the object; the camera is
//! then centred over the blob's centroid before the acquisition circles start.

use crate::camera_model::CameraModel;
use crate::colour_silhouette::view_silhouette;
use crate::error::VisionError;
use crate::renderer::RenderedView;
use crate::silhouette::{Silhouette, SilhouetteParams};
use grasp_core::{Point3, Pose, Translation3};

/// What the top view found.
#[derive(Debug, Clone)]
pub struct Detection {
    /// The object's silhouette in the top view.
    pub silhouette: Silhouette,
    /// Where the ray through the blob's centroid meets the table plane (`world`).
    pub table_point: Point3,
}

/// Finds the object in a top view (grey or colour, [`view_silhouette`]) and locates its
/// blob centroid on the table plane `z = table_height`.
pub fn detect_object(
    view: &RenderedView,
    camera: &CameraModel,
    table_height: f64,
    params: &SilhouetteParams,
) -> Result<Detection, VisionError> {
    let silhouette = view_silhouette(view, 0, params)?;
    let (o, d) = camera.ray(silhouette.centroid.0, silhouette.centroid.1);
    if d.z.abs() < 1e-9 {
        return Err(VisionError::InvalidParameter {
            name: "top camera tilt",
            value: d.z,
            expected: "a view ray that meets the table plane",
        });
    }
    let t = (table_height - o.z) / d.z;
    if t <= 0.0 {
        return Err(VisionError::ObjectNotInView { view: 0 });
    }
    Ok(Detection {
        table_point: o + d.into_inner() * t,
        silhouette,
    })
}

/// The top camera moved horizontally so that it is straight above `point`, keeping its
/// height and orientation.
pub fn center_over(camera_pose: &Pose, point: &Point3) -> Pose {
    let t = camera_pose.translation.vector;
    Pose::from_parts(
        Translation3::new(point.x, point.y, t.z),
        camera_pose.rotation,
    )
}
