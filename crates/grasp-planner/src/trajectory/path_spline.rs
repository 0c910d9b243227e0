//! A C² cubic spline through the via points, parameterised by cumulative chord length.
//!
//! Knots `u_0 = 0`, `u_{i+1} = u_i + |p_{i+1} − p_i|` (m); each coordinate is a cubic
//! spline in `u` (second-derivative form, one tridiagonal solve by the Thomas algorithm).
//! End conditions: clamped to the tangent of the parabola through the first (last) three
//! points (Bessel's end condition; the chord for two points), which keeps the spline
//! third-order accurate up to the ends — on a circle of radius `R` with knot spacing `h` the
//! deviation is `O(h⁴/R³)`. Points closer than 1 nm to their predecessor are merged (the
//! last point is kept). `dp/du` has unit length at the knots of a straight line and stays
//! close to 1 elsewhere, so `u` is nearly arc length.

use grasp_core::{Point3, Vector3};

use crate::error::PlannerError;

/// Cubic spline `p(u)` in the frame of its points (m), `u ∈ [0, length]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PathSpline {
    knots: Vec<f64>,
    points: Vec<Vector3>,
    /// Second derivatives `d²p/du²` at the knots.
    second: Vec<Vector3>,
}

fn bessel_tangent(p: [Vector3; 3], h0: f64, h1: f64, at_start: bool) -> Vector3 {
    // Derivative of the parabola through p0 (u = 0), p1 (u = h0), p2 (u = h0 + h1).
    let d0 = (p[1] - p[0]) / h0;
    let d1 = (p[2] - p[1]) / h1;
    let a = (d1 - d0) / (h0 + h1); // half the second derivative
    if at_start { d0 - a * h0 } else { d1 + a * h1 }
}

impl PathSpline {
    /// The spline through `points` (at least one; non-finite coordinates are an error).
    pub fn new(points: &[Point3]) -> Result<Self, PlannerError> {
        if points.is_empty() {
            return Err(PlannerError::InvalidParameter {
                name: "path points",
                value: 0.0,
                expected: "at least one point",
            });
        }
        if points.iter().any(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(PlannerError::InvalidParameter {
                name: "path point",
                value: f64::NAN,
                expected: "finite coordinates",
            });
        }
        let mut pts: Vec<Vector3> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            match pts.last_mut() {
                Some(prev) if (p.coords - *prev).norm() < 1e-9 => {
                    if i + 1 == points.len() {
                        *prev = p.coords;
                    }
                }
                _ => pts.push(p.coords),
            }
        }
        let n = pts.len();
        let mut knots = Vec::with_capacity(n);
        knots.push(0.0);
        for i in 1..n {
            knots.push(knots[i - 1] + (pts[i] - pts[i - 1]).norm());
        }
        let mut second = vec![Vector3::zeros(); n];
        if n >= 2 {
            let h: Vec<f64> = (0..n - 1).map(|i| knots[i + 1] - knots[i]).collect();
            let slope: Vec<Vector3> = (0..n - 1).map(|i| (pts[i + 1] - pts[i]) / h[i]).collect();
            let (d_start, d_end) = if n == 2 {
                (slope[0], slope[0])
            } else {
                (
                    bessel_tangent([pts[0], pts[1], pts[2]], h[0], h[1], true),
                    bessel_tangent(
                        [pts[n - 3], pts[n - 2], pts[n - 1]],
                        h[n - 3],
                        h[n - 2],
                        false,
                    ),
                )
            };
            // Tridiagonal system a_i M_{i-1} + b_i M_i + c_i M_{i+1} = r_i.
            let mut b = vec![0.0; n];
            let mut c = vec![0.0; n];
            let mut a = vec![0.0; n];
            let mut r = vec![Vector3::zeros(); n];
            b[0] = 2.0 * h[0];
            c[0] = h[0];
            r[0] = 6.0 * (slope[0] - d_start);
            for i in 1..n - 1 {
                a[i] = h[i - 1];
                b[i] = 2.0 * (h[i - 1] + h[i]);
                c[i] = h[i];
                r[i] = 6.0 * (slope[i] - slope[i - 1]);
            }
            a[n - 1] = h[n - 2];
            b[n - 1] = 2.0 * h[n - 2];
            r[n - 1] = 6.0 * (d_end - slope[n - 2]);
            // Thomas algorithm (diagonally dominant: b_i ≥ 2 max(a_i, c_i)).
            for i in 1..n {
                let w = a[i] / b[i - 1];
                b[i] -= w * c[i - 1];
                let prev = r[i - 1];
                r[i] -= w * prev;
            }
            second[n - 1] = r[n - 1] / b[n - 1];
            for i in (0..n - 1).rev() {
                second[i] = (r[i] - c[i] * second[i + 1]) / b[i];
            }
        }
        Ok(Self {
            knots,
            points: pts,
            second,
        })
    }

    /// Total parameter length (the chord length of the polygon, m).
    pub fn length(&self) -> f64 {
        *self.knots.last().expect("at least one knot")
    }

    /// The (merged) knot points.
    pub fn knot_points(&self) -> impl Iterator<Item = Point3> + '_ {
        self.points.iter().map(|v| Point3::from(*v))
    }

    /// `(p(u), dp/du, d²p/du²)`, with `u` clamped to `[0, length]`.
    pub fn evaluate(&self, u: f64) -> (Point3, Vector3, Vector3) {
        let n = self.points.len();
        if n == 1 {
            return (
                Point3::from(self.points[0]),
                Vector3::zeros(),
                Vector3::zeros(),
            );
        }
        let u = u.clamp(0.0, self.length());
        let i = (self.knots.partition_point(|&k| k <= u).max(1) - 1).min(n - 2);
        let h = self.knots[i + 1] - self.knots[i];
        let t = u - self.knots[i];
        let (y0, y1) = (self.points[i], self.points[i + 1]);
        let (m0, m1) = (self.second[i], self.second[i + 1]);
        let b = (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0;
        let c = m0 * 0.5;
        let d = (m1 - m0) / (6.0 * h);
        let p = y0 + t * (b + t * (c + t * d));
        let dp = b + t * (2.0 * c + 3.0 * t * d);
        let ddp = 2.0 * c + 6.0 * t * d;
        (Point3::from(p), dp, ddp)
    }

    /// The largest `|dp/du|` over the spline, sampled at 16 points per segment and the knots.
    pub fn max_parametric_speed(&self) -> f64 {
        let mut best: f64 = 0.0;
        for w in self.knots.windows(2) {
            for k in 0..=16 {
                let u = w[0] + (w[1] - w[0]) * k as f64 / 16.0;
                best = best.max(self.evaluate(u).1.norm());
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_is_c2() {
        let pts: Vec<Point3> = (0..7)
            .map(|i| {
                let a = 0.3 * i as f64;
                Point3::new(a.cos(), a.sin(), 0.1 * a)
            })
            .collect();
        let s = PathSpline::new(&pts).unwrap();
        let mut u = 0.0;
        for (i, p) in pts.iter().enumerate() {
            if i > 0 {
                u += (pts[i] - pts[i - 1]).norm();
            }
            assert!((s.evaluate(u).0 - p).norm() < 1e-12);
        }
        // Continuity of p, p', p'' across an interior knot.
        let k = s.knots[3];
        let (a, b) = (s.evaluate(k - 1e-9), s.evaluate(k + 1e-9));
        assert!((a.0 - b.0).norm() < 1e-8);
        assert!((a.1 - b.1).norm() < 1e-7);
        assert!((a.2 - b.2).norm() < 1e-6);
        // A straight line is reproduced with unit parametric speed.
        let line: Vec<Point3> = [0.0, 0.1, 0.25, 0.3]
            .iter()
            .map(|&x| Point3::new(x, 2.0 * x, 0.0))
            .collect();
        let s = PathSpline::new(&line).unwrap();
        for k in 0..=10 {
            let (p, d, dd) = s.evaluate(s.length() * k as f64 / 10.0);
            assert!((p.y - 2.0 * p.x).abs() < 1e-12);
            assert!((d.norm() - 1.0).abs() < 1e-12 && dd.norm() < 1e-9);
        }
    }
}
