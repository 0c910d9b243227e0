//! A Gaussian blur of 8-bit images, bit for bit `imageproc::filter::gaussian_blur_f32`'s
//! result, computed row-wise so the compiler vectorises it.
//!
//! imageproc's blur convolves pixel by pixel through its generic `Pixel` interface; on the
//! renders' 640 × 480 views it was a third of `render_views`' time. This one makes the same
//! arithmetic in the same order — the kernel `exp(−x²/2σ²)/(σ√2π)` over the radius ⌈2σ⌉,
//! normalised by its sum; per output value `acc = ((0 + p₀k₀) + p₁k₁) + …` in `f32` with the
//! border pixels repeated; the horizontal pass, truncated to `u8` (values ≤ 0 → 0, ≥ 255 →
//! 255), then the vertical pass on it, truncated the same way — but tap by tap over whole
//! rows. A test checks equality with imageproc on random images of every channel count.

use image::{ImageBuffer, Pixel};

/// The normalised 1-D kernel of radius ⌈2σ⌉ (imageproc's `gaussian_kernel_f32`).
fn kernel(sigma: f32) -> Vec<f32> {
    let radius = (2.0 * sigma).ceil() as usize;
    let pdf = |x: f32| {
        (sigma * (2.0 * std::f32::consts::PI).sqrt()).recip()
            * (-x.powi(2) / (2.0 * sigma.powi(2))).exp()
    };
    let mut k = vec![0.0f32; 2 * radius + 1];
    for i in 0..=radius {
        let v = pdf(i as f32);
        k[radius + i] = v;
        k[radius - i] = v;
    }
    let sum: f32 = k.iter().sum();
    k.iter_mut().for_each(|x| *x /= sum);
    k
}

/// imageproc's `Clamp<f32> for u8` — truncation, 0 below, 255 from 255 up — which is
/// Rust's saturating cast for every value but NaN (none arises: the inputs are bytes).
#[inline]
fn to_u8(x: f32) -> u8 {
    x as u8
}

/// `image` blurred by a Gaussian of standard deviation `sigma` pixels (`sigma > 0`; the
/// caller skips the blur otherwise), equal to `imageproc::filter::gaussian_blur_f32`.
pub(crate) fn gaussian_blur<P>(
    image: &ImageBuffer<P, Vec<u8>>,
    sigma: f32,
) -> ImageBuffer<P, Vec<u8>>
where
    P: Pixel<Subpixel = u8>,
{
    let (w, h) = (image.width() as usize, image.height() as usize);
    let c = usize::from(P::CHANNEL_COUNT);
    let k = kernel(sigma);
    let r = k.len() / 2;
    let row_len = w * c;
    let mut horizontal = vec![0u8; row_len * h];
    let mut padded = vec![0f32; (w + 2 * r) * c];
    let mut acc = vec![0f32; row_len];
    for (src, out) in image
        .as_raw()
        .chunks_exact(row_len.max(1))
        .zip(horizontal.chunks_exact_mut(row_len.max(1)))
    {
        // The row with its first and last pixels repeated r times on each side.
        let (left, rest) = padded.split_at_mut(r * c);
        let (middle, right) = rest.split_at_mut(row_len);
        for (p, &v) in middle.iter_mut().zip(src) {
            *p = f32::from(v);
        }
        for (l, rr) in left.chunks_exact_mut(c).zip(right.chunks_exact_mut(c)) {
            l.copy_from_slice(&middle[..c]);
            rr.copy_from_slice(&middle[row_len - c..]);
        }
        acc.fill(0.0);
        for (i, &ki) in k.iter().enumerate() {
            let shifted = &padded[i * c..i * c + row_len];
            for (a, &p) in acc.iter_mut().zip(shifted) {
                *a += p * ki;
            }
        }
        for (o, &a) in out.iter_mut().zip(&acc) {
            *o = to_u8(a);
        }
    }
    let mut blurred = vec![0u8; row_len * h];
    for (y, out) in blurred.chunks_exact_mut(row_len.max(1)).enumerate() {
        acc.fill(0.0);
        for (i, &ki) in k.iter().enumerate() {
            let sy = (y + i).saturating_sub(r).min(h - 1);
            let src = &horizontal[sy * row_len..(sy + 1) * row_len];
            for (a, &p) in acc.iter_mut().zip(src) {
                *a += f32::from(p) * ki;
            }
        }
        for (o, &a) in out.iter_mut().zip(&acc) {
            *o = to_u8(a);
        }
    }
    ImageBuffer::from_raw(w as u32, h as u32, blurred).expect("w·h·channels values")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma, Rgb, RgbImage};
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn equals_imageproc_on_random_images() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        // Sizes below, at and above the kernel's width; sigmas of 1 to 4 pixels' radius.
        for (w, h) in [(1, 1), (2, 3), (5, 4), (9, 7), (64, 33), (131, 17)] {
            for sigma in [0.3f32, 0.7, 1.0, 1.6, 2.0] {
                let gray = GrayImage::from_fn(w, h, |_, _| Luma([rng.random::<u8>()]));
                let rgb = RgbImage::from_fn(w, h, |_, _| Rgb(rng.random::<[u8; 3]>()));
                assert_eq!(
                    gaussian_blur(&gray, sigma),
                    imageproc::filter::gaussian_blur_f32(&gray, sigma),
                    "grey {w}x{h} sigma {sigma}"
                );
                assert_eq!(
                    gaussian_blur(&rgb, sigma),
                    imageproc::filter::gaussian_blur_f32(&rgb, sigma),
                    "rgb {w}x{h} sigma {sigma}"
                );
            }
        }
    }

    #[test]
    fn a_flat_image_stays_flat_and_an_edge_is_spread() {
        let flat = GrayImage::from_pixel(20, 10, Luma([200]));
        // The normalised kernel sums to 1 within rounding: truncation may take one level.
        assert!(
            gaussian_blur(&flat, 0.7)
                .pixels()
                .all(|p| (199..=200).contains(&p.0[0]))
        );
        let edge = GrayImage::from_fn(20, 3, |x, _| Luma([if x < 10 { 0 } else { 255 }]));
        let b = gaussian_blur(&edge, 1.0);
        let row: Vec<u8> = (0..20).map(|x| b.get_pixel(x, 1).0[0]).collect();
        assert_eq!(row[0], 0);
        assert!(row[19] >= 254);
        assert!(row[9] > 0 && row[9] < 128 && row[10] > 128 && row[10] < 255);
        assert!(row.windows(2).all(|p| p[0] <= p[1]));
    }
}
