//! Central moments of the polyhedron's vertices, the pseudo-inertia tensor and the ellipsoid
//! it defines (thesis Sec. 3.2.3).

use grasp_core::{Ellipsoid, Matrix3, Point3, Vector3};

use crate::error::{PreshapeError, check_finite};

/// Relative floor on the smallest eigenvalue of `I`: below `EIGEN_FLOOR × λ_max` the points
/// are treated as flat and [`ellipsoid_from_moments`] errors.
pub const EIGEN_FLOOR: f64 = 1e-12;

/// Second-order central moments of a point set in `world` (m²):
/// `μ_ijk = Σ_v (x_v − x̄)^i (y_v − ȳ)^j (z_v − z̄)^k` with `x̄` the mean (Sec. 3.2.3).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VertexMoments {
    /// Mean `x̄` of the points, `world` (m).
    pub mean: Point3,
    /// Number of points summed.
    pub count: usize,
    /// `μ200` (m²).
    pub mu200: f64,
    /// `μ020` (m²).
    pub mu020: f64,
    /// `μ002` (m²).
    pub mu002: f64,
    /// `μ110` (m²).
    pub mu110: f64,
    /// `μ101` (m²).
    pub mu101: f64,
    /// `μ011` (m²).
    pub mu011: f64,
    /// The pseudo-inertia tensor `I = [[μ200, μ110, μ101], [μ110, μ020, μ011],
    /// [μ101, μ011, μ002]]` (m²), `world` axes.
    pub pseudo_inertia: Matrix3,
}

/// The central moments and pseudo-inertia tensor of `points` (the polyhedron vertices `x_v`).
/// Errors on fewer than 4 points or a non-finite coordinate.
pub fn vertex_moments(points: &[Point3]) -> Result<VertexMoments, PreshapeError> {
    if points.len() < 4 {
        return Err(PreshapeError::TooFewPoints {
            needed: 4,
            found: points.len(),
        });
    }
    for (i, p) in points.iter().enumerate() {
        check_finite("vertex", i, p.iter())?;
    }
    let mean = Point3::from(points.iter().map(|p| p.coords).sum::<Vector3>() / points.len() as f64);
    let mut i = Matrix3::zeros();
    for p in points {
        let d = p - mean;
        i += d * d.transpose();
    }
    Ok(VertexMoments {
        mean,
        count: points.len(),
        mu200: i[(0, 0)],
        mu020: i[(1, 1)],
        mu002: i[(2, 2)],
        mu110: i[(0, 1)],
        mu101: i[(0, 2)],
        mu011: i[(1, 2)],
        pseudo_inertia: i,
    })
}

/// The ellipsoid of the moments (Sec. 3.2.3), in `world`.
///
/// Centre = the mean `x̄`; axes = eigenvectors of `I` (`nalgebra::SymmetricEigen`), sorted by
/// descending eigenvalue (the major axis has the largest spread); semi-axes
/// `a_k = sqrt(3 λ_k / n_v)`. The factor 3 makes the map exact for points spread uniformly
/// over a sphere's (or, by affinity, an ellipsoid's) **surface**, where `Σ x² = n_v R²/3`;
/// the polyhedron vertices lie on `P`'s boundary, so this is the natural choice (points
/// filling the volume would need `sqrt(5 λ / n_v)`). The ellipsoid is then enlarged anyway
/// ([`crate::enlarge_to_silhouettes`]).
///
/// Errors: `n_vertices == 0`, non-finite moments, or `λ_min ≤ EIGEN_FLOOR × λ_max`
/// ([`PreshapeError::DegenerateMoments`]).
pub fn ellipsoid_from_moments(
    m: &VertexMoments,
    n_vertices: usize,
) -> Result<Ellipsoid, PreshapeError> {
    if n_vertices == 0 {
        return Err(PreshapeError::TooFewPoints {
            needed: 4,
            found: 0,
        });
    }
    check_finite(
        "moment tensor",
        0,
        m.pseudo_inertia.iter().chain(m.mean.iter()),
    )?;
    let i = m.pseudo_inertia;
    let sym = (i + i.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let lambda = order.map(|k| eig.eigenvalues[k]);
    if !(lambda[0] > 0.0 && lambda[2] > EIGEN_FLOOR * lambda[0]) {
        return Err(PreshapeError::DegenerateMoments {
            eigenvalues: lambda,
        });
    }
    let axes = Matrix3::from_columns(&order.map(|k| eig.eigenvectors.column(k).into_owned()));
    let semi = Vector3::from(lambda.map(|l| (3.0 * l / n_vertices as f64).sqrt()));
    Ok(Ellipsoid::new(m.mean, axes, semi)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octahedron_gives_its_sphere() {
        let c = Point3::new(0.3, -0.2, 0.1);
        let r = 0.07;
        let pts: Vec<Point3> = (0..6)
            .map(|k| {
                let mut e = Vector3::zeros();
                e[k % 3] = if k < 3 { r } else { -r };
                c + e
            })
            .collect();
        let m = vertex_moments(&pts).unwrap();
        assert!((m.mean - c).norm() < 1e-16);
        assert!((m.mu200 - 2.0 * r * r).abs() < 1e-16 && m.mu110.abs() < 1e-16);
        let e = ellipsoid_from_moments(&m, pts.len()).unwrap();
        assert!((e.semi_axes - Vector3::repeat(r)).norm() < 1e-15);
        assert!((e.center - c).norm() < 1e-16);
    }

    #[test]
    fn box_corners_moments_and_axes() {
        // Corners of a box with half-sides (3, 2, 1): μ200 = 8·9, major axis x.
        let pts: Vec<Point3> = (0..8)
            .map(|s| {
                Point3::new(
                    if s & 1 == 0 { -3.0 } else { 3.0 },
                    if s & 2 == 0 { -2.0 } else { 2.0 },
                    if s & 4 == 0 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let m = vertex_moments(&pts).unwrap();
        assert_eq!((m.mu200, m.mu020, m.mu002, m.mu011), (72.0, 32.0, 8.0, 0.0));
        let e = ellipsoid_from_moments(&m, 8).unwrap();
        assert!((e.axes.column(0).x.abs() - 1.0).abs() < 1e-12);
        assert!(
            (e.semi_axes - Vector3::new(27.0_f64.sqrt(), 12.0_f64.sqrt(), 3.0_f64.sqrt())).norm()
                < 1e-12
        );
    }

    #[test]
    fn degenerate_inputs() {
        let square = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let m = vertex_moments(&square).unwrap();
        assert!(matches!(
            ellipsoid_from_moments(&m, 4),
            Err(PreshapeError::DegenerateMoments { .. })
        ));
        assert!(matches!(
            vertex_moments(&square[..3]),
            Err(PreshapeError::TooFewPoints { found: 3, .. })
        ));
        assert!(matches!(
            ellipsoid_from_moments(&m, 0),
            Err(PreshapeError::TooFewPoints { .. })
        ));
        let mut nan = square;
        nan[2].y = f64::NAN;
        assert!(matches!(
            vertex_moments(&nan),
            Err(PreshapeError::NonFinite { index: 2, .. })
        ));
    }
}
