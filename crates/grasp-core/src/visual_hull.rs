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
