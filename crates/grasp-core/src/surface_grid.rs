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
}
