//! Synthetic scenes: a triangle mesh rasterised into grayscale images for given cameras.
//!
//! Each view is rendered by projecting the mesh's vertices (with the camera's distortion)
//! and rasterising the projected triangles with a z-buffer (perspective-correct `1/z`
//! interpolation), sampling at pixel centres — no per-pixel ray casting. The object is
//! Lambert-shaded (flat, per face) against a textured gradient background, with a darker
//! shadow: the convex hull of the mesh projected along the light onto the table plane. Seeded noise
//! (xoshiro256++, triangular distribution with the requested standard deviation) and a Gaussian blur
//! (imageproc) follow, so the silhouette stage has real work. The plain object masks are
//! returned as well.

use grasp_core::{Point3, Vector3};
use image::{GrayImage, RgbImage};
use rand::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

use crate::camera_model::CameraModel;
use crate::error::VisionError;
use crate::gaussian_blur::gaussian_blur;
use crate::photo_look::{PhotoLook, render_photo};
use triangle_mesh::TriangleMesh;

/// The darker region cast by the object.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Shadow {
    /// No shadow.
    None,
    /// The object's shadow on the horizontal plane `z = height` (`world`, m), lowering the
    /// background by `darkening` gray levels.
    OnPlane {
        /// Plane height (m).
        height: f64,
        /// Gray levels subtracted.
        darkening: f64,
    },
}

/// Parameters of [`render_views`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneParams {
    /// Unit direction **toward** the light, `world` (default `(0.3, −0.2, 1)` normalised).
    pub light_direction: Vector3,
    /// Object gray level at grazing light (default 150).
    pub object_ambient: f64,
    /// Extra gray level under direct light (default 90).
    pub object_diffuse: f64,
    /// Background gray level at the image top (default 45).
    pub background_top: f64,
    /// Background gray level at the image bottom (default 80).
    pub background_bottom: f64,
    /// Amplitude of the background texture (gray levels, default 12).
    pub texture_amplitude: f64,
    /// Period of the background texture (pixels, default 23).
    pub texture_period: f64,
    /// The shadow (default: on the plane z = 0, 30 gray levels).
    pub shadow: Shadow,
    /// Noise standard deviation (gray levels, default 4; 0 for none).
    pub noise_sigma: f64,
    /// Gaussian blur sigma (pixels, default 0.7; 0 for none).
    pub blur_sigma: f64,
    /// Noise seed (default 1).
    pub seed: u64,
    /// What the views look like (default [`SceneLook::Grey`], the thesis' renders).
    pub look: SceneLook,
}

/// What a rendered view looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SceneLook {
    /// The grey renders of the module docs: a Lambert-shaded object on a textured gradient,
    /// a hard shadow `darkening` grey levels deep.
    Grey,
    /// Colour views made to look like photos (a textured wooden table, uneven light, a
    /// soft shadow, noise, blur, JPEG artefacts; [`PhotoLook`]), with the same view of
    /// the empty table beside each.
    Photo(PhotoLook),
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            light_direction: Vector3::new(0.3, -0.2, 1.0).normalize(),
            object_ambient: 150.0,
            object_diffuse: 90.0,
            background_top: 45.0,
            background_bottom: 80.0,
            texture_amplitude: 12.0,
            texture_period: 23.0,
            shadow: Shadow::OnPlane {
                height: 0.0,
                darkening: 30.0,
            },
            noise_sigma: 4.0,
            blur_sigma: 0.7,
            seed: 1,
            look: SceneLook::Grey,
        }
    }
}

impl SceneParams {
    fn validate(&self) -> Result<(), VisionError> {
        let nonneg = [
            ("object_ambient", self.object_ambient),
            ("object_diffuse", self.object_diffuse),
            ("texture_amplitude", self.texture_amplitude),
            ("noise_sigma", self.noise_sigma),
            ("blur_sigma", self.blur_sigma),
            ("background_top", self.background_top),
            ("background_bottom", self.background_bottom),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(VisionError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        if !(self.texture_period.is_finite() && self.texture_period > 0.0) {
            return Err(VisionError::InvalidParameter {
                name: "texture_period",
                value: self.texture_period,
                expected: "> 0",
            });
        }
        if self.light_direction.iter().any(|v| !v.is_finite())
            || self.light_direction.norm() < 1e-12
        {
            return Err(VisionError::InvalidParameter {
                name: "light_direction",
                value: self.light_direction.norm(),
                expected: "a finite non-zero vector",
            });
        }
        if let SceneLook::Photo(look) = &self.look {
            look.validate()?;
        }
        Ok(())
    }
}

/// One view: rendered, or a photo.
#[derive(Debug, Clone)]
pub struct RenderedView {
    /// The grayscale image (object, background, shadow, noise, blur); for a colour view,
    /// its luma (ITU-R BT.601 weights, the `image` crate's).
    pub image: GrayImage,
    /// The exact object mask (255 object, 0 elsewhere), before noise and blur; empty (0 × 0
    /// pixels) for a photo, which has no ground truth.
    pub mask: GrayImage,
    /// The colour image (sRGB, 8 bits a channel), when the view has one: a photo in colour,
    /// or a [`SceneLook::Photo`] render. Segmentation then works on colour
    /// ([`view_silhouette`](crate::view_silhouette)).
    pub colour: Option<RgbImage>,
    /// The same view of the table without the object (a photo taken from the same camera
    /// pose before the object was set down), when there is one: segmentation then compares
    /// each pixel with it instead of with the image border's colours.
    pub empty_table: Option<RgbImage>,
}

impl RenderedView {
    /// A grey view with no ground truth, such as a grey photo: its `mask` is empty.
    pub fn photo(image: GrayImage) -> Self {
        Self {
            image,
            mask: GrayImage::new(0, 0),
            colour: None,
            empty_table: None,
        }
    }

    /// A colour photo (no ground truth), with the photo of the empty table from the same
    /// pose when there is one.
    pub fn colour_photo(colour: RgbImage, empty_table: Option<RgbImage>) -> Self {
        Self {
            image: image::DynamicImage::ImageRgb8(colour.clone()).to_luma8(),
            mask: GrayImage::new(0, 0),
            colour: Some(colour),
            empty_table,
        }
    }

    /// Whether the view has its exact object mask (a render) or not (a photo).
    pub fn has_mask(&self) -> bool {
        self.mask.width() > 0
    }
}

/// Rasterises `triangles` (given by camera-frame vertices) into `depth` (1/z buffer) and
/// calls `shade(triangle index, pixel index)` for each pixel a triangle wins.
pub(crate) fn rasterize(
    camera: &CameraModel,
    cam_vertices: &[Point3],
    pixels: &[Option<(f64, f64)>],
    triangles: &[[u32; 3]],
    inv_depth: &mut [f64],
    mut shade: impl FnMut(usize, usize),
) {
    let (w, h) = (camera.pinhole.width as i64, camera.pinhole.height as i64);
    for (ti, t) in triangles.iter().enumerate() {
        let (Some(a), Some(b), Some(c)) = (
            pixels[t[0] as usize],
            pixels[t[1] as usize],
            pixels[t[2] as usize],
        ) else {
            continue; // a vertex behind the camera: the triangle is not drawn
        };
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area.abs() < 1e-12 {
            continue;
        }
        let iz = [
            1.0 / cam_vertices[t[0] as usize].z,
            1.0 / cam_vertices[t[1] as usize].z,
            1.0 / cam_vertices[t[2] as usize].z,
        ];
        let x0 = (a.0.min(b.0).min(c.0) - 0.5).floor().max(0.0) as i64;
        let x1 = (a.0.max(b.0).max(c.0) - 0.5).ceil().min((w - 1) as f64) as i64;
        let y0 = (a.1.min(b.1).min(c.1) - 0.5).floor().max(0.0) as i64;
        let y1 = (a.1.max(b.1).max(c.1) - 0.5).ceil().min((h - 1) as f64) as i64;
        if x0 > x1 || y0 > y1 {
            continue;
        }
        let inv_area = 1.0 / area;
        for y in y0..=y1 {
            let py = y as f64 + 0.5;
            // A triangle's pixels in a row are contiguous (it is convex): the scan ends at
            // the first pixel outside after one inside.
            let mut entered = false;
            // (Worth its three divisions only on wide triangles: the shadow's fan, close-ups.)
            let wide = x1 - x0 > 16;
            let entry = if wide { row_entry(a, b, c, py) } else { None };
            let start = entry.map_or(x0, |left| {
                // A pixel whose centre lies more than a pixel left of where the row line
                // enters the triangle fails the exact test below (its weights are off by
                // far more than rounding), so the scan may start there.
                let first = (left - 1.5).floor();
                if first > x0 as f64 { first as i64 } else { x0 }
            });
            for x in start..=x1 {
                let px = x as f64 + 0.5;
                let w0 = ((b.0 - px) * (c.1 - py) - (b.1 - py) * (c.0 - px)) * inv_area;
                let w1 = ((c.0 - px) * (a.1 - py) - (c.1 - py) * (a.0 - px)) * inv_area;
                let w2 = 1.0 - w0 - w1;
                // One branch, not three: `|`, not `||` (the same test).
                let outside = (w0 < 0.0) | (w1 < 0.0) | (w2 < 0.0);
                if outside {
                    if entered {
                        break;
                    }
                    continue;
                }
                entered = true;
                let z = w0 * iz[0] + w1 * iz[1] + w2 * iz[2];
                let idx = (y * w + x) as usize;
                if z > inv_depth[idx] {
                    inv_depth[idx] = z;
                    shade(ti, idx);
                }
            }
        }
    }
}

/// The smallest x at which the line `y = py` meets an edge of the triangle `a b c` (pixel
/// coordinates), counting an edge whose y-range reaches within 1e-6 px of the line at its
/// nearer end; `None` when the line misses the triangle's y-range by more than that. Used
/// only to skip pixels far to the left of the triangle: the rasteriser keeps its exact
/// test for every pixel it visits.
fn row_entry(a: (f64, f64), b: (f64, f64), c: (f64, f64), py: f64) -> Option<f64> {
    let mut left: Option<f64> = None;
    for (p, q) in [(a, b), (b, c), (c, a)] {
        let (lo, hi) = (p.1.min(q.1), p.1.max(q.1));
        if py < lo - 1e-6 || py > hi + 1e-6 {
            continue;
        }
        // A nearly horizontal edge: its leftmost end (interpolating would amplify the
        // rounding of `py − p.y` by 1/(q.y − p.y)).
        let x = if hi - lo > 1e-6 {
            let t = ((py - p.1) / (q.1 - p.1)).clamp(0.0, 1.0);
            p.0 + t * (q.0 - p.0)
        } else {
            p.0.min(q.0)
        };
        left = Some(left.map_or(x, |l| l.min(x)));
    }
    left
}

pub(crate) fn project_all(
    camera: &CameraModel,
    vertices: &[Point3],
) -> (Vec<Point3>, Vec<Option<(f64, f64)>>) {
    let inv = camera.pinhole.pose.inverse();
    let cam: Vec<Point3> = vertices.iter().map(|v| inv * v).collect();
    let px = cam
        .iter()
        .map(|p| {
            if p.z > 1e-6 {
                camera.project_camera_frame(p)
            } else {
                None
            }
        })
        .collect();
    (cam, px)
}

/// The exact object mask of `mesh` seen by `camera` (255 object, 0 elsewhere).
pub fn render_mask(mesh: &TriangleMesh, camera: &CameraModel) -> GrayImage {
    let (w, h) = (camera.pinhole.width, camera.pinhole.height);
    let mut mask = GrayImage::new(w, h);
    let mut depth = vec![0.0; (w * h) as usize];
    let (cam, px) = project_all(camera, &mesh.vertices);
    let buf = mask.as_mut();
    rasterize(camera, &cam, &px, &mesh.triangles, &mut depth, |_, i| {
        buf[i] = 255
    });
    mask
}

/// Renders `mesh` (in `world`) for every camera; see the module docs.
///
/// Errors on invalid parameters or when the object is entirely behind a camera
/// ([`VisionError::ObjectNotInView`]).
pub fn render_views(
    mesh: &TriangleMesh,
    cameras: &[CameraModel],
    params: &SceneParams,
) -> Result<Vec<RenderedView>, VisionError> {
    params.validate()?;
    let light = params.light_direction.normalize();
    let face_gray: Vec<f64> = mesh
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (
                mesh.vertices[t[0] as usize],
                mesh.vertices[t[1] as usize],
                mesh.vertices[t[2] as usize],
            );
            let n = (b - a).cross(&(c - a));
            let lambert = if n.norm() > 0.0 {
                n.normalize().dot(&light).abs()
            } else {
                0.0
            };
            params.object_ambient + params.object_diffuse * lambert
        })
        .collect();
    let shadow: Option<(TriangleMesh, f64)> = match params.shadow {
        Shadow::OnPlane { height, darkening } => {
            shadow_polygon(mesh, &light, height).map(|m| (m, darkening))
        }
        Shadow::None => None,
    };

    // Views are independent: render them in parallel (deterministic: each view has its own
    // seeded noise stream).
    match &params.look {
        SceneLook::Grey => cameras
            .par_iter()
            .enumerate()
            .map(|(view, camera)| {
                render_one(mesh, view, camera, params, &face_gray, shadow.as_ref())
            })
            .collect(),
        SceneLook::Photo(look) => {
            // The table is the shadow's plane, or the plane under the object's lowest point.
            let table_height = match params.shadow {
                Shadow::OnPlane { height, .. } => height,
                Shadow::None => mesh.bounds().0.z,
            };
            let shadow = shadow.map(|(m, _)| m);
            cameras
                .par_iter()
                .enumerate()
                .map(|(view, camera)| {
                    render_photo(
                        mesh,
                        view,
                        camera,
                        params,
                        look,
                        table_height,
                        shadow.as_ref(),
                    )
                })
                .collect()
        }
    }
}

/// The object's shadow on the plane `z = height` (`world`) under the light toward `light`:
/// the convex hull of the vertices slid along the light onto the plane (exact for convex
/// objects, the shadow's outline otherwise), as a triangle fan; `None` under a light
/// parallel to the plane.
pub(crate) fn shadow_polygon(
    mesh: &TriangleMesh,
    light: &Vector3,
    height: f64,
) -> Option<TriangleMesh> {
    if light.z.abs() <= 1e-6 {
        return None;
    }
    let slid: Vec<(f64, f64)> = mesh
        .vertices
        .iter()
        .map(|v| {
            let t = (v.z - height) / light.z;
            (v.x - t * light.x, v.y - t * light.y)
        })
        .collect();
    // imageproc's hull compares cross products in i32: on a grid of 2¹⁴ cells across
    // the shadow's extent (18 µm for a 30 cm shadow) they stay below 2²⁹ at any scale
    // of the object (a fixed 0.1 mm grid overflowed them from a few metres on).
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &(x, y) in &slid {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let extent = (hi.0 - lo.0).max(hi.1 - lo.1);
    let cell = extent.max(f64::MIN_POSITIVE) / f64::from(1u32 << 14);
    let grid_ok = extent.is_finite() && cell.is_finite() && cell > 0.0;
    let pts: Vec<imageproc::point::Point<i64>> = if grid_ok {
        slid.iter()
            .map(|(x, y)| {
                imageproc::point::Point::new(
                    ((x - lo.0) / cell).round() as i64,
                    ((y - lo.1) / cell).round() as i64,
                )
            })
            .collect()
    } else {
        Vec::new()
    };
    // Exact duplicates break imageproc's hull ordering: remove them first.
    let mut pts = pts;
    pts.sort_unstable_by_key(|p| (p.x, p.y));
    pts.dedup();
    let hull = if pts.len() >= 3 {
        imageproc::geometry::convex_hull(pts)
    } else {
        Vec::new()
    };
    let vertices: Vec<Point3> = hull
        .iter()
        .map(|p| Point3::new(lo.0 + p.x as f64 * cell, lo.1 + p.y as f64 * cell, height))
        .collect();
    let triangles: Vec<[u32; 3]> = (1..vertices.len().saturating_sub(1))
        .map(|k| [0, k as u32, k as u32 + 1])
        .collect();
    (!triangles.is_empty()).then_some(TriangleMesh {
        vertices,
        triangles,
    })
}

/// Adds triangular noise of standard deviation `sigma` (the sum of two uniforms on
/// [−√6σ/2, √6σ/2]) to `values`, from the xoshiro256++ stream of `(seed, stream)`.
fn add_noise(values: &mut [f32], sigma: f64, seed: u64, stream: u64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(
        seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(stream),
    );
    let half = (6.0f64.sqrt() * sigma / 2.0) as f32;
    let scale = 2.0 * half / 65535.0;
    for chunk in values.chunks_mut(2) {
        let r = rng.next_u64();
        for (j, g) in chunk.iter_mut().enumerate() {
            let a = ((r >> (32 * j)) & 0xFFFF) as f32;
            let b = ((r >> (32 * j + 16)) & 0xFFFF) as f32;
            *g += (a + b) * scale - 2.0 * half;
        }
    }
}

/// `values` with the scene's noise (stream `stream`, [`add_noise`]), rounded and clamped to
/// 8-bit levels.
pub(crate) fn noisy_bytes(mut values: Vec<f32>, params: &SceneParams, stream: u64) -> Vec<u8> {
    if params.noise_sigma > 0.0 {
        add_noise(&mut values, params.noise_sigma, params.seed, stream);
    }
    values.iter().map(|&g| level(g)).collect()
}

/// `g.round().clamp(0.0, 255.0) as u8` (halves away from zero), without the libm call
/// `f32::round` is on x86-64's baseline: truncation and the exact fraction `g − ⌊g⌋`
/// (exact for 0 < g < 2²³), so the loop vectorises.
#[inline]
fn level(g: f32) -> u8 {
    // NaN clamps to NaN and casts to 0, as `round` then `as u8` does.
    let c = g.clamp(0.0, 255.0);
    let t = c as i32;
    (t + i32::from(c - t as f32 >= 0.5)) as u8
}

fn render_one(
    mesh: &TriangleMesh,
    view: usize,
    camera: &CameraModel,
    params: &SceneParams,
    face_gray: &[f64],
    shadow: Option<&(TriangleMesh, f64)>,
) -> Result<RenderedView, VisionError> {
    let (w, h) = (camera.pinhole.width, camera.pinhole.height);
    let n = (w * h) as usize;
    let (cam, px) = project_all(camera, &mesh.vertices);
    if cam.iter().all(|p| p.z <= 1e-6) {
        return Err(VisionError::ObjectNotInView { view });
    }
    // Background: vertical gradient + a smooth separable texture, in image space.
    let k = std::f64::consts::TAU / params.texture_period;
    let amp = 0.5 * params.texture_amplitude;
    let sx: Vec<f32> = (0..w)
        .map(|x| (amp * (k * f64::from(x)).sin()) as f32)
        .collect();
    let cx: Vec<f32> = (0..w)
        .map(|x| (amp * (k * 0.5 * f64::from(x)).cos()) as f32)
        .collect();
    let mut gray = vec![0f32; n];
    for (y, row) in gray.chunks_exact_mut(w as usize).enumerate() {
        let g = (params.background_top
            + (params.background_bottom - params.background_top) * (y as f64 / f64::from(h)))
            as f32;
        let sy = (k * y as f64 * 0.7).sin() as f32;
        for ((px, a), b) in row.iter_mut().zip(&sx).zip(&cx) {
            *px = g + a + sy * b;
        }
    }
    // One depth buffer, for the shadow and then for the object.
    let mut depth = vec![0.0; n];
    if let Some((shadow_mesh, darkening)) = shadow {
        let (scam, spx) = project_all(camera, &shadow_mesh.vertices);
        let mut shadowed = vec![false; n];
        rasterize(
            camera,
            &scam,
            &spx,
            &shadow_mesh.triangles,
            &mut depth,
            |_, i| shadowed[i] = true,
        );
        for (g, s) in gray.iter_mut().zip(&shadowed) {
            if *s {
                *g -= *darkening as f32;
            }
        }
    }
    depth.fill(0.0);
    let mut mask = GrayImage::new(w, h);
    {
        let m = mask.as_mut();
        rasterize(camera, &cam, &px, &mesh.triangles, &mut depth, |ti, i| {
            gray[i] = face_gray[ti] as f32;
            m[i] = 255;
        });
    }
    let bytes = noisy_bytes(gray, params, view as u64);
    let mut image = GrayImage::from_raw(w, h, bytes).expect("buffer has w·h pixels");
    if params.blur_sigma > 0.0 {
        image = gaussian_blur(&image, params.blur_sigma as f32);
    }
    Ok(RenderedView {
        image,
        mask,
        colour: None,
        empty_table: None,
    })
}

#[cfg(test)]
mod level_tests {
    use super::level;

    #[test]
    fn level_is_round_then_clamp() {
        let mut g = -3.0f32;
        while g < 260.0 {
            for v in [
                g,
                f32::from_bits(g.to_bits() + 1),
                f32::from_bits(g.to_bits().wrapping_sub(1)),
            ] {
                assert_eq!(level(v), v.round().clamp(0.0, 255.0) as u8, "{v}");
            }
            g += 0.125;
        }
        for v in [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.49999997,
            254.49998,
            254.5,
        ] {
            assert_eq!(level(v), v.round().clamp(0.0, 255.0) as u8, "{v}");
        }
    }
}
