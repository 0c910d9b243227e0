//! Silhouettes of colour views (photos): each pixel is the table or not by its colour,
//! robust to the table's texture, to shadows and to uneven light.
//!
//! A pixel's colour `I` (RGB, after a Gaussian pre-blur against sensor noise and JPEG
//! blocks) is compared with a table colour `E` in the way of Horprasert, Harwood and Davis
//! (1999, "A statistical approach for real-time robust background subtraction and shadow
//! detection"): a shadow or a dimmer part of the table scales `E` (brightness ratio
//! `|I| / |E|` below 1) but keeps its chromaticity (the angle between `I` and `E` stays
//! small). So a pixel is the **table** when, for some table colour `E`,
//!
//! - the angle between `I` and `E` is at most the tolerance: the cluster's own spread (×1.5)
//!   or [`ColourSegmentation::min_angle`], whichever is larger, plus the angle noise
//!   [`ColourSegmentation::noise_level`] makes at `I`'s brightness (`√3 σ / |I|`), and
//! - the brightness ratio is in `[shadow_floor, highlight_ceiling]`;
//!
//! pixels darker than the noise allows a chromaticity for (`|I| < 4√3 σ`) are the table
//! when the table has such dark pixels too. Everything else is the **object**; the
//! binary mask then goes through the grey path's opening, closing, largest component, hole
//! filling and bounding box ([`extract_silhouette`](crate::extract_silhouette), steps 3–5).
//! An edge pixel that mixes the object's colour with the table's (optics, the pre-blur) is
//! the object as soon as the mix leaves the table's tolerance: the silhouette is up to about
//! a pixel larger than the object's exact mask, on the visual hull's safe side.
//!
//! Where the table colours come from:
//!
//! - **An empty-table photo** from the same camera pose (the eye-in-hand robot visits its
//!   stations once before the object is set down): `E` is that photo's pixel, or the best
//!   match among its neighbours within [`ColourSegmentation::empty_table_search_px`] (a
//!   repeatable robot's sub-pixel misregistration on a textured table).
//! - **The image border** otherwise: the pixels of a band along the four borders are the
//!   table (the object stands clear of the borders: the stations centre it), clustered by
//!   chromaticity (spherical k-means, farthest-point initialisation, deterministic) into up
//!   to [`ColourSegmentation::clusters`] table colours, each with its brightness range
//!   (1st–99th percentile).
//!
//! What it assumes: the object differs from the table in chromaticity, or in brightness by
//! more than a shadow or the light's unevenness does (`[shadow_floor, highlight_ceiling]`);
//! without an empty-table photo, every colour of the table under the object also appears
//! along the image border. A wooden object on a wooden table, or a grey object on a grey
//! table in the shadow's brightness range, is not separated: give an empty-table photo or
//! the masks of your own segmentation.

use image::{GrayImage, RgbImage};

use crate::error::VisionError;
use crate::gaussian_blur::gaussian_blur;
use crate::renderer::RenderedView;
use crate::silhouette::{
    Polarity, Silhouette, SilhouetteParams, extract_silhouette, silhouette_at,
};

/// Parameters of the colour segmentation (module docs); `Default` gives the documented
/// values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourSegmentation {
    /// Gaussian pre-blur sigma (pixels, default 1; 0 skips it).
    pub blur_sigma: f64,
    /// Width of the border band that samples the table, as a fraction of the image's
    /// smaller side (default 0.04).
    pub border_band: f64,
    /// Most table colours learned from the border (default 8).
    pub clusters: usize,
    /// Smallest chromaticity tolerance (rad, default 0.06).
    pub min_angle: f64,
    /// Darkest a shadow or dim light makes the table, as a fraction of its colour's
    /// brightness (default 0.3).
    pub shadow_floor: f64,
    /// Brightest uneven light makes the table, as a multiple of its colour's brightness
    /// (default 1.5).
    pub highlight_ceiling: f64,
    /// Sensor noise (grey levels per channel, after the pre-blur; default 5).
    pub noise_level: f64,
    /// Search radius in the empty-table photo (pixels, default 1).
    pub empty_table_search_px: u8,
}

impl Default for ColourSegmentation {
    fn default() -> Self {
        Self {
            blur_sigma: 1.0,
            border_band: 0.04,
            clusters: 8,
            min_angle: 0.06,
            shadow_floor: 0.3,
            highlight_ceiling: 1.5,
            noise_level: 5.0,
            empty_table_search_px: 1,
        }
    }
}

impl ColourSegmentation {
    fn validate(&self) -> Result<(), VisionError> {
        let checks = [
            ("blur_sigma", self.blur_sigma, self.blur_sigma >= 0.0),
            (
                "border_band",
                self.border_band,
                self.border_band > 0.0 && self.border_band < 0.5,
            ),
            (
                "min_angle",
                self.min_angle,
                self.min_angle > 0.0 && self.min_angle < 1.5,
            ),
            (
                "shadow_floor",
                self.shadow_floor,
                self.shadow_floor > 0.0 && self.shadow_floor <= 1.0,
            ),
            (
                "highlight_ceiling",
                self.highlight_ceiling,
                self.highlight_ceiling >= 1.0,
            ),
            ("noise_level", self.noise_level, self.noise_level >= 0.0),
            ("clusters", self.clusters as f64, self.clusters >= 1),
        ];
        for (name, value, ok) in checks {
            if !(value.is_finite() && ok) {
                return Err(VisionError::InvalidParameter {
                    name,
                    value,
                    expected: "see ColourSegmentation's field docs",
                });
            }
        }
        Ok(())
    }
}

/// The table as the border shows it: its colour clusters, and whether it has pixels too
/// dark for a chromaticity (below [`dark_level`]).
#[derive(Debug, Clone, Default)]
struct TableColours {
    clusters: Vec<TableColour>,
    has_dark: bool,
}

/// One table colour learned from the border: its unit chromaticity direction, angular
/// tolerance (rad) and brightness range (`|RGB|`).
#[derive(Debug, Clone, Copy)]
struct TableColour {
    direction: [f32; 3],
    tolerance: f32,
    brightness: (f32, f32),
}

/// The silhouette of a view (module docs of this and the grey path): colour when it has a
/// colour image (against its empty-table photo when it has one), else Otsu's grey level.
pub fn view_silhouette(
    view: &RenderedView,
    index: usize,
    params: &SilhouetteParams,
) -> Result<Silhouette, VisionError> {
    match &view.colour {
        Some(colour) => extract_colour_silhouette(colour, view.empty_table.as_ref(), index, params),
        None => extract_silhouette(&view.image, index, params),
    }
}

/// The silhouette of the colour image `image` (view index `view`, used in errors), the table
/// known from `empty_table` (the same pose without the object) or, without it, from the
/// image border (module docs).
pub fn extract_colour_silhouette(
    image: &RgbImage,
    empty_table: Option<&RgbImage>,
    view: usize,
    params: &SilhouetteParams,
) -> Result<Silhouette, VisionError> {
    let seg = &params.colour;
    seg.validate()?;
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(VisionError::EmptyImage { view });
    }
    let blurred = pre_blur(image, seg.blur_sigma);
    let (mask, reference) = match empty_table {
        Some(empty) => {
            if empty.dimensions() != image.dimensions() {
                return Err(VisionError::ImageSize {
                    view,
                    width: w,
                    height: h,
                    found_width: empty.width(),
                    found_height: empty.height(),
                });
            }
            let empty = pre_blur(empty, seg.blur_sigma);
            (
                against_empty_table(&blurred, &empty, seg),
                "the empty-table photo",
            )
        }
        None => {
            let colours = border_colours(&blurred, seg);
            (
                against_table_colours(&blurred, &colours, seg),
                "the image border",
            )
        }
    };
    let (silhouette, sides) = silhouette_at(&mask, view, params, 127, Polarity::Bright)?;
    if sides >= 3 {
        return Err(VisionError::TableNotSeparated {
            view,
            sides: sides as u8,
            reference,
        });
    }
    if silhouette.touches_border {
        tracing::warn!(
            "view {view}: the silhouette touches the image border; the visual hull is truncated there"
        );
    }
    Ok(silhouette)
}

fn pre_blur(image: &RgbImage, sigma: f64) -> RgbImage {
    if sigma > 0.0 {
        gaussian_blur(image, sigma as f32)
    } else {
        image.clone()
    }
}

fn rgb(p: &[u8]) -> [f32; 3] {
    [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
}

fn norm(v: [f32; 3]) -> f32 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Brightness below which a pixel's chromaticity is noise.
fn dark_level(seg: &ColourSegmentation) -> f32 {
    (4.0 * 3f64.sqrt() * seg.noise_level).max(1.0) as f32
}

/// The table colours of the border band: spherical k-means on the chromaticity directions
/// (module docs).
fn border_colours(image: &RgbImage, seg: &ColourSegmentation) -> TableColours {
    let (w, h) = image.dimensions();
    let band = ((f64::from(w.min(h)) * seg.border_band).round() as u32).max(1);
    let dark = dark_level(seg);
    let mut samples: Vec<([f32; 3], f32)> = Vec::new();
    let mut dark_samples = 0usize;
    for (x, y, p) in image.enumerate_pixels() {
        if x >= band && x + band < w && y >= band && y + band < h {
            continue;
        }
        let c = rgb(&p.0);
        let b = norm(c);
        if b < dark {
            dark_samples += 1;
        } else {
            samples.push((c.map(|v| v / b), b));
        }
    }
    let mut colours = TableColours {
        clusters: Vec::new(),
        has_dark: dark_samples * 200 >= samples.len() + dark_samples,
    };
    if samples.is_empty() {
        return colours;
    }
    // Farthest-point initialisation from the mean direction, then Lloyd iterations.
    let mean = samples.iter().fold([0f32; 3], |a, (d, _)| {
        [a[0] + d[0], a[1] + d[1], a[2] + d[2]]
    });
    let mut centres = vec![mean.map(|v| v / norm(mean).max(1e-12))];
    let mut assigned = vec![0usize; samples.len()];
    let mut best_dot = vec![0f32; samples.len()];
    let half_min = (0.5 * seg.min_angle).cos() as f32;
    loop {
        assign(&centres, &samples, &mut assigned, &mut best_dot);
        if centres.len() == seg.clusters {
            break;
        }
        let (far, &far_dot) = best_dot
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .expect("samples is not empty");
        if far_dot >= half_min {
            break;
        }
        centres.push(samples[far].0);
    }
    for _ in 0..8 {
        let mut sums = vec![[0f32; 3]; centres.len()];
        for ((d, _), &i) in samples.iter().zip(&assigned) {
            for j in 0..3 {
                sums[i][j] += d[j];
            }
        }
        for (c, s) in centres.iter_mut().zip(&sums) {
            let n = norm(*s);
            if n > 0.0 {
                *c = s.map(|v| v / n);
            }
        }
        assign(&centres, &samples, &mut assigned, &mut best_dot);
    }
    // Each cluster's spread and brightness range; clusters with under 0.2 % of the
    // samples (a stray speck on the border) are dropped.
    for (i, centre) in centres.iter().enumerate() {
        let mut angles = Vec::new();
        let mut brightness = Vec::new();
        for (k, (_, b)) in samples.iter().enumerate() {
            if assigned[k] == i {
                angles.push(best_dot[k].clamp(-1.0, 1.0).acos());
                brightness.push(*b);
            }
        }
        if angles.len() * 500 < samples.len() {
            continue;
        }
        let spread = percentile(&mut angles, 0.95);
        colours.clusters.push(TableColour {
            direction: *centre,
            tolerance: (1.5 * spread).max(seg.min_angle as f32),
            brightness: (
                percentile(&mut brightness, 0.01),
                percentile(&mut brightness, 0.99),
            ),
        });
    }
    colours
}

/// Each sample's nearest centre (largest dot product) and that dot product.
fn assign(
    centres: &[[f32; 3]],
    samples: &[([f32; 3], f32)],
    assigned: &mut [usize],
    best_dot: &mut [f32],
) {
    for ((d, _), (a, c)) in samples.iter().zip(assigned.iter_mut().zip(best_dot)) {
        (*a, *c) = nearest(centres, *d);
    }
}

fn nearest(centres: &[[f32; 3]], d: [f32; 3]) -> (usize, f32) {
    centres
        .iter()
        .enumerate()
        .map(|(i, c)| (i, dot(*c, d)))
        .fold((0, f32::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
}

fn percentile(values: &mut [f32], q: f64) -> f32 {
    values.sort_unstable_by(f32::total_cmp);
    let k = ((values.len() - 1) as f64 * q).round() as usize;
    values[k]
}

/// The "not the table" mask (255) against the border's table colours.
fn against_table_colours(
    image: &RgbImage,
    colours: &TableColours,
    seg: &ColourSegmentation,
) -> GrayImage {
    let dark = dark_level(seg);
    let noise = (3f64.sqrt() * seg.noise_level) as f32;
    let (lo, hi) = (seg.shadow_floor as f32, seg.highlight_ceiling as f32);
    let mut mask = GrayImage::new(image.width(), image.height());
    for (m, p) in mask.as_mut().iter_mut().zip(image.as_raw().chunks_exact(3)) {
        let c = rgb(p);
        let b = norm(c);
        let table = if b < dark {
            colours.has_dark
        } else {
            colours.clusters.iter().any(|t| {
                if b < t.brightness.0 * lo || b > t.brightness.1 * hi {
                    return false;
                }
                let angle = (dot(c, t.direction) / b).clamp(-1.0, 1.0).acos();
                angle <= t.tolerance + noise / b
            })
        };
        *m = if table { 0 } else { 255 };
    }
    mask
}

/// The "not the table" mask (255) against the empty-table photo, pixel by pixel.
fn against_empty_table(image: &RgbImage, empty: &RgbImage, seg: &ColourSegmentation) -> GrayImage {
    let (w, h) = image.dimensions();
    let dark = dark_level(seg);
    let noise = (3f64.sqrt() * seg.noise_level) as f32;
    let (lo, hi) = (seg.shadow_floor as f32, seg.highlight_ceiling as f32);
    let r = i64::from(seg.empty_table_search_px);
    let min_angle = seg.min_angle as f32;
    let raw = empty.as_raw();
    let mut mask = GrayImage::new(w, h);
    for (i, (m, p)) in mask
        .as_mut()
        .iter_mut()
        .zip(image.as_raw().chunks_exact(3))
        .enumerate()
    {
        let (x, y) = ((i as u32 % w) as i64, (i as u32 / w) as i64);
        let c = rgb(p);
        let b = norm(c);
        // The same pixel first, then its neighbours (a match ends the search).
        let offsets = std::iter::once((0, 0)).chain(
            (-r..=r)
                .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
                .filter(|&o| o != (0, 0)),
        );
        let mut table = false;
        for (dx, dy) in offsets {
            let (xx, yy) = (x + dx, y + dy);
            if xx < 0 || yy < 0 || xx >= i64::from(w) || yy >= i64::from(h) {
                continue;
            }
            let k = 3 * (yy as usize * w as usize + xx as usize);
            let e = rgb(&raw[k..k + 3]);
            let be = norm(e);
            table = if be < dark {
                b < dark
            } else if b >= dark && b >= be * lo && b <= be * hi {
                let angle = (dot(c, e) / (b * be)).clamp(-1.0, 1.0).acos();
                angle <= min_angle + noise / b.min(be)
            } else {
                false
            };
            if table {
                break;
            }
        }
        *m = if table { 0 } else { 255 };
    }
    mask
}
