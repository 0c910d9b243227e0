//! Photo-like renders ([`SceneLook::Photo`](crate::SceneLook::Photo)): what a webcam over a
//! wooden table sees, so the colour segmentation is tested on what photos do to it.
//!
//! Each pixel's ray meets the table plane (`world`, z up) at a point whose colour is a
//! wooden plank: planks of [`PhotoLook::plank_width`] run along world x, alternately light
//! and dark wood, each with its own tone, a wavy grain and a dark groove between planks —
//! strong texture at the object's own scale. The light is uneven: a lamp's pool of light
//! (Gaussian fall-off about the world origin) and lens vignetting. The object is
//! Lambert-shaded per face with a small specular highlight, in its albedo's colour. Its
//! shadow (the polygon of the grey renderer) is soft: its edge is blurred by
//! [`PhotoLook::shadow_softness_px`] and it removes [`PhotoLook::shadow_strength`] of the
//! direct light, so the table keeps its colour there. Per-channel noise, a Gaussian blur
//! and a JPEG round trip at [`PhotoLook::jpeg_quality`] follow. The same camera's view of
//! the empty table (own noise) comes with each view.

use grasp_core::{Point3, Vector3};
use image::{GrayImage, RgbImage};

use crate::camera_model::CameraModel;
use crate::error::VisionError;
use crate::gaussian_blur::gaussian_blur;
use crate::renderer::{RenderedView, SceneParams, noisy_bytes, project_all, rasterize};
use triangle_mesh::TriangleMesh;

/// The look of [`SceneLook::Photo`](crate::SceneLook::Photo) renders; `Default` gives the
/// documented values (a blue object on a wooden table). Colours are linear reflectances in
/// `[0, 1]` per channel (red, green, blue).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhotoLook {
    /// The object's albedo (default `[0.10, 0.25, 0.75]`, blue).
    pub object_albedo: [f64; 3],
    /// The light planks' wood (default `[0.72, 0.52, 0.33]`).
    pub plank_light: [f64; 3],
    /// The dark planks' wood (default `[0.50, 0.32, 0.18]`).
    pub plank_dark: [f64; 3],
    /// Plank width (m, default 0.035); the planks run along world x.
    pub plank_width: f64,
    /// Relative amplitude of the wood grain (default 0.12).
    pub grain_amplitude: f64,
    /// Grey level of an albedo-1 surface under full direct light (default 235).
    pub light_level: f64,
    /// Share of the light that is ambient, reaching every surface (default 0.35).
    pub ambient: f64,
    /// Radius (m, the Gaussian's sigma) of the lamp's pool of light about the world
    /// origin (default 0.4).
    pub light_pool_radius: f64,
    /// Lens vignetting: the relative fall-off at the image corners (default 0.3).
    pub vignetting: f64,
    /// Share of the direct light the object's shadow blocks (default 0.5).
    pub shadow_strength: f64,
    /// Gaussian sigma of the shadow's penumbra (pixels, default 5).
    pub shadow_softness_px: f64,
    /// JPEG quality of the in-memory round trip (1..=100, default 80).
    pub jpeg_quality: u8,
}

impl Default for PhotoLook {
    fn default() -> Self {
        Self {
            object_albedo: [0.10, 0.25, 0.75],
            plank_light: [0.72, 0.52, 0.33],
            plank_dark: [0.50, 0.32, 0.18],
            plank_width: 0.035,
            grain_amplitude: 0.12,
            light_level: 235.0,
            ambient: 0.35,
            light_pool_radius: 0.4,
            vignetting: 0.3,
            shadow_strength: 0.5,
            shadow_softness_px: 5.0,
            jpeg_quality: 80,
        }
    }
}

impl PhotoLook {
    pub(crate) fn validate(&self) -> Result<(), VisionError> {
        let colours = self
            .object_albedo
            .iter()
            .chain(&self.plank_light)
            .chain(&self.plank_dark);
        for &value in colours {
            if !(0.0..=1.0).contains(&value) {
                return Err(VisionError::InvalidParameter {
                    name: "PhotoLook colour",
                    value,
                    expected: "a reflectance in [0, 1]",
                });
            }
        }
        let unit = [
            ("PhotoLook::grain_amplitude", self.grain_amplitude),
            ("PhotoLook::ambient", self.ambient),
            ("PhotoLook::vignetting", self.vignetting),
            ("PhotoLook::shadow_strength", self.shadow_strength),
        ];
        for (name, value) in unit {
            if !(0.0..=1.0).contains(&value) {
                return Err(VisionError::InvalidParameter {
                    name,
                    value,
                    expected: "in [0, 1]",
                });
            }
        }
        let positive = [
            ("PhotoLook::plank_width", self.plank_width),
            ("PhotoLook::light_level", self.light_level),
            ("PhotoLook::light_pool_radius", self.light_pool_radius),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(VisionError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        if !(self.shadow_softness_px.is_finite() && self.shadow_softness_px >= 0.0) {
            return Err(VisionError::InvalidParameter {
                name: "PhotoLook::shadow_softness_px",
                value: self.shadow_softness_px,
                expected: "finite and >= 0",
            });
        }
        if !(1..=100).contains(&self.jpeg_quality) {
            return Err(VisionError::InvalidParameter {
                name: "PhotoLook::jpeg_quality",
                value: f64::from(self.jpeg_quality),
                expected: "1..=100",
            });
        }
        Ok(())
    }

    /// The wood's reflectance at table point `(x, y)` (`world`, m).
    fn wood(&self, x: f64, y: f64) -> [f64; 3] {
        let s = y / self.plank_width;
        let plank = s.floor();
        let across = s - plank;
        // A per-plank tone and grain phase from an integer hash of the plank index.
        let hash = {
            let mut h = (plank as i64 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            h ^= h >> 29;
            (h % 10_000) as f64 / 10_000.0
        };
        let base = if (plank as i64).rem_euclid(2) == 0 {
            self.plank_light
        } else {
            self.plank_dark
        };
        let tone = 0.92 + 0.16 * hash;
        let tau = std::f64::consts::TAU;
        let grain = 1.0
            + self.grain_amplitude
                * (tau * (x / 0.006 + 0.8 * (tau * y / 0.021 + 6.0 * hash).sin())).sin();
        let groove = if across < 0.04 { 0.45 } else { 1.0 };
        base.map(|c| (c * tone * grain * groove).clamp(0.0, 1.0))
    }
}

/// Renders view `view` of `mesh` through `camera` with `look`: the photo, its empty-table
/// twin and the exact mask (module docs). `shadow` is the object's shadow polygon on the
/// table at `table_height`.
pub(crate) fn render_photo(
    mesh: &TriangleMesh,
    view: usize,
    camera: &CameraModel,
    params: &SceneParams,
    look: &PhotoLook,
    table_height: f64,
    shadow: Option<&TriangleMesh>,
) -> Result<RenderedView, VisionError> {
    let (w, h) = (camera.pinhole.width, camera.pinhole.height);
    let n = (w * h) as usize;
    let (cam, px) = project_all(camera, &mesh.vertices);
    if cam.iter().all(|p| p.z <= 1e-6) {
        return Err(VisionError::ObjectNotInView { view });
    }
    let light = params.light_direction.normalize();
    let direct = (1.0 - look.ambient) * light.z.max(0.0);
    // The table's lit colour and the direct share of it, per pixel (linear, 0..255).
    let mut table = vec![[0f32; 3]; n];
    let mut direct_share = vec![0f32; n];
    let corner2 = (f64::from(w) / 2.0).powi(2) + (f64::from(h) / 2.0).powi(2);
    for (i, (t, d)) in table.iter_mut().zip(&mut direct_share).enumerate() {
        let (u, v) = ((i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5);
        let (origin, ray) = camera.ray(u, v);
        let r2 = ((u - f64::from(w) / 2.0).powi(2) + (v - f64::from(h) / 2.0).powi(2)) / corner2;
        let vignette = 1.0 - look.vignetting * r2;
        let (albedo, pool) = if ray.z < -1e-9 {
            let s = (table_height - origin.z) / ray.z;
            let p = origin + ray.into_inner() * s;
            let rho2 = (p.x * p.x + p.y * p.y) / (look.light_pool_radius.powi(2));
            (look.wood(p.x, p.y), (-0.5 * rho2).exp())
        } else {
            ([0.55, 0.55, 0.57], 0.5) // a grey wall beyond the table's horizon
        };
        let scale = look.light_level * vignette * pool;
        *t = albedo.map(|c| (c * scale * (look.ambient + direct)) as f32);
        *d = (direct / (look.ambient + direct).max(1e-12)) as f32;
    }
    // The soft shadow: the polygon's mask blurred into a penumbra.
    let mut shade = vec![0f32; n];
    if let Some(polygon) = shadow {
        let (scam, spx) = project_all(camera, &polygon.vertices);
        let mut depth = vec![0.0; n];
        let mut hard = GrayImage::new(w, h);
        let buf = hard.as_mut();
        rasterize(
            camera,
            &scam,
            &spx,
            &polygon.triangles,
            &mut depth,
            |_, i| buf[i] = 255,
        );
        if look.shadow_softness_px > 0.0 {
            hard = gaussian_blur(&hard, look.shadow_softness_px as f32);
        }
        for (s, p) in shade.iter_mut().zip(hard.as_raw()) {
            *s = f32::from(*p) / 255.0;
        }
    }
    // The object: flat Lambert shading in its albedo, plus a small highlight.
    let eye = camera.center();
    let faces: Vec<[f32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| mesh.vertices[k as usize]);
            let normal = (b - a).cross(&(c - a));
            let centre = Point3::from((a.coords + b.coords + c.coords) / 3.0);
            let (lambert, highlight) = match normal.try_normalize(0.0) {
                Some(nrm) => {
                    let to_eye = (eye - centre).normalize();
                    let nrm = if nrm.dot(&to_eye) < 0.0 { -nrm } else { nrm };
                    let half: Vector3 = (light + to_eye).normalize();
                    (
                        nrm.dot(&light).abs(),
                        nrm.dot(&half).max(0.0).powi(40) * 0.25,
                    )
                }
                None => (0.0, 0.0),
            };
            look.object_albedo.map(|c| {
                (look.light_level
                    * (c * (look.ambient + (1.0 - look.ambient) * lambert) + highlight))
                    as f32
            })
        })
        .collect();
    let mut depth = vec![0.0; n];
    let mut mask = GrayImage::new(w, h);
    let mut object = vec![None::<usize>; n];
    rasterize(camera, &cam, &px, &mesh.triangles, &mut depth, |ti, i| {
        object[i] = Some(ti)
    });
    let corner_vignette = |i: usize| {
        let (u, v) = ((i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5);
        let r2 = ((u - f64::from(w) / 2.0).powi(2) + (v - f64::from(h) / 2.0).powi(2)) / corner2;
        (1.0 - look.vignetting * r2) as f32
    };
    let mut photo = vec![0f32; 3 * n];
    let mut empty = vec![0f32; 3 * n];
    for i in 0..n {
        let lit = table[i];
        let dimmed = 1.0 - look.shadow_strength as f32 * direct_share[i] * shade[i];
        empty[3 * i..3 * i + 3].copy_from_slice(&lit);
        match object[i] {
            Some(ti) => {
                mask.as_mut()[i] = 255;
                let v = corner_vignette(i);
                photo[3 * i..3 * i + 3].copy_from_slice(&faces[ti].map(|c| c * v));
            }
            None => {
                photo[3 * i..3 * i + 3].copy_from_slice(&lit.map(|c| c * dimmed));
            }
        }
    }
    let image = finish(photo, w, h, params, look, 2 * view as u64)?;
    let empty_table = finish(empty, w, h, params, look, 2 * view as u64 + 1)?;
    Ok(RenderedView {
        image: image::DynamicImage::ImageRgb8(image.clone()).to_luma8(),
        mask,
        colour: Some(image),
        empty_table: Some(empty_table),
    })
}

/// Noise (noise stream `stream`), blur and the JPEG round trip of an interleaved RGB
/// buffer.
fn finish(
    rgb: Vec<f32>,
    w: u32,
    h: u32,
    params: &SceneParams,
    look: &PhotoLook,
    stream: u64,
) -> Result<RgbImage, VisionError> {
    let bytes = noisy_bytes(rgb, params, stream);
    let mut image = RgbImage::from_raw(w, h, bytes).expect("buffer has 3·w·h values");
    if params.blur_sigma > 0.0 {
        image = gaussian_blur(&image, params.blur_sigma as f32);
    }
    let mut jpeg = Vec::new();
    let codec = |e: image::ImageError| VisionError::Image {
        path: "(the photo look's in-memory JPEG)".into(),
        message: e.to_string(),
    };
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, look.jpeg_quality)
        .encode_image(&image)
        .map_err(codec)?;
    Ok(
        image::load_from_memory_with_format(&jpeg, image::ImageFormat::Jpeg)
            .map_err(codec)?
            .to_rgb8(),
    )
}
