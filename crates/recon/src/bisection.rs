//! The per-point ray-bisection reference: each point's segment toward the centroid
//! bisected to the visual-hull boundary. It is the lower bound a silhouette-driven surface
//! can reach with the same oracle, and the cost reference of the reconstruction bench.

use grasp_core::{Point3, VisualHull};

use crate::error::{ReconError, positive};

/// For each `points[i]` (world, m), the hull-boundary point on the segment from
/// `centroid` (inside the hull) to `points[i]`, located by bisection until the bracket is
/// shorter than `tolerance` (m); the midpoint of the final bracket is returned. A point
/// already inside the hull is returned unchanged. For a star-shaped hull this is the
/// radial projection of the point onto the boundary — exactly where the thesis' force
/// (directed at the centroid) drives an unconstrained point.
///
/// All points are bisected together, one [`VisualHull::contains_batch`] call per halving
/// (`⌈log₂(L/tolerance)⌉` calls, `L` the longest segment).
pub fn bisect_to_hull<H: VisualHull + ?Sized>(
    points: &[Point3],
    centroid: &Point3,
    hull: &H,
    tolerance: f64,
) -> Result<Vec<Point3>, ReconError> {
    positive("tolerance", tolerance)?;
    if !hull.contains(centroid) {
        return Err(ReconError::CentroidOutsideHull {
            x: centroid.x,
            y: centroid.y,
            z: centroid.z,
        });
    }
    let n = points.len();
    let mut was_inside = vec![false; n];
    hull.contains_batch(points, &mut was_inside);
    let mut inside = vec![false; n];
    // Bracket per point: lo (inside) = centroid, hi (outside) = the point.
    let mut lo = vec![*centroid; n];
    let mut hi = points.to_vec();
    let longest = points
        .iter()
        .map(|p| (p - centroid).norm())
        .fold(0.0, f64::max);
    let mut mid = vec![Point3::origin(); n];
    let mut len = longest;
    while len > tolerance {
        for ((m, l), h) in mid.iter_mut().zip(&lo).zip(&hi) {
            *m = Point3::from((l.coords + h.coords) * 0.5);
        }
        hull.contains_batch(&mid, &mut inside);
        for ((&m, &ins), (l, h)) in mid
            .iter()
            .zip(&inside)
            .zip(lo.iter_mut().zip(hi.iter_mut()))
        {
            if ins {
                *l = m;
            } else {
                *h = m;
            }
        }
        len *= 0.5;
    }
    Ok(points
        .iter()
        .zip(&was_inside)
        .zip(lo.iter().zip(&hi))
        .map(|((p, &wi), (l, h))| {
            if wi {
                *p
            } else {
                Point3::from((l.coords + h.coords) * 0.5)
            }
        })
        .collect())
}
