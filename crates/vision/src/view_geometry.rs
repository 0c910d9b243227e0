//! Rays of a view's silhouette: through its bounding-box corners (for the preshape planes of
//! eq. (3.1)), through its centroid (for triangulation), and through its boundary pixels
//! (for the ellipsoid enlargement check).

use grasp_core::{Point3, Unit, Vector3};

use crate::camera_model::CameraModel;
use crate::silhouette::Silhouette;

/// Camera centre and the unit rays through the four bounding-box corners, in order around
/// the box (`world`), the box grown by `margin_px` pixels on every side. A margin of about
/// one pixel covers what pixel-centre sampling, blur and thresholding shave off the
/// silhouette, so the planes of eq. (3.1) bound the object rather than its sampled image.
pub fn bounding_box_rays(
    camera: &CameraModel,
    silhouette: &Silhouette,
    margin_px: f64,
) -> (Point3, [Vector3; 4]) {
    let c = silhouette.bbox.corners();
    let sign = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let r = |k: usize| {
        camera
            .ray(
                c[k].0 + sign[k].0 * margin_px,
                c[k].1 + sign[k].1 * margin_px,
            )
            .1
            .into_inner()
    };
    (camera.center(), [r(0), r(1), r(2), r(3)])
}

/// The ray through the silhouette's centroid.
pub fn centroid_ray(camera: &CameraModel, silhouette: &Silhouette) -> (Point3, Unit<Vector3>) {
    camera.ray(silhouette.centroid.0, silhouette.centroid.1)
}

/// Rays through the outer corners of the silhouette's boundary pixels (pixels of the
/// silhouette with a 4-neighbour outside it), subsampled to at most `max_rays` per view.
/// A boundary pixel's four corners are all used, so the rays bound the silhouette from
/// outside.
pub fn boundary_rays(
    camera: &CameraModel,
    silhouette: &Silhouette,
    max_rays: usize,
) -> Vec<(Point3, Vector3)> {
    let m = &silhouette.mask;
    let (w, h) = m.dimensions();
    let at = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < w as i64 && y < h as i64 && m.get_pixel(x as u32, y as u32)[0] != 0
    };
    let mut pixels = Vec::new();
    let b = silhouette.bbox;
    for y in b.v_min..=b.v_max {
        for x in b.u_min..=b.u_max {
            let (xi, yi) = (i64::from(x), i64::from(y));
            if at(xi, yi) && !(at(xi - 1, yi) && at(xi + 1, yi) && at(xi, yi - 1) && at(xi, yi + 1))
            {
                pixels.push((x, y));
            }
        }
    }
    let step = pixels.len().div_ceil(max_rays.max(1)).max(1);
    let o = camera.center();
    pixels
        .iter()
        .step_by(step)
        .flat_map(|&(x, y)| {
            let (x, y) = (f64::from(x), f64::from(y));
            [(x, y), (x + 1.0, y), (x + 1.0, y + 1.0), (x, y + 1.0)]
        })
        .map(|(u, v)| (o, camera.ray(u, v).1.into_inner()))
        .collect()
}
