//! Silhouettes (thesis Sec. 3.2.2): self-tuned threshold, dilation/erosion, the object's
//! connected component, its bounding box.
//!
//! 1. **Threshold** by Otsu's method (imageproc `otsu_level`), self-tuned per image.
//! 2. **Polarity**: the object is the class that occupies less of the image border (the
//!    thesis assumes the object is distinguishable from the background, not that it is
//!    brighter), so dark objects on bright tables work too.
//! 3. **Opening** then **closing** (L∞ disks; imageproc's result by separable passes,
//!    `binary_morphology`) against noise, shadow edges and poor lighting.
//! 4. The **largest 8-connected component** (run-length labelling, `run_components`) is
//!    the object; small holes in it (specular
//!    spots, labels: below `max_hole_fraction` of its area) are filled, larger ones — the
//!    background seen through a handle or between limbs — are kept.
//! 5. The **bounding box** is the smallest pixel rectangle holding the silhouette. A
//!    silhouette that reaches three or four image borders is a *background split*: Otsu's
//!    level separated two parts of the background (a lighting gradient), which happens when
//!    the object is too small in the image to shape the histogram. Otsu's method then runs
//!    again inside each of the two classes (the polarity judged again at the new level), and
//!    a candidate that reaches no image border is the silhouette (the larger of two); with
//!    none, the split is refused ([`VisionError::BackgroundSplit`]). A diagonal gradient
//!    whose bright corner reaches only two borders is not detected.

use image::GrayImage;

use crate::binary_morphology;
use crate::colour_silhouette::ColourSegmentation;
use crate::error::VisionError;
use crate::run_components::{self, Adjacency, Run};

/// Parameters of [`extract_silhouette`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SilhouetteParams {
    /// Radius (pixels, L∞) of the opening that removes specks (default 1; 0 skips it).
    pub opening_radius: u8,
    /// Radius (pixels, L∞) of the closing that fills cracks (default 2; 0 skips it).
    pub closing_radius: u8,
    /// Smallest object area as a fraction of the image (default 1e-4): below it there is
    /// "no object".
    pub min_area_fraction: f64,
    /// Largest object area as a fraction of the image (default 0.9): above it the object
    /// cannot be told from the background.
    pub max_area_fraction: f64,
    /// Holes in the object smaller than this fraction of its area are filled (specular
    /// spots, dark labels; default 0.01); larger ones are real background seen through the
    /// object and are kept.
    pub max_hole_fraction: f64,
    /// How a colour view is told from its table ([`extract_colour_silhouette`]); grey
    /// views use Otsu's threshold (module docs).
    ///
    /// [`extract_colour_silhouette`]: crate::extract_colour_silhouette
    pub colour: ColourSegmentation,
}

impl Default for SilhouetteParams {
    fn default() -> Self {
        Self {
            opening_radius: 1,
            closing_radius: 2,
            min_area_fraction: 1e-4,
            max_area_fraction: 0.9,
            max_hole_fraction: 0.01,
            colour: ColourSegmentation::default(),
        }
    }
}

/// Which intensity class the object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Polarity {
    /// Brighter than the threshold.
    Bright,
    /// Darker than or equal to the threshold.
    Dark,
}

/// A pixel bounding box, inclusive pixel indices. Its corners in continuous pixel
/// coordinates are `(u_min, v_min)` and `(u_max + 1, v_max + 1)` (pixel edges).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BoundingBox {
    /// Leftmost column.
    pub u_min: u32,
    /// Top row.
    pub v_min: u32,
    /// Rightmost column.
    pub u_max: u32,
    /// Bottom row.
    pub v_max: u32,
}

impl BoundingBox {
    /// The four corners in continuous pixel coordinates, in order around the box
    /// (top-left, top-right, bottom-right, bottom-left).
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (a, b) = (f64::from(self.u_min), f64::from(self.v_min));
        let (c, d) = (f64::from(self.u_max) + 1.0, f64::from(self.v_max) + 1.0);
        [(a, b), (c, b), (c, d), (a, d)]
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.u_max - self.u_min + 1
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.v_max - self.v_min + 1
    }
}

/// One view's silhouette.
#[derive(Debug, Clone)]
pub struct Silhouette {
    /// 255 on the object, 0 elsewhere.
    pub mask: GrayImage,
    /// The bounding box: the smallest rectangle holding every set pixel of `mask` (a
    /// silhouette built by hand must keep this; [`SilhouetteHull`](crate::SilhouetteHull)
    /// reads only the box).
    pub bbox: BoundingBox,
    /// Object area (pixels).
    pub area: usize,
    /// Centroid in continuous pixel coordinates (pixel centres at `i + 0.5`).
    pub centroid: (f64, f64),
    /// Otsu threshold used (grey views); 127 on the binary "not the table" mask of a colour
    /// view.
    pub threshold: u8,
    /// Which class the object was (always `Bright` for a colour view's mask).
    pub polarity: Polarity,
    /// Whether the silhouette touches the image border (the hull is then truncated).
    pub touches_border: bool,
}

/// Extracts the silhouette of the object in `image` (view index `view`, used in errors).
pub fn extract_silhouette(
    image: &GrayImage,
    view: usize,
    params: &SilhouetteParams,
) -> Result<Silhouette, VisionError> {
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(VisionError::EmptyImage { view });
    }
    let raw = image.as_raw();
    let hist = histogram(raw);
    let lo = hist.iter().position(|&n| n > 0).unwrap_or(0);
    let hi = hist.iter().rposition(|&n| n > 0).unwrap_or(0);
    if lo == hi {
        return Err(VisionError::NoObject { view });
    }
    let t = otsu_level(&hist);
    let polarity = border_polarity(image, t);
    let (mut silhouette, sides) = silhouette_at(image, view, params, t, polarity)?;
    if sides >= 3 {
        // A background split (module doc, step 5): Otsu again inside each class, with the
        // polarity judged again at the new level; a candidate must stay clear of every image
        // border (the larger one wins), else the split is reported.
        let mut best: Option<Silhouette> = None;
        for upper in [false, true] {
            let mut class = hist;
            let t = usize::from(t);
            if upper {
                class[..=t].fill(0);
            } else {
                class[t + 1..].fill(0);
            }
            if class.iter().filter(|&&n| n > 0).count() < 2 {
                continue;
            }
            let level = otsu_level(&class);
            if let Ok((candidate, 0)) =
                silhouette_at(image, view, params, level, border_polarity(image, level))
                && best.as_ref().is_none_or(|b| candidate.area > b.area)
            {
                best = Some(candidate);
            }
        }
        silhouette = best.ok_or(VisionError::BackgroundSplit {
            view,
            sides: sides as u8,
        })?;
    }
    if silhouette.touches_border {
        tracing::warn!(
            "view {view}: the silhouette touches the image border; the visual hull is truncated there"
        );
    }
    Ok(silhouette)
}

/// The polarity at level `t`: the object is the class holding the smaller share of the
/// image border.
fn border_polarity(image: &GrayImage, t: u8) -> Polarity {
    let (wu, hu) = (image.width() as usize, image.height() as usize);
    let raw = image.as_raw();
    let mut border_bright = 0usize;
    let mut border_total = 0usize;
    for y in 0..hu {
        let row = &raw[y * wu..(y + 1) * wu];
        if y == 0 || y == hu - 1 {
            border_bright += row.iter().filter(|&&p| p > t).count();
            border_total += wu;
        } else {
            border_bright += usize::from(row[0] > t) + usize::from(row[wu - 1] > t);
            border_total += 2;
        }
    }
    if 2 * border_bright <= border_total {
        Polarity::Bright
    } else {
        Polarity::Dark
    }
}

/// Steps 3–5 of the module doc at level `t` with `polarity`: the silhouette and the number
/// of image borders it reaches.
pub(crate) fn silhouette_at(
    image: &GrayImage,
    view: usize,
    params: &SilhouetteParams,
    t: u8,
    polarity: Polarity,
) -> Result<(Silhouette, usize), VisionError> {
    let (w, h) = image.dimensions();
    let (wu, hu) = (w as usize, h as usize);
    let raw = image.as_raw();
    let dark = polarity == Polarity::Dark;
    // Foreground byte (1/0) of a pixel: branch-free, so the full-image pass vectorises.
    let fg = |p: u8| u8::from(p > t) ^ u8::from(dark);
    // Region of interest: rows and columns holding at least 3 foreground pixels (isolated
    // noise specks do not, and the opening would remove anything thinner anyway), grown by a
    // margin that covers the morphology. Everything after runs inside it.
    let mut rows = vec![0u32; hu];
    let mut cols = vec![0u32; wu];
    for (row_count, row) in rows.iter_mut().zip(raw.chunks_exact(wu)) {
        let mut n = 0u32;
        for (c, &p) in cols.iter_mut().zip(row) {
            let f = u32::from(fg(p));
            *c += f;
            n += f;
        }
        *row_count = n;
    }
    let span = |c: &[u32]| {
        Some((
            c.iter().position(|&n| n >= 3)?,
            c.iter().rposition(|&n| n >= 3)?,
        ))
    };
    let (Some((ry0, ry1)), Some((rx0, rx1))) = (span(&rows), span(&cols)) else {
        return Err(VisionError::NoObject { view });
    };
    let margin = usize::from(params.opening_radius) + usize::from(params.closing_radius) + 2;
    let (x0, y0) = (rx0.saturating_sub(margin), ry0.saturating_sub(margin));
    let (x1, y1) = ((rx1 + margin).min(wu - 1), (ry1 + margin).min(hu - 1));
    let (rw, rh) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut roi = vec![0u8; rw * rh];
    for (ry, row) in roi.chunks_exact_mut(rw).enumerate() {
        let src = &raw[(y0 + ry) * wu + x0..(y0 + ry) * wu + x0 + rw];
        for (d, &p) in row.iter_mut().zip(src) {
            *d = fg(p).wrapping_neg(); // 1 → 255
        }
    }
    // Opening then closing (binary_morphology: imageproc's result, separable passes).
    let mut scratch = Vec::new();
    binary_morphology::open_linf(&mut roi, rw, rh, params.opening_radius, &mut scratch);
    binary_morphology::close_linf(&mut roi, rw, rh, params.closing_radius, &mut scratch);
    // Largest 8-connected component (run_components; ties go to the first in raster order).
    let (runs, row_start) = run_components::runs_of_mask(&roi, rw, rh);
    let labels = run_components::label_runs(&runs, &row_start, Adjacency::Eight);
    let mut size = vec![0usize; runs.len()];
    for (r, &l) in runs.iter().zip(&labels) {
        size[l as usize] += r.len();
    }
    let Some((best, best_size)) = size.iter().enumerate().filter(|(_, s)| **s > 0).fold(
        None,
        |acc: Option<(usize, usize)>, (i, &s)| match acc {
            Some((_, bs)) if bs >= s => acc,
            _ => Some((i, s)),
        },
    ) else {
        return Err(VisionError::NoObject { view });
    };
    // The object's runs, per row.
    let mut object_row_start = Vec::with_capacity(rh + 1);
    let mut object: Vec<Run> = Vec::with_capacity(runs.len());
    for y in 0..rh {
        object_row_start.push(object.len());
        object.extend(
            (row_start[y]..row_start[y + 1])
                .filter(|&k| labels[k] as usize == best)
                .map(|k| runs[k]),
        );
    }
    object_row_start.push(object.len());
    // Background runs of the ROI (the complement of the object, row by row), 4-connected;
    // a component that reaches the ROI border (outside the object's margin) is the
    // background, the others are holes, filled when smaller than `max_hole_fraction` of the
    // object's area.
    let mut gaps: Vec<Run> = Vec::new();
    let mut gap_row_start = Vec::with_capacity(rh + 1);
    for y in 0..rh {
        gap_row_start.push(gaps.len());
        let mut x = 0u32;
        for r in &object[object_row_start[y]..object_row_start[y + 1]] {
            if r.x0 > x {
                gaps.push(Run {
                    y: y as u32,
                    x0: x,
                    x1: r.x0,
                });
            }
            x = r.x1;
        }
        if (x as usize) < rw {
            gaps.push(Run {
                y: y as u32,
                x0: x,
                x1: rw as u32,
            });
        }
    }
    gap_row_start.push(gaps.len());
    let gap_labels = run_components::label_runs(&gaps, &gap_row_start, Adjacency::Four);
    let mut gap_area = vec![0usize; gaps.len()];
    let mut gap_outside = vec![false; gaps.len()];
    for (r, &l) in gaps.iter().zip(&gap_labels) {
        gap_area[l as usize] += r.len();
        if r.y == 0 || r.y as usize == rh - 1 || r.x0 == 0 || r.x1 as usize == rw {
            gap_outside[l as usize] = true;
        }
    }
    let fill_limit = params.max_hole_fraction * best_size as f64;
    let filled = |k: usize| {
        let l = gap_labels[k] as usize;
        !gap_outside[l] && (gap_area[l] as f64) < fill_limit
    };
    let mut area = 0usize;
    let (mut su, mut sv) = (0.0f64, 0.0f64);
    let (mut u0, mut v0, mut u1, mut v1) = (u32::MAX, u32::MAX, 0u32, 0u32);
    let mut out = GrayImage::new(w, h);
    {
        let dst = out.as_mut();
        for ry in 0..rh {
            let (mut row_n, mut row_su) = (0usize, 0usize);
            let inside_runs = object[object_row_start[ry]..object_row_start[ry + 1]]
                .iter()
                .chain(
                    (gap_row_start[ry]..gap_row_start[ry + 1])
                        .filter(|&k| filled(k))
                        .map(|k| &gaps[k]),
                );
            for r in inside_runs {
                let (a, b) = (x0 + r.x0 as usize, x0 + r.x1 as usize);
                dst[(y0 + ry) * wu + a..(y0 + ry) * wu + b].fill(255);
                row_n += b - a;
                row_su += (a + b - 1) * (b - a) / 2;
                u0 = u0.min(a as u32);
                u1 = u1.max(b as u32 - 1);
            }
            if row_n > 0 {
                let y = (y0 + ry) as u32;
                v0 = v0.min(y);
                v1 = v1.max(y);
                area += row_n;
                su += row_su as f64 + 0.5 * row_n as f64;
                sv += (f64::from(y) + 0.5) * row_n as f64;
            }
        }
    }
    let total = (w as usize) * (h as usize);
    let fraction = area as f64 / total as f64;
    if fraction < params.min_area_fraction {
        return Err(VisionError::NoObject { view });
    }
    if fraction > params.max_area_fraction {
        return Err(VisionError::AllForeground {
            view,
            fraction: 100.0 * fraction,
        });
    }
    let sides = [u0 == 0, v0 == 0, u1 == w - 1, v1 == h - 1]
        .iter()
        .filter(|&&b| b)
        .count();
    let silhouette = Silhouette {
        mask: out,
        bbox: BoundingBox {
            u_min: u0,
            v_min: v0,
            u_max: u1,
            v_max: v1,
        },
        area,
        centroid: (su / area as f64, sv / area as f64),
        threshold: t,
        polarity,
        touches_border: sides > 0,
    };
    Ok((silhouette, sides))
}

/// The intensity histogram, with four interleaved counters (independent increments, so the
/// pass is not serialised on one counter's store-to-load latency).
fn histogram(raw: &[u8]) -> [u32; 256] {
    let mut h = [[0u32; 256]; 4];
    let mut chunks = raw.chunks_exact(4);
    for c in &mut chunks {
        h[0][c[0] as usize] += 1;
        h[1][c[1] as usize] += 1;
        h[2][c[2] as usize] += 1;
        h[3][c[3] as usize] += 1;
    }
    for &p in chunks.remainder() {
        h[0][p as usize] += 1;
    }
    std::array::from_fn(|i| h[0][i] + h[1][i] + h[2][i] + h[3][i])
}

/// Otsu's threshold of a histogram: the level maximising the between-class variance
/// w_b w_f (μ_b − μ_f)², pixels `≤ level` in the first class — imageproc's `otsu_level`
/// (same sums, same tie rule: the lowest level wins; the intensity sums in f64, where
/// imageproc's u32 products would overflow beyond 16.8 M pixels of one level), computed from
/// the histogram of the fused pass instead of a second one over the image.
fn otsu_level(hist: &[u32; 256]) -> u8 {
    let total: u32 = hist.iter().sum();
    let total_sum = hist
        .iter()
        .enumerate()
        .fold(0f64, |s, (t, &n)| s + t as f64 * f64::from(n));
    let (mut w_b, mut sum_b) = (0u32, 0f64);
    let (mut best_var, mut best) = (0f64, 0u8);
    for (level, &n) in hist.iter().enumerate() {
        w_b += n;
        if w_b == 0 {
            continue;
        }
        let w_f = total - w_b;
        if w_f == 0 {
            break;
        }
        sum_b += level as f64 * f64::from(n);
        let mean_b = sum_b / f64::from(w_b);
        let mean_f = (total_sum - sum_b) / f64::from(w_f);
        let var = f64::from(w_b) * f64::from(w_f) * (mean_b - mean_f).powi(2);
        if var > best_var {
            best_var = var;
            best = level as u8;
        }
    }
    best
}

/// Intersection over union of two masks of equal size (non-zero = set).
pub fn mask_iou(a: &GrayImage, b: &GrayImage) -> f64 {
    let (mut inter, mut union) = (0usize, 0usize);
    for (x, y) in a.as_raw().iter().zip(b.as_raw()) {
        let (x, y) = (*x != 0, *y != 0);
        inter += usize::from(x && y);
        union += usize::from(x || y);
    }
    if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    }
}

/// A silhouette of a given mask (non-zero = object): its bounding box, area and centroid,
/// threshold 128, bright. Test scaffolding for the modules that consume silhouettes.
#[cfg(test)]
pub(crate) fn silhouette_of_mask(mask: GrayImage) -> Silhouette {
    let set: Vec<(u32, u32)> = mask
        .enumerate_pixels()
        .filter(|(_, _, p)| p[0] != 0)
        .map(|(u, v, _)| (u, v))
        .collect();
    let bbox = BoundingBox {
        u_min: set.iter().map(|p| p.0).min().unwrap_or(0),
        v_min: set.iter().map(|p| p.1).min().unwrap_or(0),
        u_max: set.iter().map(|p| p.0).max().unwrap_or(0),
        v_max: set.iter().map(|p| p.1).max().unwrap_or(0),
    };
    let n = set.len().max(1) as f64;
    let centroid = (
        set.iter().map(|p| f64::from(p.0) + 0.5).sum::<f64>() / n,
        set.iter().map(|p| f64::from(p.1) + 0.5).sum::<f64>() / n,
    );
    Silhouette {
        mask,
        bbox,
        area: set.len(),
        centroid,
        threshold: 128,
        polarity: Polarity::Bright,
        touches_border: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// The fused histogram and Otsu level equal imageproc's on random images, bimodal
        /// and flat ones alike.
        #[test]
        fn otsu_level_matches_imageproc(
            w in 1u32..40, h in 1u32..40, a in any::<u8>(), b in any::<u8>(), spread in 0u8..60,
            seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let px: Vec<u8> = (0..w * h)
                .map(|_| {
                    let c = if rng.random_bool(0.3) { a } else { b };
                    c.saturating_add(rng.random_range(0..=spread))
                })
                .collect();
            let img = GrayImage::from_raw(w, h, px.clone()).expect("sized");
            let hist = histogram(&px);
            prop_assert_eq!(&hist[..], &imageproc::stats::histogram(&img).channels[0][..]);
            prop_assert_eq!(otsu_level(&hist), imageproc::contrast::otsu_level(&img));
        }
    }
}
