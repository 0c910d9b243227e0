//! The picture of a planned grasp, like the thesis' Fig. 3.11: the reconstructed surface,
//! the floating points the fingertips visited (yellow), their approach paths (green) and
//! the final contacts (red), drawn from one camera.

use grasp_core::{Point3, Unit, Vector3};
use grasp_planner::TargetVisit;
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_line_segment_mut};
use vision::CameraModel;

/// `image` (a view of the object) with the surface's camera-facing triangle edges in grey,
/// each finger's visited floating points (δ_f along the normal) in yellow joined by its
/// path in green, the final approach (floating point → contact) in green, and the final
/// contacts as red discs. Points behind the camera are skipped.
pub fn grasp_picture(
    image: &GrayImage,
    camera: &CameraModel,
    surface: (&[Point3], &[[usize; 3]]),
    history: &[Vec<TargetVisit>],
    contacts: &[(Point3, Unit<Vector3>)],
    delta_f: f64,
) -> RgbImage {
    let (points, triangles) = surface;
    let mut img = RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let v = image.get_pixel(x, y)[0] / 2 + 64;
        Rgb([v, v, v])
    });
    let project = |p: &Point3| camera.project(p).map(|(u, v)| (u as f32, v as f32));
    let eye = camera.center();
    for t in triangles {
        let (p0, p1, p2) = (points[t[0]], points[t[1]], points[t[2]]);
        if (p1 - p0).cross(&(p2 - p0)).dot(&(eye - p0)) <= 0.0 {
            continue;
        }
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if let (Some(pa), Some(pb)) = (project(&points[a]), project(&points[b])) {
                draw_line_segment_mut(&mut img, pa, pb, Rgb([170, 170, 190]));
            }
        }
    }
    let yellow = Rgb([255, 220, 0]);
    let green = Rgb([40, 200, 60]);
    for visits in history {
        let floating: Vec<Option<(f32, f32)>> = visits
            .iter()
            .map(|v| project(&(v.position + v.normal.into_inner() * delta_f)))
            .collect();
        for w in floating.windows(2) {
            if let (Some(a), Some(b)) = (w[0], w[1]) {
                draw_line_segment_mut(&mut img, a, b, green);
            }
        }
        for p in floating.iter().flatten() {
            draw_filled_circle_mut(&mut img, (p.0 as i32, p.1 as i32), 2, yellow);
        }
    }
    for (p, n) in contacts {
        let above = project(&(p + n.into_inner() * delta_f));
        let at = project(p);
        if let (Some(a), Some(b)) = (above, at) {
            draw_line_segment_mut(&mut img, a, b, green);
        }
        if let Some(b) = at {
            draw_filled_circle_mut(&mut img, (b.0 as i32, b.1 as i32), 4, Rgb([230, 30, 30]));
        }
    }
    img
}
