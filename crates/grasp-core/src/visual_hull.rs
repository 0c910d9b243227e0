//! The visual-hull oracle that drives the reconstruction without knowing where it comes from.

use crate::math::Point3;

/// A visual-hull membership test (thesis Sec. 3.3: the reticulum's points reverse their
/// force when they cross the hull's boundary). Implemented by `vision`'s silhouette hull;
/// any other oracle (a depth sensor, a voxel map) can drive `recon` instead.
///
/// Points are in the oracle's frame (normally `world`, metres).
pub trait VisualHull: Send + Sync {
    /// Whether `point` is inside the hull.
    fn contains(&self, point: &Point3) -> bool;

    /// Batch membership: `inside[i] = contains(points[i])`. Implementations override this
    /// with a faster loop; `inside.len()` must equal `points.len()` (extra entries are left
    /// untouched, missing ones skipped).
    fn contains_batch(&self, points: &[Point3], inside: &mut [bool]) {
        for (p, out) in points.iter().zip(inside.iter_mut()) {
            *out = self.contains(p);
        }
    }

    /// A signed distance to the hull boundary (m; negative inside, positive outside) where
    /// the oracle can estimate one, for sub-sample boundary location; `None` otherwise.
    fn signed_distance(&self, point: &Point3) -> Option<f64> {
        let _ = point;
        None
    }
}

/// A visual hull cut by the table plane: a point below `table_height` (the oracle's z, m) is
/// outside, whatever the inner oracle says. Cameras above a table never see an object's
/// underside, so a silhouette hull reaches below the table; the table is known, and the
/// object is above it (thesis Sec. 3.2: the object rests on the table).
///
/// `table_height: None` passes the inner oracle through unchanged.
#[derive(Debug, Clone)]
pub struct TableClippedHull<H> {
    /// The inner oracle (e.g. `vision`'s silhouette hull).
    pub hull: H,
    /// The table plane `z = table_height` (the oracle's frame, m), or none.
    pub table_height: Option<f64>,
}

impl<H: VisualHull> VisualHull for TableClippedHull<H> {
    fn contains(&self, point: &Point3) -> bool {
        self.table_height.is_none_or(|z| point.z >= z) && self.hull.contains(point)
    }

    fn contains_batch(&self, points: &[Point3], inside: &mut [bool]) {
        self.hull.contains_batch(points, inside);
        if let Some(z) = self.table_height {
            for (p, i) in points.iter().zip(inside.iter_mut()) {
                *i &= p.z >= z;
            }
        }
    }

    fn signed_distance(&self, point: &Point3) -> Option<f64> {
        let d = self.hull.signed_distance(point)?;
        // The intersection's signed distance is bounded below by the larger of the two
        // (exact away from the edge where the table meets the hull).
        Some(match self.table_height {
            Some(z) => d.max(z - point.z),
            None => d,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball of radius 1 about the origin, with its exact signed distance.
    struct Ball;

    impl VisualHull for Ball {
        fn contains(&self, p: &Point3) -> bool {
            p.coords.norm() <= 1.0
        }
        fn signed_distance(&self, p: &Point3) -> Option<f64> {
            Some(p.coords.norm() - 1.0)
        }
    }

    #[test]
    fn the_table_cuts_the_hull() {
        let cut = TableClippedHull {
            hull: Ball,
            table_height: Some(-0.5),
        };
        let probes = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.0, 0.0, -0.6),
            Point3::new(0.0, 0.0, -0.5),
            Point3::new(0.0, 0.0, 1.2),
        ];
        let mut inside = [false; 4];
        cut.contains_batch(&probes, &mut inside);
        assert_eq!(inside, [true, false, true, false]);
        for (p, i) in probes.iter().zip(inside) {
            assert_eq!(cut.contains(p), i);
        }
        // Below the table: the table's distance, not the ball's (inside it).
        assert!((cut.signed_distance(&probes[1]).unwrap() - 0.1).abs() < 1e-12);
        assert!((cut.signed_distance(&probes[0]).unwrap() + 0.5).abs() < 1e-15);
        let open = TableClippedHull {
            hull: Ball,
            table_height: None,
        };
        assert!(open.contains(&probes[1]));
    }
}
