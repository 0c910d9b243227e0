//! The discretised surface shared by reconstruction and planning.

use crate::error::{CoreError, finite};
use crate::math::{Point3, Unit, Vector3};

/// A sampled closed surface: the points of the elastic reticulum (thesis Sec. 3.3), their
/// **outward** unit normals, and each point's neighbours (the springs of the reticulum; the
/// fingertips of the local planner move along them, Fig. 3.9).
///
/// Points and normals are in one frame named where the grid is stored (normally `world`,
/// the mesh's frame). Neighbour lists index into `points`; they need not be symmetric but
/// the reticulum's are. The lists are shared (`Arc`): the reticulum's topology never
/// changes, so cloning a grid — a snapshot — copies only its points and normals.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceGrid {
    /// Sample points (m).
    pub points: Vec<Point3>,
    /// Outward unit normals, one per point.
    pub normals: Vec<Unit<Vector3>>,
    /// Neighbour indices, one list per point (shared between snapshots).
    pub neighbours: std::sync::Arc<Vec<Vec<usize>>>,
}

impl SurfaceGrid {
    /// A grid; checks that the three arrays have equal length, that every coordinate is
    /// finite, and that every neighbour index is in bounds and not the point itself.
    pub fn new(
        points: Vec<Point3>,
        normals: Vec<Unit<Vector3>>,
        neighbours: Vec<Vec<usize>>,
    ) -> Result<Self, CoreError> {
        let n = points.len();
        for (what, len) in [("normals", normals.len()), ("neighbours", neighbours.len())] {
            if len != n {
                return Err(CoreError::LengthMismatch {
                    what,
                    expected: n,
                    found: len,
                });
            }
        }
        for p in &points {
            for v in p.iter() {
                finite("surface point", *v)?;
            }
        }
        for nrm in &normals {
            for v in nrm.iter() {
                finite("surface normal", *v)?;
            }
        }
        for (point, list) in neighbours.iter().enumerate() {
            if let Some(&neighbour) = list.iter().find(|&&j| j >= n || j == point) {
                return Err(CoreError::NeighbourOutOfBounds {
                    point,
                    neighbour,
                    len: n,
                });
            }
        }
        Ok(Self {
            points,
            normals,
            neighbours: std::sync::Arc::new(neighbours),
        })
    }

    /// The ellipsoid `((x−c_x)/a)² + ((y−c_y)/b)² + ((z−c_z)/c)² = 1` (axis-aligned,
    /// `semi_axes = (a, b, c)`, m) sampled like a reticulum: `n` parallels at polar angles
    /// `π(i + ½)/n` × `n` meridians at `2πj/n`, plus the two poles (index 0 = +z, 1 = −z),
    /// `n² + 2` points with their exact outward normals. Each grid point's neighbours are
    /// its two meridian neighbours (wrapping) and the points above and below (a pole for the
    /// first and last parallels); each pole's are its nearest parallel. An analytic surface
    /// for tests and benchmarks of planners and indices. Errors if `n < 3` or a semi-axis
    /// is not finite and positive.
    pub fn ellipsoid(center: Point3, semi_axes: Vector3, n: usize) -> Result<Self, CoreError> {
        if n < 3 {
            return Err(CoreError::OutOfRange {
                what: "parallels n",
                value: n as f64,
                expected: ">= 3",
            });
        }
        for v in semi_axes.iter() {
            finite("semi-axis", *v)?;
            if *v <= 0.0 {
                return Err(CoreError::OutOfRange {
                    what: "semi-axis",
                    value: *v,
                    expected: "> 0",
                });
            }
        }
        let idx = |i: usize, j: usize| 2 + i * n + (j % n);
        let mut points = Vec::with_capacity(n * n + 2);
        let mut normals = Vec::with_capacity(n * n + 2);
        for s in [1.0, -1.0] {
            points.push(center + Vector3::new(0.0, 0.0, s * semi_axes.z));
            normals.push(Unit::new_normalize(Vector3::new(0.0, 0.0, s)));
        }
        for i in 0..n {
            let theta = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
            for j in 0..n {
                let phi = std::f64::consts::TAU * j as f64 / n as f64;
                let d = Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                let p = semi_axes.component_mul(&d);
                points.push(center + p);
                normals.push(Unit::new_normalize(
                    p.component_div(&semi_axes.component_mul(&semi_axes)),
                ));
            }
        }
        let mut neighbours = vec![Vec::new(); points.len()];
        neighbours[0] = (0..n).map(|j| idx(0, j)).collect();
        neighbours[1] = (0..n).map(|j| idx(n - 1, j)).collect();
        for i in 0..n {
            for j in 0..n {
                neighbours[idx(i, j)] = vec![
                    idx(i, j + 1),
                    idx(i, j + n - 1),
                    if i == 0 { 0 } else { idx(i - 1, j) },
                    if i == n - 1 { 1 } else { idx(i + 1, j) },
                ];
            }
        }
        Self::new(points, normals, neighbours)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The mean of the points (the reticulum's centre of mass for equal masses, `c_m` of
    /// eq. (3.2)); `None` for an empty grid.
    pub fn centroid(&self) -> Option<Point3> {
        if self.points.is_empty() {
            return None;
        }
        let sum = self
            .points
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p.coords);
        Some(Point3::from(sum / self.points.len() as f64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_topology() {
        let pts = vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)];
        let nrm = vec![Vector3::x_axis(), Vector3::x_axis()];
        let g = SurfaceGrid::new(pts.clone(), nrm.clone(), vec![vec![1], vec![0]]).unwrap();
        assert_eq!(g.centroid().unwrap(), Point3::new(0.5, 0.0, 0.0));
        assert_eq!(
            SurfaceGrid::new(pts.clone(), nrm.clone(), vec![vec![2], vec![0]]),
            Err(CoreError::NeighbourOutOfBounds {
                point: 0,
                neighbour: 2,
                len: 2
            })
        );
        assert_eq!(
            SurfaceGrid::new(pts, nrm[..1].to_vec(), vec![vec![], vec![]]),
            Err(CoreError::LengthMismatch {
                what: "normals",
                expected: 2,
                found: 1
            })
        );
    }

    #[test]
    fn the_ellipsoid_grid_lies_on_its_ellipsoid_with_outward_normals() {
        let c = Point3::new(0.1, -0.2, 0.3);
        let semi = Vector3::new(0.05, 0.03, 0.02);
        let g = SurfaceGrid::ellipsoid(c, semi, 9).unwrap();
        assert_eq!(g.len(), 83);
        for (p, n) in g.points.iter().zip(&g.normals) {
            let d = (p - c).component_div(&semi);
            assert!((d.norm_squared() - 1.0).abs() < 1e-12);
            // The gradient of the implicit function, normalised, pointing away from c.
            let grad = (p - c)
                .component_div(&semi.component_mul(&semi))
                .normalize();
            assert!((n.into_inner() - grad).norm() < 1e-12);
            assert!(n.dot(&(p - c)) > 0.0);
        }
        // Symmetric neighbours: every spring is listed at both ends.
        for (i, list) in g.neighbours.iter().enumerate() {
            for &j in list {
                assert!(g.neighbours[j].contains(&i), "{i} -> {j}");
            }
        }
        assert!(SurfaceGrid::ellipsoid(c, semi, 2).is_err());
        assert!(SurfaceGrid::ellipsoid(c, Vector3::new(0.05, 0.0, 0.02), 9).is_err());
        assert!(SurfaceGrid::ellipsoid(c, Vector3::new(f64::NAN, 0.1, 0.02), 9).is_err());
    }
}
