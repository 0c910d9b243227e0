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

/// Rays bounding the silhouette from outside: through the vertices of the convex hull of its
/// pixels' corners (computed from each row's outermost pixels, all four corners of each). A quadric's outline is convex in the undistorted image plane, so for an
/// undistorted camera it holds the silhouette iff it holds these rays — an exact test with a
/// few dozen rays per view. The hull is computed on the integer pixel corners (imageproc);
/// for a distorted camera its edges are also sampled every 2 pixels, since distortion bends
/// them.
pub fn boundary_rays(camera: &CameraModel, silhouette: &Silhouette) -> Vec<(Point3, Vector3)> {
    // The hull of all silhouette pixels is the hull of each row's leftmost and rightmost
    // pixels: only those are scanned.
    let m = &silhouette.mask;
    let w = m.width() as usize;
    let raw = m.as_raw();
    let b = silhouette.bbox;
    let (u0, u1) = (b.u_min as usize, b.u_max as usize);
    let mut corners: Vec<imageproc::point::Point<i64>> = Vec::new();
    for y in b.v_min as usize..=b.v_max as usize {
        let row = &raw[y * w + u0..=y * w + u1];
        let (Some(l), Some(r)) = (
            row.iter().position(|&p| p != 0),
            row.iter().rposition(|&p| p != 0),
        ) else {
            continue;
        };
        let yi = y as i64;
        for x in [u0 + l, u0 + r] {
            let xi = x as i64;
            for (cu, cv) in [(xi, yi), (xi + 1, yi), (xi + 1, yi + 1), (xi, yi + 1)] {
                corners.push(imageproc::point::Point::new(cu, cv));
            }
        }
    }
    // Neighbouring pixels share corners; exact duplicates break imageproc's hull ordering.
    corners.sort_unstable_by_key(|p| (p.x, p.y));
    corners.dedup();
    let hull = imageproc::geometry::convex_hull(corners);
    let mut pixels: Vec<(f64, f64)> = Vec::with_capacity(hull.len());
    for (k, p) in hull.iter().enumerate() {
        let (u, v) = (p.x as f64, p.y as f64);
        pixels.push((u, v));
        if !matches!(camera.distortion, crate::Distortion::None) {
            let q = hull[(k + 1) % hull.len()];
            let (du, dv) = (q.x as f64 - u, q.y as f64 - v);
            let steps = ((du * du + dv * dv).sqrt() / 2.0).floor() as usize;
            for s in 1..steps {
                let t = s as f64 / steps as f64;
                pixels.push((u + t * du, v + t * dv));
            }
        }
    }
    let o = camera.center();
    pixels
        .into_iter()
        .map(|(u, v)| (o, camera.ray(u, v).1.into_inner()))
        .collect()
}
