//! The picture of a planned grasp, like the thesis' Fig. 3.11: the reconstructed surface,
//! the floating points the fingertips visited (yellow), their approach paths (green) and
//! the final contacts (red) labelled with their fingers, the hand's final pose as a skeleton
//! (blue), a 5 cm scale bar and a legend that says where the view is from.

use ab_glyph::PxScale;
use grasp_core::{Point3, Unit, Vector3};
use grasp_planner::TargetVisit;
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_line_segment_mut, draw_text_mut};
use vision::CameraModel;

use crate::pictures::caption_picture;
use crate::plots::picture_font;

/// Length of the scale bar (m).
pub const SCALE_BAR_M: f64 = 0.05;

/// What [`annotate_grasp_picture`] adds to a [`grasp_picture`]: each contact's finger name
/// (in contact order), the hand's skeleton as `world` segments (e.g. each joint's parent
/// link origin to its child's, the palm pose applied), the point the scale bar is drawn at
/// (its length [`SCALE_BAR_M`] across the view) and the view's description.
#[derive(Debug, Clone, Copy)]
pub struct GraspAnnotations<'a> {
    /// Finger names, one per contact.
    pub finger_names: &'a [&'a str],
    /// The hand's links as segments (`world`, m).
    pub hand_skeleton: &'a [(Point3, Point3)],
    /// Where the scale bar is measured (`world`, e.g. the object's centre).
    pub scale_at: Point3,
    /// Where the camera looks from, e.g. "view from (0.7, −0.6, 0.8) toward the object".
    pub view: &'a str,
}

/// Draws `notes` over a [`grasp_picture`] `img` seen by `camera`: the hand's skeleton in
/// blue (under the contacts), each contact's finger name beside it, a [`SCALE_BAR_M`] bar
/// in the bottom-left corner (its pixel length measured at `scale_at`, across the view) and
/// a legend in the top-left corner.
pub fn annotate_grasp_picture(
    img: &mut RgbImage,
    camera: &CameraModel,
    contacts: &[(Point3, Unit<Vector3>)],
    notes: &GraspAnnotations<'_>,
) {
    let project = |p: &Point3| camera.project(p).map(|(u, v)| (u as f32, v as f32));
    let blue = Rgb([60, 90, 220]);
    for (a, b) in notes.hand_skeleton {
        if let (Some(pa), Some(pb)) = (project(a), project(b)) {
            draw_line_segment_mut(img, pa, pb, blue);
            draw_line_segment_mut(img, (pa.0 + 1.0, pa.1), (pb.0 + 1.0, pb.1), blue);
        }
    }
    // The contacts again, over the skeleton.
    for (p, _) in contacts {
        if let Some(b) = project(p) {
            draw_filled_circle_mut(img, (b.0 as i32, b.1 as i32), 4, Rgb([230, 30, 30]));
        }
    }
    let font = picture_font();
    if let Some(font) = &font {
        for ((p, _), name) in contacts.iter().zip(notes.finger_names) {
            if let Some((u, v)) = project(p) {
                draw_text_mut(
                    img,
                    Rgb([255, 255, 255]),
                    u as i32 + 7,
                    v as i32 - 8,
                    PxScale::from(16.0),
                    font,
                    name,
                );
            }
        }
    }
    // The scale bar: the pixel length of SCALE_BAR_M across the view at `scale_at`.
    let across = camera.pinhole.pose.rotation * Vector3::x();
    if let (Some(a), Some(b)) = (
        project(&notes.scale_at),
        project(&(notes.scale_at + across * SCALE_BAR_M)),
    ) {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let (x0, y0) = (12.0, img.height() as f32 - 16.0);
        for dy in 0..3 {
            let y = y0 + dy as f32;
            draw_line_segment_mut(img, (x0, y), (x0 + len, y), Rgb([255, 255, 255]));
        }
        if let Some(font) = &font {
            let label = format!("{:.0} cm", SCALE_BAR_M * 100.0);
            draw_text_mut(
                img,
                Rgb([255, 255, 255]),
                (x0 + len) as i32 + 6,
                y0 as i32 - 9,
                PxScale::from(16.0),
                font,
                &label,
            );
        }
    }
    caption_picture(
        img,
        &[
            notes.view,
            "yellow: visited floating points, green: their paths and the approach,",
            "red: contacts (finger named), blue: the hand at its final configuration",
        ],
    );
}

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
