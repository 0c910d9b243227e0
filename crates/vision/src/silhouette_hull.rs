//! The visual hull of the silhouettes, as a [`grasp_core::VisualHull`] oracle.
//!
//! A point is **inside** iff, in every view, it is in front of the camera and projects onto
//! a silhouette pixel. A point that projects **outside an image counts as outside** the hull:
//! every view is assumed to see the whole object (a silhouette touching the border is warned
//! about at extraction), so leaving the field of view means leaving the object.
//!
//! The signed distance (optional, [`SilhouetteHull::with_signed_distance`]) is, per view, the
//! Euclidean distance transform of the silhouette (imageproc), negative inside, converted to
//! metres at the point's depth (`d_px · z / f`); the hull's is the maximum over the views
//! (the intersection of the view cones).

use grasp_core::{Point3, VisualHull};
use image::{GrayImage, Luma};

use crate::camera_model::CameraModel;
use crate::error::VisionError;
use crate::silhouette::Silhouette;

#[derive(Debug, Clone)]
struct HullView {
    camera: CameraModel,
    world_to_camera: grasp_core::Pose,
    /// `K [R | t]` rows for an undistorted camera: `u = r0·x̃ / r2·x̃`, `v = r1·x̃ / r2·x̃`.
    projection: Option<[[f64; 4]; 3]>,
    /// Silhouette pixels of the bounding box as a packed bitset (row-major, each row padded
    /// to whole 64-bit words): a few kB a view, so the 13 views stay in L1/L2 while the reticulum is tested.
    inside: Vec<u64>,
    /// The bounding box: first column and row, width and height (pixels).
    box_u: usize,
    box_v: usize,
    box_w: usize,
    box_h: usize,
    signed_px: Option<Vec<f32>>,
}

/// The visual hull of a set of calibrated silhouettes (`world` frame).
#[derive(Debug, Clone)]
pub struct SilhouetteHull {
    views: Vec<HullView>,
}

impl SilhouetteHull {
    /// A hull from cameras and their silhouettes (same order). Errors when the counts or the
    /// mask sizes disagree with the cameras, or on fewer than one view. Only the rows of each
    /// silhouette's bounding box are read (the silhouette lies inside it by definition).
    pub fn new(cameras: &[CameraModel], silhouettes: &[Silhouette]) -> Result<Self, VisionError> {
        Self::build(cameras, silhouettes, false)
    }

    /// Like [`SilhouetteHull::new`], also computing the signed distance fields.
    pub fn with_signed_distance(
        cameras: &[CameraModel],
        silhouettes: &[Silhouette],
    ) -> Result<Self, VisionError> {
        Self::build(cameras, silhouettes, true)
    }

    fn build(
        cameras: &[CameraModel],
        silhouettes: &[Silhouette],
        sdf: bool,
    ) -> Result<Self, VisionError> {
        if cameras.is_empty() || cameras.len() != silhouettes.len() {
            return Err(VisionError::TooFewViews {
                operation: "visual hull (one silhouette per camera)",
                needed: cameras.len().max(1),
                found: silhouettes.len(),
            });
        }
        let mut views = Vec::with_capacity(cameras.len());
        for (view, (camera, s)) in cameras.iter().zip(silhouettes).enumerate() {
            let (w, h) = s.mask.dimensions();
            if (w, h) != (camera.pinhole.width, camera.pinhole.height) {
                return Err(VisionError::ImageSize {
                    view,
                    width: camera.pinhole.width,
                    height: camera.pinhole.height,
                    found_width: w,
                    found_height: h,
                });
            }
            let raw = s.mask.as_raw();
            // Only the bounding box is read: by its definition the silhouette lies inside it
            // (the untouched rest of a fresh mask is never even paged in).
            let stride = w as usize;
            let box_u = (s.bbox.u_min as usize).min(stride - 1);
            let box_v = (s.bbox.v_min as usize).min(h as usize - 1);
            let box_w = (s.bbox.u_max as usize + 1)
                .min(stride)
                .saturating_sub(box_u);
            let box_h = (s.bbox.v_max as usize + 1)
                .min(h as usize)
                .saturating_sub(box_v);
            // Rows padded to whole words, so each packs 64 mask bytes at a time.
            let row_words = box_w.div_ceil(64);
            let mut inside = vec![0u64; row_words * box_h];
            for (r, words) in inside.chunks_exact_mut(row_words.max(1)).enumerate() {
                let start = (box_v + r) * stride + box_u;
                for (word, bytes) in words.iter_mut().zip(raw[start..start + box_w].chunks(64)) {
                    *word = pack_nonzero_bits(bytes);
                }
            }
            let signed_px = sdf.then(|| signed_distance_px(&s.mask));
            let world_to_camera = camera.pinhole.pose.inverse();
            // For an undistorted camera, fold K, R and t into one 3×4 matrix.
            let projection = matches!(camera.distortion, crate::Distortion::None).then(|| {
                let r = world_to_camera.rotation.to_rotation_matrix();
                let t = world_to_camera.translation.vector;
                let k = &camera.pinhole;
                let row = |i: usize| [r[(i, 0)], r[(i, 1)], r[(i, 2)], t[i]];
                let (r0, r1, r2) = (row(0), row(1), row(2));
                let comb = |a: &[f64; 4], fa: f64, fb: f64| {
                    std::array::from_fn(|j| a[j] * fa + r2[j] * fb)
                };
                [comb(&r0, k.fx, k.cx), comb(&r1, k.fy, k.cy), r2]
            });
            views.push(HullView {
                camera: *camera,
                world_to_camera,
                projection,
                inside,
                box_u,
                box_v,
                box_w,
                box_h,
                signed_px,
            });
        }
        Ok(Self { views })
    }

    /// Number of views.
    pub fn len(&self) -> usize {
        self.views.len()
    }

    /// Whether there are no views (never true for a constructed hull).
    pub fn is_empty(&self) -> bool {
        self.views.is_empty()
    }

    /// Whether pixel (u, v) is a silhouette pixel.
    #[inline]
    fn is_set(view: &HullView, u: usize, v: usize) -> bool {
        let (c, r) = (u.wrapping_sub(view.box_u), v.wrapping_sub(view.box_v));
        if c >= view.box_w || r >= view.box_h {
            return false;
        }
        view.inside[r * view.box_w.div_ceil(64) + c / 64] >> (c % 64) & 1 == 1
    }

    /// The pixel (u, v) a point projects to in `view` and its depth.
    #[inline]
    fn pixel(view: &HullView, p: &Point3) -> Option<(usize, usize, f64)> {
        let (u, v, z) = match &view.projection {
            Some([a, b, c]) => {
                let z = c[0] * p.x + c[1] * p.y + c[2] * p.z + c[3];
                if z <= 0.0 {
                    return None;
                }
                let iz = 1.0 / z;
                (
                    (a[0] * p.x + a[1] * p.y + a[2] * p.z + a[3]) * iz,
                    (b[0] * p.x + b[1] * p.y + b[2] * p.z + b[3]) * iz,
                    z,
                )
            }
            None => {
                let pc = view.world_to_camera * p;
                let (u, v) = view.camera.project_camera_frame(&pc)?;
                (u, v, pc.z)
            }
        };
        let (w, h) = (
            view.camera.pinhole.width as f64,
            view.camera.pinhole.height as f64,
        );
        if !(u >= 0.0 && v >= 0.0 && u < w && v < h) {
            return None;
        }
        Some((u as usize, v as usize, z))
    }
}

/// The cell of a point outside a view's bounding box (or behind the camera).
const NO_CELL: u32 = u32::MAX;

/// For each point, its bit in `view`'s bounding-box bitset (row `r`, column `c` of the box:
/// bit `r · 64 · row_words + c`), or [`NO_CELL`] if it is behind the camera or projects
/// outside the box (outside the box no pixel is set, so this also covers leaving the image).
/// `projection` is the view's `K [R | t]`. Branch-free over the points.
fn project_to_cells(
    view: &HullView,
    [a, b, c]: &[[f64; 4]; 3],
    points: &[Point3],
    cells: &mut [u32],
) {
    let (u0, v0) = (view.box_u as f64, view.box_v as f64);
    let (w, h) = (view.box_w as f64, view.box_h as f64);
    let row_bits = (view.box_w.div_ceil(64) * 64) as u32;
    for (p, cell) in points.iter().zip(cells.iter_mut()) {
        let z = c[0] * p.x + c[1] * p.y + c[2] * p.z + c[3];
        let x = a[0] * p.x + a[1] * p.y + a[2] * p.z + a[3];
        let y = b[0] * p.x + b[1] * p.y + b[2] * p.z + b[3];
        let iz = 1.0 / z;
        // Column and row inside the box (pixel = ⌊x / z⌋; subtracting the integer box
        // origin is exact).
        let (u, v) = (x * iz - u0, y * iz - v0);
        let ok = z > 0.0 && u >= 0.0 && v >= 0.0 && u < w && v < h;
        let bit = floor_small(v.max(0.0).min(h)) * row_bits + floor_small(u.max(0.0).min(w));
        *cell = if ok { bit } else { NO_CELL };
    }
}

/// `⌊x⌋` for `x ∈ [0, 2³¹)` by the 2⁵² trick: `x + 2⁵²` holds `x` rounded to the nearest
/// integer in its low mantissa bits, and one compare turns rounding into flooring. Plain
/// float arithmetic and bit casts, so a loop of it vectorises, unlike the saturating `as`.
#[inline(always)]
fn floor_small(x: f64) -> u32 {
    const SHIFT: f64 = 4_503_599_627_370_496.0; // 2⁵²
    let t = x + SHIFT;
    let nearest = t.to_bits() as u32; // the low 32 bits: round(x)
    nearest - u32::from(t - SHIFT > x)
}

/// Bit `k` of the result is set iff `bytes[k] != 0` (up to 64 bytes). Eight bytes at a time
/// (SWAR): the high bit of each byte flags a non-zero byte, and one multiplication gathers
/// the eight flags into the top byte.
fn pack_nonzero_bits(bytes: &[u8]) -> u64 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    const GATHER: u64 = 0x0102_0408_1020_4080;
    let flags = |x: u64| ((((x & LOW7) + LOW7) | x) & !LOW7) >> 7; // 1 at bit 8i iff byte i ≠ 0
    let mut word = 0u64;
    let mut chunks = bytes.chunks_exact(8);
    let mut k = 0;
    for chunk in &mut chunks {
        let x = u64::from_le_bytes(chunk.try_into().expect("8 bytes"));
        word |= (flags(x).wrapping_mul(GATHER) >> 56) << (8 * k);
        k += 1;
    }
    let rest = chunks.remainder();
    if !rest.is_empty() {
        let mut eight = [0u8; 8];
        eight[..rest.len()].copy_from_slice(rest);
        word |= (flags(u64::from_le_bytes(eight)).wrapping_mul(GATHER) >> 56) << (8 * k);
    }
    word
}

/// Signed Euclidean distance (pixels) to the silhouette boundary: negative inside.
fn signed_distance_px(mask: &GrayImage) -> Vec<f32> {
    let outside_dist = imageproc::distance_transform::euclidean_squared_distance_transform(mask);
    let inverted = GrayImage::from_fn(mask.width(), mask.height(), |x, y| {
        Luma([if mask.get_pixel(x, y)[0] == 0 { 255 } else { 0 }])
    });
    let inside_dist =
        imageproc::distance_transform::euclidean_squared_distance_transform(&inverted);
    outside_dist
        .as_raw()
        .iter()
        .zip(inside_dist.as_raw())
        .zip(mask.as_raw())
        .map(|((o, i), m)| {
            if *m != 0 {
                -(i.sqrt() as f32) + 0.5
            } else {
                o.sqrt() as f32 - 0.5
            }
        })
        .collect()
}

impl VisualHull for SilhouetteHull {
    fn contains(&self, point: &Point3) -> bool {
        self.views
            .iter()
            .all(|v| Self::pixel(v, point).is_some_and(|(u, vv, _)| Self::is_set(v, u, vv)))
    }

    fn contains_batch(&self, points: &[Point3], inside: &mut [bool]) {
        // The hot path of the reconstruction. Points go in chunks; per view, one pass projects
        // the whole chunk to a bit of the view's bounding-box bitset (branch-free, so the
        // compiler vectorises it), a second looks the bits up.
        const CHUNK: usize = 256;
        let mut cell = [NO_CELL; CHUNK];
        let n = points.len().min(inside.len());
        for (pts, outs) in points[..n].chunks(CHUNK).zip(inside[..n].chunks_mut(CHUNK)) {
            outs.fill(true);
            for v in &self.views {
                match &v.projection {
                    Some(projection) => {
                        project_to_cells(v, projection, pts, &mut cell[..pts.len()]);
                        for (out, &b) in outs.iter_mut().zip(&cell[..pts.len()]) {
                            *out &=
                                b != NO_CELL && v.inside[(b / 64) as usize] >> (b % 64) & 1 == 1;
                        }
                    }
                    None => {
                        for (p, out) in pts.iter().zip(outs.iter_mut()) {
                            if *out {
                                *out = Self::pixel(v, p)
                                    .is_some_and(|(u, vv, _)| Self::is_set(v, u, vv));
                            }
                        }
                    }
                }
            }
        }
    }

    fn signed_distance(&self, point: &Point3) -> Option<f64> {
        let mut best = f64::NEG_INFINITY;
        for v in &self.views {
            let sdf = v.signed_px.as_ref()?;
            let d = match Self::pixel(v, point) {
                Some((u, vv, z)) => {
                    let i = vv * v.camera.pinhole.width as usize + u;
                    f64::from(sdf[i]) * z / v.camera.pinhole.fx
                }
                None => return Some(f64::INFINITY),
            };
            best = best.max(d);
        }
        Some(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::Camera;
    use proptest::prelude::*;

    /// A silhouette of the pixels `inside(u, v)` on a `w × h` image, with its bounding box.
    fn silhouette(w: u32, h: u32, inside: impl Fn(u32, u32) -> bool) -> Silhouette {
        crate::silhouette::silhouette_of_mask(GrayImage::from_fn(w, h, |u, v| {
            Luma([if inside(u, v) { 255 } else { 0 }])
        }))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Membership by the bounding-box bitsets equals projecting the point and reading the
        /// mask, for points in front of, behind and beside the cameras.
        #[test]
        fn membership_equals_reading_the_masks(
            seed in any::<u64>(), cx in 34.0f64..48.0, cy in 24.0f64..36.0, r in 10.0f64..25.0,
        ) {
            use rand::{Rng, SeedableRng};
            let (w, h) = (83u32, 61u32); // rows not a multiple of 64 bits
            let cameras: Vec<CameraModel> = [
                (Point3::new(0.0, 0.0, 0.5), Point3::origin()),
                (Point3::new(0.4, 0.1, 0.2), Point3::new(0.0, 0.0, 0.02)),
            ]
            .iter()
            .map(|(eye, at)| {
                let pose = crate::look_at(eye, at).unwrap();
                CameraModel::pinhole(Camera::new(90.0, 90.0, 41.0, 30.0, w, h, pose).unwrap())
            })
            .collect();
            let sils: Vec<Silhouette> = (0..2)
                .map(|k| {
                    let (x0, y0) = (cx + 5.0 * k as f64, cy - 3.0 * k as f64);
                    silhouette(w, h, |u, v| {
                        let (du, dv) = (f64::from(u) + 0.5 - x0, f64::from(v) + 0.5 - y0);
                        du * du + 0.5 * dv * dv < r * r && (u + v) % 7 != 0
                    })
                })
                .collect();
            let hull = SilhouetteHull::new(&cameras, &sils).unwrap();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let points: Vec<Point3> = (0..400)
                .map(|_| {
                    // Mostly near the objects' centre, some far off and behind the cameras.
                    let s = if rng.random_bool(0.8) { 0.05 } else { 1.0 };
                    Point3::new(
                        rng.random_range(-s..s),
                        rng.random_range(-s..s),
                        rng.random_range(-s..s),
                    )
                })
                .collect();
            let mut batch = vec![false; points.len()];
            hull.contains_batch(&points, &mut batch);
            let n_in = batch.iter().filter(|&&b| b).count();
            prop_assert!(n_in >= 10 && n_in < points.len() * 9 / 10, "{} inside", n_in);
            for (p, &b) in points.iter().zip(&batch) {
                let expected = cameras.iter().zip(&sils).all(|(c, s)| {
                    c.project(p).is_some_and(|(u, v)| {
                        u >= 0.0 && v >= 0.0 && u < f64::from(w) && v < f64::from(h)
                            && s.mask.get_pixel(u as u32, v as u32)[0] != 0
                    })
                });
                prop_assert_eq!(hull.contains(p), expected, "{:?}", p);
                prop_assert_eq!(b, expected, "{:?}", p);
            }
        }
    }

    proptest! {
        #[test]
        fn packs_the_nonzero_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..=64)) {
            let expected = bytes
                .iter()
                .enumerate()
                .fold(0u64, |acc, (k, &b)| acc | (u64::from(b != 0) << k));
            prop_assert_eq!(pack_nonzero_bits(&bytes), expected);
        }

        #[test]
        fn floors_like_the_cast(x in 0.0f64..2_147_483_647.0) {
            prop_assert_eq!(floor_small(x), x as u32);
        }
    }

    #[test]
    fn floors_integers_and_their_neighbours() {
        for k in [0u32, 1, 2, 3, 639, 640, 1 << 20, (1 << 31) - 1] {
            let x = f64::from(k);
            assert_eq!(floor_small(x), k);
            assert_eq!(floor_small(x + 0.5), k);
            assert_eq!(floor_small(x.next_up()), k);
            if k > 0 {
                assert_eq!(floor_small(x.next_down()), k - 1);
                assert_eq!(floor_small(x - 0.5), k - 1);
            }
        }
    }
}
