//! The spatial low-pass filter of a finger's target sequence (thesis Sec. 3.5: "the
//! intermediate configurations, low-pass filtered in space, are via points").
//!
//! **Filter.** A zero-phase binomial moving average over the sequence index: sample `i`
//! becomes `p̄_i = Σ_k w_k p_{i+k}`, `w_k = C(2h, h + k) / 4^h`, `k = −h..h` (for `h = 2`:
//! `(1, 4, 6, 4, 1) / 16`). Near the ends the half-width shrinks symmetrically to
//! `min(h, i, n − 1 − i)`, so the filter stays zero-phase everywhere and **both endpoints
//! are kept** exactly (the start and the final contact). Its gain at a spatial frequency of
//! `ω` rad per sample is `cos^{2h}(ω / 2)`: a period-2 zig-zag is removed entirely, a
//! period-4 one is scaled by `2^{−h}`; points on a straight line stay on it (each output is
//! a convex combination of collinear points).
//!
//! **Normals** are filtered with the same weights, `m_i = Σ_k w_k n_{i+k}`, and renormalised,
//! `n̄_i = m_i / |m_i|` (outward, `object`/`world` frame as the input).
//!
//! **Curvature compensation** (optional, on by default). An average of points on a curved
//! surface lies inside it (by `R · (1 − |m|)` on a sphere of radius `R`), which would eat
//! into the δ_f stand-off. The local radius is estimated by least squares from the window,
//! `R̂ = Σ w_k (p_k − p̄)·(n_k − m) / Σ w_k |n_k − m|²`, and the point moved to
//! `p̄ + R̂ (n̄ − m)`. On a sphere (`p_k = c + R n_k`, convex or concave) this is exactly
//! `c + R n̄`, on a plane the correction is zero, and in general it is bounded by the spread
//! of the window's points.

use grasp_core::{Point3, Vector3};

use crate::error::PlannerError;

/// Parameters of the spatial low-pass filter (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialFilter {
    /// Half-width `h` of the binomial kernel, in samples (default 2: weights
    /// `(1, 4, 6, 4, 1) / 16`); `0` disables the filter.
    pub half_width: usize,
    /// Move each filtered point along its filtered normal by the osculating-sphere estimate
    /// so that averaging does not pull it inside a curved surface (default `true`).
    pub compensate_curvature: bool,
}

impl Default for SpatialFilter {
    fn default() -> Self {
        Self {
            half_width: 2,
            compensate_curvature: true,
        }
    }
}

/// The binomial weights `C(2h, h + k) / 4^h`, `k = −h..=h` (they sum to 1).
pub fn binomial_weights(half_width: usize) -> Vec<f64> {
    let n = 2 * half_width;
    let mut w = Vec::with_capacity(n + 1);
    let mut c = 1.0_f64;
    for k in 0..=n {
        w.push(c);
        c = c * (n - k) as f64 / (k + 1) as f64;
    }
    let total: f64 = w.iter().sum();
    w.iter_mut().for_each(|x| *x /= total);
    w
}

impl SpatialFilter {
    /// Filters `points` and their outward unit `normals` (same frame, same length) into
    /// `out_points` / `out_normals` (cleared first).
    ///
    /// Errors: lengths differ, a non-finite value, or a zero normal.
    pub fn apply(
        &self,
        points: &[Point3],
        normals: &[Vector3],
        out_points: &mut Vec<Point3>,
        out_normals: &mut Vec<Vector3>,
    ) -> Result<(), PlannerError> {
        if points.len() != normals.len() {
            return Err(grasp_core::CoreError::LengthMismatch {
                what: "target normals",
                expected: points.len(),
                found: normals.len(),
            }
            .into());
        }
        if points.iter().any(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(PlannerError::InvalidParameter {
                name: "target position",
                value: f64::NAN,
                expected: "finite coordinates",
            });
        }
        out_points.clear();
        out_normals.clear();
        let n = points.len();
        let unit: Vec<Vector3> = normals
            .iter()
            .map(|v| {
                let l = v.norm();
                if l.is_finite() && l > 1e-12 {
                    Ok(v / l)
                } else {
                    Err(PlannerError::InvalidParameter {
                        name: "target normal length",
                        value: l,
                        expected: "finite and > 0",
                    })
                }
            })
            .collect::<Result<_, _>>()?;
        let kernels: Vec<Vec<f64>> = (0..=self.half_width).map(binomial_weights).collect();
        for i in 0..n {
            let h = self.half_width.min(i).min(n - 1 - i);
            let w = &kernels[h];
            let window = (i - h)..=(i + h);
            let mut p = Vector3::zeros();
            let mut m = Vector3::zeros();
            for (wk, j) in w.iter().zip(window.clone()) {
                p += *wk * points[j].coords;
                m += *wk * unit[j];
            }
            let ml = m.norm();
            let nbar = if ml > 1e-9 { m / ml } else { unit[i] };
            if self.compensate_curvature && h > 0 {
                let (mut num, mut den) = (0.0, 0.0);
                for (wk, j) in w.iter().zip(window) {
                    let dn = unit[j] - m;
                    num += wk * (points[j].coords - p).dot(&dn);
                    den += wk * dn.norm_squared();
                }
                if den > 1e-12 {
                    p += (num / den) * (nbar - m);
                }
            }
            out_points.push(Point3::from(p));
            out_normals.push(nbar);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights() {
        let w = binomial_weights(2);
        let expect = [1.0, 4.0, 6.0, 4.0, 1.0].map(|x| x / 16.0);
        for (a, b) in w.iter().zip(expect) {
            assert!((a - b).abs() < 1e-15);
        }
        assert_eq!(binomial_weights(0), vec![1.0]);
    }

    #[test]
    fn sphere_points_stay_on_the_sphere() {
        let c = Vector3::new(0.1, -0.2, 0.3);
        let r = 0.05;
        let (mut pts, mut nrm) = (vec![], vec![]);
        for k in 0..15 {
            let a = 0.13 * k as f64 + 0.02 * (k % 3) as f64;
            let b = 0.4 + 0.05 * (k % 2) as f64;
            let n = Vector3::new(b.cos() * a.cos(), b.cos() * a.sin(), b.sin());
            pts.push(Point3::from(c + r * n));
            nrm.push(n);
        }
        let (mut op, mut on) = (vec![], vec![]);
        SpatialFilter::default()
            .apply(&pts, &nrm, &mut op, &mut on)
            .unwrap();
        for (p, n) in op.iter().zip(&on) {
            assert!(((p.coords - c).norm() - r).abs() < 1e-14);
            assert!(((p.coords - c) / r - n).norm() < 1e-12);
        }
        assert_eq!(op[0], pts[0]);
        assert_eq!(op[14], pts[14]);
    }
}
