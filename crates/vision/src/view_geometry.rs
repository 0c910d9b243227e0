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
/// few dozen rays per view. The hull is computed on the integer pixel corners
/// ([`pixel_corner_hull`]); for a distorted camera its edges are also sampled every 2 pixels,
/// since distortion bends them.
pub fn boundary_rays(camera: &CameraModel, silhouette: &Silhouette) -> Vec<(Point3, Vector3)> {
    let hull = pixel_corner_hull(silhouette);
    let mut pixels: Vec<(f64, f64)> = Vec::with_capacity(hull.len());
    for (k, &(x, y)) in hull.iter().enumerate() {
        let (u, v) = (x as f64, y as f64);
        pixels.push((u, v));
        if !matches!(camera.distortion, crate::Distortion::None) {
            let q = hull[(k + 1) % hull.len()];
            let (du, dv) = (q.0 as f64 - u, q.1 as f64 - v);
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

/// The convex hull of the corners of a silhouette's pixels: its vertices in order around it
/// (from the top-left one, clockwise as the image is displayed: u right, v down), without
/// collinear points; empty for an empty mask. Pixel `(u, v)` has corners `(u, v)`, `(u + 1, v)`, `(u, v + 1)` and
/// `(u + 1, v + 1)`.
///
/// Only each row's outermost pixels matter, and at each corner height `y` the hull can only
/// use the leftmost and the rightmost corner of the rows `y − 1` and `y`: those points come
/// sorted by `(y, u)`, so Andrew's monotone chain needs no sort — O(rows) per silhouette.
pub fn pixel_corner_hull(silhouette: &Silhouette) -> Vec<(i64, i64)> {
    let m = &silhouette.mask;
    let w = m.width() as usize;
    let raw = m.as_raw();
    let b = silhouette.bbox;
    let (u0, u1) = (b.u_min as usize, b.u_max as usize);
    if raw.is_empty() || b.v_min > b.v_max || u0 > u1 {
        return Vec::new();
    }
    // Per row of the box: the outermost pixels (`None` for an empty row).
    let extremes: Vec<Option<(i64, i64)>> = (b.v_min as usize..=b.v_max as usize)
        .map(|y| {
            let row = &raw[y * w + u0..=y * w + u1];
            Some((
                (u0 + row.iter().position(|&p| p != 0)?) as i64,
                (u0 + row.iter().rposition(|&p| p != 0)?) as i64 + 1,
            ))
        })
        .collect();
    // Corner heights y = v_min ..= v_max + 1: rows y − 1 and y touch height y.
    let mut points: Vec<(i64, i64)> = Vec::with_capacity(2 * extremes.len() + 2);
    for k in 0..=extremes.len() {
        let above = k.checked_sub(1).and_then(|i| extremes[i]);
        let below = extremes.get(k).copied().flatten();
        let (l, r) = match (above, below) {
            (Some(a), Some(c)) => (a.0.min(c.0), a.1.max(c.1)),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => continue,
        };
        let y = i64::from(b.v_min) + k as i64;
        points.push((l, y));
        if r != l {
            points.push((r, y));
        }
    }
    if points.len() < 3 {
        return points;
    }
    // Andrew's monotone chain on points sorted by (y, u): one chain down the right side,
    // one back up the left; a turn that is not strictly convex is dropped.
    let cross = |o: (i64, i64), a: (i64, i64), b: (i64, i64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(i64, i64)> = Vec::with_capacity(points.len() + 1);
    for (pass, chain) in [&points[..], &points[..points.len() - 1]]
        .into_iter()
        .enumerate()
    {
        // The second chain never pops into the first.
        let floor = if pass == 0 { 2 } else { hull.len() + 1 };
        let mut push = |p: (i64, i64)| {
            while hull.len() >= floor && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0 {
                hull.pop();
            }
            hull.push(p);
        };
        if pass == 0 {
            chain.iter().for_each(|&p| push(p));
        } else {
            chain.iter().rev().for_each(|&p| push(p));
        }
    }
    // The last point pushed is the first one again.
    hull.pop();
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma};
    use proptest::prelude::*;

    use crate::silhouette::silhouette_of_mask as silhouette;

    /// imageproc's hull of every corner of every set pixel (deduplicated), as a sorted set.
    fn reference(mask: &GrayImage) -> Vec<(i64, i64)> {
        let mut corners = Vec::new();
        for (u, v, p) in mask.enumerate_pixels() {
            if p[0] != 0 {
                let (u, v) = (i64::from(u), i64::from(v));
                for c in [(u, v), (u + 1, v), (u, v + 1), (u + 1, v + 1)] {
                    corners.push(imageproc::point::Point::new(c.0, c.1));
                }
            }
        }
        corners.sort_unstable_by_key(|p| (p.x, p.y));
        corners.dedup();
        let mut hull: Vec<(i64, i64)> = imageproc::geometry::convex_hull(corners)
            .into_iter()
            .map(|p| (p.x, p.y))
            .collect();
        hull.sort_unstable();
        hull
    }

    #[test]
    fn a_single_pixel_and_a_rectangle() {
        let one = GrayImage::from_fn(5, 4, |u, v| Luma([u8::from((u, v) == (2, 1)) * 255]));
        assert_eq!(
            pixel_corner_hull(&silhouette(one)),
            [(2, 1), (3, 1), (3, 2), (2, 2)]
        );
        let rect = GrayImage::from_fn(9, 7, |u, v| {
            Luma([u8::from((2..6).contains(&u) && (1..4).contains(&v)) * 255])
        });
        let mut hull = pixel_corner_hull(&silhouette(rect));
        assert_eq!(hull.len(), 4, "{hull:?}");
        hull.sort_unstable();
        assert_eq!(hull, [(2, 1), (2, 4), (6, 1), (6, 4)]);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        /// The O(rows) hull equals imageproc's hull of all pixel corners, on random blobs
        /// (with holes, gaps between rows and isolated pixels), and is convex in order.
        #[test]
        fn the_row_hull_equals_the_hull_of_all_corners(
            w in 1u32..24, h in 1u32..24, density in 0.05f64..0.9, seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mask = GrayImage::from_fn(w, h, |_, _| Luma([u8::from(rng.random_bool(density)) * 255]));
            prop_assume!(mask.pixels().any(|p| p[0] != 0));
            let want = reference(&mask);
            let got = pixel_corner_hull(&silhouette(mask));
            let n = got.len();
            for k in 0..n {
                let (o, a, b) = (got[k], got[(k + 1) % n], got[(k + 2) % n]);
                let turn = (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
                prop_assert!(turn > 0, "not strictly convex at {k}: {got:?}");
            }
            let mut sorted = got.clone();
            sorted.sort_unstable();
            prop_assert_eq!(sorted, want);
        }
    }
}
