//! Pictures of the visual preshape: silhouettes with their bounding boxes (like the thesis'
//! Fig. 3.4) and the preshaped ellipsoid's outline over each view.

use grasp_core::Ellipsoid;
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::draw_hollow_rect_mut;
use imageproc::rect::Rect;
use vision::{BoundingBox, CameraModel, Silhouette};

const RED: Rgb<u8> = Rgb([230, 40, 40]);
const GREEN: Rgb<u8> = Rgb([40, 220, 60]);

fn draw_box(img: &mut RgbImage, b: &BoundingBox) {
    draw_hollow_rect_mut(
        img,
        Rect::at(b.u_min as i32, b.v_min as i32).of_size(b.width(), b.height()),
        RED,
    );
}

/// The silhouette (white on black) with its bounding box in red.
pub fn silhouette_picture(s: &Silhouette) -> RgbImage {
    let mut img = RgbImage::from_fn(s.mask.width(), s.mask.height(), |x, y| {
        let v = s.mask.get_pixel(x, y)[0];
        Rgb([v, v, v])
    });
    draw_box(&mut img, &s.bbox);
    img
}

/// The view with the silhouette's bounding box (red) and the outline of `ellipsoid` as seen
/// by `camera` (green): pixels whose ray meets the ellipsoid next to pixels whose ray misses.
pub fn ellipsoid_overlay(
    image: &GrayImage,
    camera: &CameraModel,
    s: &Silhouette,
    ellipsoid: &Ellipsoid,
) -> RgbImage {
    let (w, h) = image.dimensions();
    let hit: Vec<bool> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (o, d) = camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5);
            ellipsoid.line_scale(&o, &d) <= 1.0 && (ellipsoid.center - o).dot(&d) > 0.0
        })
        .collect();
    let mut img = RgbImage::from_fn(w, h, |x, y| {
        let v = image.get_pixel(x, y)[0];
        Rgb([v, v, v])
    });
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let edge =
                (x + 1 < w && hit[i] != hit[i + 1]) || (y + 1 < h && hit[i] != hit[i + w as usize]);
            if edge {
                img.put_pixel(x, y, GREEN);
            }
        }
    }
    draw_box(&mut img, &s.bbox);
    img
}
