//! Binary opening and closing with L∞ disks (squares of side 2r + 1), the dilation/erosion
//! step of the silhouettes (thesis Sec. 3.2.2).
//!
//! Each erosion and dilation is imageproc's `erode` / `dilate` with `Norm::LInf` on every
//! image holding both classes (a test checks it pixel for pixel; on an image of one class
//! imageproc's distance transform has no reference pixel, and here the image is left as
//! it is, as the definition says — which matters inside an opening that erodes everything):
//! a pixel is eroded when a background pixel lies within L∞
//! distance r *inside the image* and dilated when a foreground pixel does (the outside of
//! the image is neither). The L∞ disk is separable and a radius-r window is r radius-1
//! windows, so every pass is a 3-tap running min/max over contiguous rows — loops the
//! compiler vectorises, an order of magnitude faster than the general distance transform on
//! 640×480 views. Images are row-major `u8` buffers, 0 = background, 255 = foreground.

/// Which extremum a pass takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Extremum {
    /// Erosion.
    Min,
    /// Dilation.
    Max,
}

#[inline]
fn pick(e: Extremum, a: u8, b: u8) -> u8 {
    match e {
        Extremum::Min => a.min(b),
        Extremum::Max => a.max(b),
    }
}

/// One radius-1 pass along rows then along columns, `img` → `img` through `tmp`.
fn pass3(img: &mut [u8], w: usize, h: usize, e: Extremum, tmp: &mut Vec<u8>) {
    tmp.clear();
    tmp.resize(w * h, 0);
    // Along rows: tmp[x] = ext(img[x-1], img[x], img[x+1]) clipped to the row.
    for (src, dst) in img.chunks_exact(w).zip(tmp.chunks_exact_mut(w)) {
        if w == 1 {
            dst[0] = src[0];
            continue;
        }
        dst[0] = pick(e, src[0], src[1]);
        dst[w - 1] = pick(e, src[w - 2], src[w - 1]);
        for ((d, &a), (&b, &c)) in dst[1..w - 1]
            .iter_mut()
            .zip(&src[..w - 2])
            .zip(src[1..w - 1].iter().zip(&src[2..]))
        {
            *d = pick(e, pick(e, a, b), c);
        }
    }
    // Along columns: img[y] = ext(tmp[y-1], tmp[y], tmp[y+1]) clipped to the image.
    for y in 0..h {
        let lo = y.saturating_sub(1);
        let hi = (y + 1).min(h - 1);
        let dst = &mut img[y * w..(y + 1) * w];
        dst.copy_from_slice(&tmp[y * w..(y + 1) * w]);
        for yy in [lo, hi] {
            if yy != y {
                for (d, &s) in dst.iter_mut().zip(&tmp[yy * w..(yy + 1) * w]) {
                    *d = pick(e, *d, s);
                }
            }
        }
    }
}

fn repeat(img: &mut [u8], w: usize, h: usize, e: Extremum, radius: u8, tmp: &mut Vec<u8>) {
    for _ in 0..radius {
        pass3(img, w, h, e, tmp);
    }
}

/// Opening (erosion then dilation) of the `w × h` binary image `img` in place, with the L∞
/// disk of `radius` pixels; `tmp` is scratch space (resized as needed).
pub(crate) fn open_linf(img: &mut [u8], w: usize, h: usize, radius: u8, tmp: &mut Vec<u8>) {
    debug_assert_eq!(img.len(), w * h);
    if w == 0 || h == 0 {
        return;
    }
    repeat(img, w, h, Extremum::Min, radius, tmp);
    repeat(img, w, h, Extremum::Max, radius, tmp);
}

/// Closing (dilation then erosion) of the `w × h` binary image `img` in place, with the L∞
/// disk of `radius` pixels; `tmp` is scratch space (resized as needed).
pub(crate) fn close_linf(img: &mut [u8], w: usize, h: usize, radius: u8, tmp: &mut Vec<u8>) {
    debug_assert_eq!(img.len(), w * h);
    if w == 0 || h == 0 {
        return;
    }
    repeat(img, w, h, Extremum::Max, radius, tmp);
    repeat(img, w, h, Extremum::Min, radius, tmp);
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::GrayImage;
    use imageproc::distance_transform::Norm;
    use proptest::prelude::*;

    fn binary(w: u32, h: u32, bits: &[bool]) -> GrayImage {
        GrayImage::from_raw(
            w,
            h,
            bits.iter().map(|&b| if b { 255 } else { 0 }).collect(),
        )
        .expect("sized")
    }

    /// The definition: the extremum over the clipped (2r+1)² window.
    fn brute_force(img: &[u8], w: usize, h: usize, r: usize, e: Extremum) -> Vec<u8> {
        (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let mut acc = img[i];
                for yy in y.saturating_sub(r)..=(y + r).min(h - 1) {
                    for xx in x.saturating_sub(r)..=(x + r).min(w - 1) {
                        acc = pick(e, acc, img[yy * w + xx]);
                    }
                }
                acc
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Each erosion and dilation is pixel for pixel imageproc's (images holding both
        /// classes), and the opening and closing are the definition's, borders and
        /// one-pixel-wide images included.
        #[test]
        fn matches_imageproc_and_the_definition(
            w in 1usize..24, h in 1usize..24, r in 0u8..4, density in 0.0f64..1.0,
            seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let bits: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            let img = binary(w as u32, h as u32, &bits);
            let raw = img.as_raw();
            let mut tmp = Vec::new();
            let both = bits.iter().any(|&b| b) && bits.iter().any(|&b| !b);
            for (e, theirs) in [
                (Extremum::Min, imageproc::morphology::erode(&img, Norm::LInf, r)),
                (Extremum::Max, imageproc::morphology::dilate(&img, Norm::LInf, r)),
            ] {
                let mut ours = raw.clone();
                repeat(&mut ours, w, h, e, r, &mut tmp);
                prop_assert_eq!(&ours, &brute_force(raw, w, h, usize::from(r), e));
                if both {
                    prop_assert_eq!(&ours, theirs.as_raw());
                }
            }
            let r_us = usize::from(r);
            let mut ours = raw.clone();
            open_linf(&mut ours, w, h, r, &mut tmp);
            let eroded = brute_force(raw, w, h, r_us, Extremum::Min);
            prop_assert_eq!(&ours, &brute_force(&eroded, w, h, r_us, Extremum::Max));
            let mut ours = raw.clone();
            close_linf(&mut ours, w, h, r, &mut tmp);
            let dilated = brute_force(raw, w, h, r_us, Extremum::Max);
            prop_assert_eq!(&ours, &brute_force(&dilated, w, h, r_us, Extremum::Min));
        }
    }

    #[test]
    fn images_of_one_class_are_unchanged() {
        for value in [0u8, 255] {
            for (w, h) in [(1usize, 1usize), (5, 3)] {
                for r in 0..3u8 {
                    let mut img = vec![value; w * h];
                    open_linf(&mut img, w, h, r, &mut Vec::new());
                    close_linf(&mut img, w, h, r, &mut Vec::new());
                    assert_eq!(img, vec![value; w * h]);
                }
            }
        }
    }

    #[test]
    fn opening_removes_a_speck_and_keeps_a_block() {
        let (w, h) = (12usize, 10usize);
        let mut img = vec![0u8; w * h];
        img[2 * w + 2] = 255; // a speck
        for y in 4..8 {
            for x in 5..10 {
                img[y * w + x] = 255;
            }
        }
        let expected: Vec<u8> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (4..8).contains(&y) && (5..10).contains(&x) {
                    255
                } else {
                    0
                }
            })
            .collect();
        open_linf(&mut img, w, h, 1, &mut Vec::new());
        assert_eq!(img, expected);
    }
}
