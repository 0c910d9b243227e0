//! Silhouettes (thesis Sec. 3.2.2): self-tuned threshold, dilation/erosion, the object's
//! connected component, its bounding box.
//!
//! 1. **Threshold** by Otsu's method (imageproc `otsu_level`), self-tuned per image.
//! 2. **Polarity**: the object is the class that occupies less of the image border (the
//!    thesis assumes the object is distinguishable from the background, not that it is
//!    brighter), so dark objects on bright tables work too.
//! 3. **Opening** then **closing** (imageproc morphology, L∞ disks) against noise, shadow
//!    edges and poor lighting.
//! 4. The **largest 8-connected component** (flood fill) is the object; small holes in it (specular
//!    spots, labels: below `max_hole_fraction` of its area) are filled, larger ones — the
//!    background seen through a handle or between limbs — are kept.
//! 5. The **bounding box** is the smallest pixel rectangle holding the silhouette.

use image::{GrayImage, Luma};
use imageproc::distance_transform::Norm;
use imageproc::region_labelling::{Connectivity, connected_components};

use crate::error::VisionError;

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
}

impl Default for SilhouetteParams {
    fn default() -> Self {
        Self {
            opening_radius: 1,
            closing_radius: 2,
            min_area_fraction: 1e-4,
            max_area_fraction: 0.9,
            max_hole_fraction: 0.01,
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
    /// The bounding box.
    pub bbox: BoundingBox,
    /// Object area (pixels).
    pub area: usize,
    /// Centroid in continuous pixel coordinates (pixel centres at `i + 0.5`).
    pub centroid: (f64, f64),
    /// Otsu threshold used.
    pub threshold: u8,
    /// Which class the object was.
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
    let (lo, hi) = raw
        .iter()
        .fold((u8::MAX, 0u8), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    if lo == hi {
        return Err(VisionError::NoObject { view });
    }
    let t = imageproc::contrast::otsu_level(image);
    let (wu, hu) = (w as usize, h as usize);
    // Polarity: the object is the class holding the smaller share of the border.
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
    let polarity = if 2 * border_bright <= border_total {
        Polarity::Bright
    } else {
        Polarity::Dark
    };
    let mut fg_lut = [false; 256];
    for (v, f) in fg_lut.iter_mut().enumerate() {
        *f = match polarity {
            Polarity::Bright => v as u8 > t,
            Polarity::Dark => v as u8 <= t,
        };
    }
    let is_fg = |p: u8| fg_lut[p as usize];
    // Region of interest: rows and columns holding at least 3 foreground pixels (isolated
    // noise specks do not, and the opening would remove anything thinner anyway), grown by a
    // margin that covers the morphology. Everything after runs inside it.
    let mut rows = vec![0u32; hu];
    let mut cols = vec![0u32; wu];
    for y in 0..hu {
        for (x, &p) in raw[y * wu..(y + 1) * wu].iter().enumerate() {
            if is_fg(p) {
                rows[y] += 1;
                cols[x] += 1;
            }
        }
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
    let mut roi = GrayImage::new(rw as u32, rh as u32);
    for (ry, row) in roi.as_mut().chunks_exact_mut(rw).enumerate() {
        let src = &raw[(y0 + ry) * wu + x0..(y0 + ry) * wu + x0 + rw];
        for (d, &p) in row.iter_mut().zip(src) {
            *d = if is_fg(p) { 255 } else { 0 };
        }
    }
    if params.opening_radius > 0 {
        imageproc::morphology::open_mut(&mut roi, Norm::LInf, params.opening_radius);
    }
    if params.closing_radius > 0 {
        imageproc::morphology::close_mut(&mut roi, Norm::LInf, params.closing_radius);
    }
    // Largest 8-connected component, by flood fill (an order of magnitude faster here than
    // a full labelling, and only the largest component is needed).
    let fg: Vec<bool> = roi.as_raw().iter().map(|&p| p != 0).collect();
    let mut comp = vec![u32::MAX; rw * rh];
    let mut stack: Vec<usize> = Vec::new();
    let (mut best, mut best_size, mut next) = (u32::MAX, 0usize, 0u32);
    for start in 0..rw * rh {
        if !fg[start] || comp[start] != u32::MAX {
            continue;
        }
        let mut size = 0usize;
        comp[start] = next;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % rw, i / rw);
            for dy in [-1i64, 0, 1] {
                for dx in [-1i64, 0, 1] {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= rw as i64 || ny >= rh as i64 {
                        continue;
                    }
                    let j = ny as usize * rw + nx as usize;
                    if fg[j] && comp[j] == u32::MAX {
                        comp[j] = next;
                        stack.push(j);
                    }
                }
            }
        }
        if size > best_size {
            best_size = size;
            best = next;
        }
        next += 1;
    }
    if best_size == 0 {
        return Err(VisionError::NoObject { view });
    }
    // Keep it and fill its small holes. The background reachable from the ROI border (which
    // lies outside the object's margin) is flooded first; only if something is left — holes —
    // are those labelled to measure their areas.
    let keep: Vec<bool> = comp.iter().map(|&l| l == best).collect();
    let mut reached = vec![false; rw * rh];
    let mut stack: Vec<usize> = Vec::new();
    for i in 0..rw * rh {
        let (x, y) = (i % rw, i / rw);
        if (x == 0 || y == 0 || x == rw - 1 || y == rh - 1) && !keep[i] && !reached[i] {
            reached[i] = true;
            stack.push(i);
        }
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i % rw, i / rw);
        let mut visit = |j: usize| {
            if !keep[j] && !reached[j] {
                reached[j] = true;
                stack.push(j);
            }
        };
        if x > 0 {
            visit(i - 1);
        }
        if x + 1 < rw {
            visit(i + 1);
        }
        if y > 0 {
            visit(i - rw);
        }
        if y + 1 < rh {
            visit(i + rw);
        }
    }
    let has_holes = keep.iter().zip(&reached).any(|(k, r)| !k && !r);
    let holes = GrayImage::from_raw(
        rw as u32,
        rh as u32,
        keep.iter()
            .zip(&reached)
            .map(|(&k, &r)| if !k && !r { 255 } else { 0 })
            .collect(),
    )
    .expect("sized");
    let bg_labels = if has_holes {
        connected_components(&holes, Connectivity::Four, Luma([0u8]))
    } else {
        image::ImageBuffer::new(rw as u32, rh as u32)
    };
    let bl = bg_labels.as_raw();
    let n_labels = bl.iter().copied().max().unwrap_or(0) as usize + 1;
    let touches = vec![false; n_labels];
    let mut hole_area = vec![0usize; n_labels];
    for &l in bl {
        hole_area[l as usize] += 1;
    }
    let object_area = keep.iter().filter(|k| **k).count();
    let fill_limit = params.max_hole_fraction * object_area as f64;
    let mut area = 0usize;
    let (mut su, mut sv) = (0.0f64, 0.0f64);
    let (mut u0, mut v0, mut u1, mut v1) = (u32::MAX, u32::MAX, 0u32, 0u32);
    let mut out = GrayImage::new(w, h);
    {
        let dst = out.as_mut();
        for ry in 0..rh {
            let (mut row_n, mut row_su) = (0usize, 0usize);
            for rx in 0..rw {
                let i = ry * rw + rx;
                let inside = keep[i]
                    || (has_holes && {
                        let l = bl[i] as usize;
                        l != 0 && !touches[l] && (hole_area[l] as f64) < fill_limit
                    });
                if inside {
                    let x = x0 + rx;
                    dst[(y0 + ry) * wu + x] = 255;
                    row_n += 1;
                    row_su += x;
                    u0 = u0.min(x as u32);
                    u1 = u1.max(x as u32);
                }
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
    let touches_border = u0 == 0 || v0 == 0 || u1 == w - 1 || v1 == h - 1;
    if touches_border {
        tracing::warn!(
            "view {view}: the silhouette touches the image border; the visual hull is truncated there"
        );
    }
    Ok(Silhouette {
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
        touches_border,
    })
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
