//! Pictures of the reconstruction (like the thesis' Fig. 3.10): the reticulum drawn over the
//! object from a fixed viewpoint at several times.

use ab_glyph::PxScale;
use grasp_core::Point3;
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_line_segment_mut, draw_text_mut};
use imageproc::rect::Rect;
use vision::CameraModel;

use crate::plots::picture_font;

/// Text height of [`caption_picture`] (pixels).
const CAPTION_PX: f32 = 18.0;

/// Writes `lines` in the picture's top-left corner, black on a white band (DejaVu Sans,
/// 18 px), e.g. the reconstruction step and time of a reticulum picture.
pub fn caption_picture(img: &mut RgbImage, lines: &[&str]) {
    let Some(font) = picture_font() else {
        return;
    };
    let line_px = CAPTION_PX as i32 + 4;
    let width = lines
        .iter()
        .map(|l| imageproc::drawing::text_size(PxScale::from(CAPTION_PX), &font, l).0)
        .max()
        .unwrap_or(0);
    if width == 0 {
        return;
    }
    draw_filled_rect_mut(
        img,
        Rect::at(0, 0).of_size(width + 12, (line_px * lines.len() as i32 + 8) as u32),
        Rgb([255, 255, 255]),
    );
    for (k, line) in lines.iter().enumerate() {
        draw_text_mut(
            img,
            Rgb([0, 0, 0]),
            6,
            4 + line_px * k as i32,
            PxScale::from(CAPTION_PX),
            &font,
            line,
        );
    }
}

/// `image` (a view of the object) with the edges of the reticulum's camera-facing triangles
/// drawn in orange (the far side is left out so the object stays visible). Edges with an end
/// behind the camera are skipped.
pub fn reticulum_picture(
    image: &GrayImage,
    camera: &CameraModel,
    points: &[Point3],
    triangles: &[[usize; 3]],
) -> RgbImage {
    let mut img = RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let v = image.get_pixel(x, y)[0];
        Rgb([v, v, v])
    });
    let px: Vec<Option<(f32, f32)>> = points
        .iter()
        .map(|p| camera.project(p).map(|(u, v)| (u as f32, v as f32)))
        .collect();
    let eye = camera.center();
    for t in triangles {
        let (p0, p1, p2) = (points[t[0]], points[t[1]], points[t[2]]);
        if (p1 - p0).cross(&(p2 - p0)).dot(&(eye - p0)) <= 0.0 {
            continue; // faces away from the camera
        }
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            {
                if let (Some(pa), Some(pb)) = (px[a], px[b]) {
                    draw_line_segment_mut(&mut img, pa, pb, Rgb([255, 150, 30]));
                }
            }
        }
    }
    img
}
