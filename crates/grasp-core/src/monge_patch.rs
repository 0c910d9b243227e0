//! A local quadric (Monge) patch of a [`SurfaceGrid`]: the smooth surface between the
//! reticulum's sample points, for contacts that sit between grid points (the local
//! planner's sub-grid refinement) and for the contact-kinematics chart on a reconstructed
//! object (`contact_kinematics::QuadricPatch`).

use nalgebra::{DMatrix, DVector};

use crate::error::CoreError;
use crate::math::{Point3, Unit, Vector3};
use crate::surface_grid::SurfaceGrid;

/// A Monge patch `c(u, v) = o + u e₁ + v e₂ + h(u, v) n` with the height
/// `h = a u² + b uv + c v² + d u + e v + f`, fitted by least squares to some grid points in
/// the tangent frame (e₁, e₂, n) at one of them, the *centre*. Frame: the grid's (normally
/// `world` or `object`); u, v, h and every length in m.
///
/// `n` is the mean of the fitted points' outward normals that agree with the centre's
/// (outward, unit); e₁ = h × n normalised, h the first of x, y not nearly parallel to n;
/// e₂ = n × e₁, so (e₁, e₂, n) is right-handed and `c_u × c_v` points outward for a small
/// slope. The patch is meant for points whose (u, v) lie within about the fitted radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MongePatch {
    /// Patch origin o: the centre grid point (m).
    pub origin: Point3,
    /// In-plane axis e₁ (unit).
    pub e1: Vector3,
    /// In-plane axis e₂ = n × e₁ (unit).
    pub e2: Vector3,
    /// Outward unit normal n of the local frame.
    pub normal: Vector3,
    /// Coefficients (a, b, c, d, e, f) of h(u, v).
    pub coefficients: [f64; 6],
    /// The largest in-plane distance √(u² + v²) of a fitted point (m).
    pub fit_radius: f64,
    /// Root-mean-square fit residual along n (m).
    pub rms_residual: f64,
}

impl MongePatch {
    /// Fits a patch centred on grid point `centre` to the grid points `indices` (the centre
    /// may be among them; at least 6 points are needed, the quadric's unknowns).
    ///
    /// Errors: `centre` or an index out of bounds ([`CoreError::LengthMismatch`] with the
    /// grid's length), fewer than 6 points, points that coincide or do not determine a
    /// quadric (e.g. all on a line in the tangent plane): [`CoreError::DegenerateSurfacePatch`].
    pub fn fit(grid: &SurfaceGrid, centre: usize, indices: &[usize]) -> Result<Self, CoreError> {
        let n_points = grid.points.len();
        if let Some(&bad) = indices.iter().chain([&centre]).find(|&&i| i >= n_points) {
            return Err(CoreError::LengthMismatch {
                what: "surface grid (index out of bounds)",
                expected: bad + 1,
                found: n_points,
            });
        }
        let k = indices.len();
        if k < 6 {
            return Err(CoreError::DegenerateSurfacePatch {
                reason: "fewer than 6 points (the quadric's unknowns)",
            });
        }
        let origin = grid.points[centre];
        // Average the fitted points' normals around the centre's (outward) normal.
        let n0 = grid.normals[centre].into_inner();
        let sum = indices
            .iter()
            .map(|&i| grid.normals[i].into_inner())
            .filter(|n| n.dot(&n0) > 0.0)
            .fold(Vector3::zeros(), |a, n| a + n);
        let normal = if sum.norm() > 1e-12 {
            sum.normalize()
        } else {
            n0
        };
        let helper = if normal.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = helper.cross(&normal).normalize();
        let e2 = normal.cross(&e1);
        let mut a = DMatrix::<f64>::zeros(k, 6);
        let mut b = DVector::<f64>::zeros(k);
        let mut rho: f64 = 0.0;
        for (row, &i) in indices.iter().enumerate() {
            let d = grid.points[i] - origin;
            let (u, v, w) = (d.dot(&e1), d.dot(&e2), d.dot(&normal));
            rho = rho.max(u.hypot(v));
            for (col, val) in [u * u, u * v, v * v, u, v, 1.0].into_iter().enumerate() {
                a[(row, col)] = val;
            }
            b[row] = w;
        }
        if rho < 1e-12 {
            return Err(CoreError::DegenerateSurfacePatch {
                reason: "the patch's points coincide",
            });
        }
        // Scale the columns (u, v ~ ρ) so the rank test is unit free.
        let scales = [rho * rho, rho * rho, rho * rho, rho, rho, 1.0];
        for (col, s) in scales.iter().enumerate() {
            a.column_mut(col).unscale_mut(*s);
        }
        let svd = a.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let smin = svd.singular_values.min();
        if smax <= 0.0 || smin < 1e-8 * smax {
            return Err(CoreError::DegenerateSurfacePatch {
                reason: "the points do not determine a quadric (rank deficient)",
            });
        }
        let x = svd
            .solve(&b, 1e-12 * smax)
            .map_err(|_| CoreError::DegenerateSurfacePatch {
                reason: "the least-squares solve failed",
            })?;
        let rms_residual = ((&a * &x - &b).norm_squared() / k as f64).sqrt();
        let mut coefficients = [0.0; 6];
        for (col, s) in scales.iter().enumerate() {
            coefficients[col] = x[col] / s;
        }
        if coefficients.iter().any(|c| !c.is_finite()) {
            return Err(CoreError::DegenerateSurfacePatch {
                reason: "non-finite coefficients",
            });
        }
        Ok(Self {
            origin,
            e1,
            e2,
            normal,
            coefficients,
            fit_radius: rho,
            rms_residual,
        })
    }

    /// The height `h(u, v)` along n (m).
    pub fn height(&self, u: f64, v: f64) -> f64 {
        let [a, b, c, d, e, f] = self.coefficients;
        a * u * u + b * u * v + c * v * v + d * u + e * v + f
    }

    /// The slopes `(h_u, h_v)` at (u, v).
    pub fn slopes(&self, u: f64, v: f64) -> (f64, f64) {
        let [a, b, c, d, e, _] = self.coefficients;
        (2.0 * a * u + b * v + d, b * u + 2.0 * c * v + e)
    }

    /// The surface point `c(u, v)` (grid frame, m).
    pub fn point(&self, u: f64, v: f64) -> Point3 {
        self.origin + self.e1 * u + self.e2 * v + self.normal * self.height(u, v)
    }

    /// The outward unit normal at (u, v): `(n − h_u e₁ − h_v e₂) / ‖·‖`, the direction of
    /// `c_u × c_v`.
    pub fn normal_at(&self, u: f64, v: f64) -> Unit<Vector3> {
        let (hu, hv) = self.slopes(u, v);
        Unit::new_normalize(self.normal - self.e1 * hu - self.e2 * hv)
    }

    /// The patch coordinates (u, v) of `p`: its projection on the tangent plane (m).
    pub fn coordinates(&self, p: &Point3) -> (f64, f64) {
        let d = p - self.origin;
        (d.dot(&self.e1), d.dot(&self.e2))
    }

    /// `p` moved onto the patch along n: the surface point and outward unit normal at the
    /// coordinates of `p`.
    pub fn project(&self, p: &Point3) -> (Point3, Unit<Vector3>) {
        let (u, v) = self.coordinates(p);
        (self.point(u, v), self.normal_at(u, v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 × 5 lattice on the graph of `h(x, y)` over [−2s, 2s]², normals from the gradient.
    fn graph(h: impl Fn(f64, f64) -> f64, grad: impl Fn(f64, f64) -> (f64, f64)) -> SurfaceGrid {
        let s = 0.002;
        let mut points = Vec::new();
        let mut normals = Vec::new();
        for i in -2..=2 {
            for j in -2..=2 {
                let (x, y) = (f64::from(i) * s, f64::from(j) * s);
                points.push(Point3::new(x, y, h(x, y)));
                let (hx, hy) = grad(x, y);
                normals.push(Unit::new_normalize(Vector3::new(-hx, -hy, 1.0)));
            }
        }
        let n = points.len();
        SurfaceGrid::new(points, normals, vec![Vec::new(); n]).unwrap()
    }

    #[test]
    fn a_quadric_graph_is_reproduced_exactly() {
        // z = 3x² − 2xy + 5y² + 0.01: at the centre the normal is +z, so the patch frame is
        // (x, y, z) up to a rotation about z and h is the same quadric in rotated axes.
        let h = |x: f64, y: f64| 3.0 * x * x - 2.0 * x * y + 5.0 * y * y + 0.01;
        let grid = graph(h, |x, y| (6.0 * x - 2.0 * y, -2.0 * x + 10.0 * y));
        let all: Vec<usize> = (0..grid.points.len()).collect();
        let patch = MongePatch::fit(&grid, 12, &all).unwrap();
        assert!(patch.rms_residual < 1e-15, "{}", patch.rms_residual);
        assert!((patch.fit_radius - 0.004 * 2f64.sqrt()).abs() < 1e-15);
        for (x, y) in [(0.001, -0.003), (-0.0025, 0.0005), (0.0, 0.0)] {
            let q = patch.project(&Point3::new(x, y, 0.5));
            assert!((q.0 - Point3::new(x, y, h(x, y))).norm() < 1e-14, "{q:?}");
            let want = Vector3::new(-(6.0 * x - 2.0 * y), -(-2.0 * x + 10.0 * y), 1.0).normalize();
            assert!((q.1.into_inner() - want).norm() < 1e-12, "{q:?}");
        }
        // The frame is right-handed with the outward normal.
        assert!((patch.e1.cross(&patch.e2) - patch.normal).norm() < 1e-15);
        assert!((patch.normal - Vector3::z()).norm() < 1e-15);
        let (u, v) = patch.coordinates(&Point3::new(0.001, 0.002, 7.0));
        assert!((u.hypot(v) - 0.001f64.hypot(0.002)).abs() < 1e-15);
    }

    #[test]
    fn a_sphere_is_followed_between_its_samples() {
        // Points of a sphere of radius 2 cm around the north pole, 10° apart.
        let r = 0.02;
        let mut points = Vec::new();
        let mut normals = Vec::new();
        for lat in [70.0f64, 80.0, 90.0] {
            for lon in (0..360).step_by(if lat == 90.0 { 360 } else { 45 }) {
                let (la, lo) = (lat.to_radians(), f64::from(lon).to_radians());
                let d = Vector3::new(la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin());
                points.push(Point3::from(d * r));
                normals.push(Unit::new_normalize(d));
            }
        }
        let n = points.len();
        let grid = SurfaceGrid::new(points, normals, vec![Vec::new(); n]).unwrap();
        let all: Vec<usize> = (0..n).collect();
        let patch = MongePatch::fit(&grid, n - 1, &all).unwrap();
        // 5° from the pole, halfway between samples: on the sphere to a few µm, normal radial.
        let d = Vector3::new(5f64.to_radians().sin(), 0.0, 5f64.to_radians().cos());
        let (p, nrm) = patch.project(&Point3::from(d * r));
        assert!(
            (p.coords.norm() - r).abs() < 5e-6,
            "{}",
            p.coords.norm() - r
        );
        assert!(nrm.dot(&p.coords.normalize()) > 0.9999);
    }

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let grid = graph(|_, _| 0.0, |_, _| (0.0, 0.0));
        assert!(matches!(
            MongePatch::fit(&grid, 0, &[0, 1, 2, 3, 4]),
            Err(CoreError::DegenerateSurfacePatch { .. })
        ));
        // One row of the lattice: collinear in the tangent plane.
        assert!(matches!(
            MongePatch::fit(&grid, 0, &[0, 1, 2, 3, 4, 0, 1]),
            Err(CoreError::DegenerateSurfacePatch { .. })
        ));
        assert!(matches!(
            MongePatch::fit(&grid, 0, &[0; 6]),
            Err(CoreError::DegenerateSurfacePatch { .. })
        ));
        assert!(matches!(
            MongePatch::fit(&grid, 99, &[0, 1, 2, 5, 6, 7]),
            Err(CoreError::LengthMismatch { found: 25, .. })
        ));
    }
}
