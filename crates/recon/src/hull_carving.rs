//! The visual hull by voxel carving: the best any silhouette-driven surface can reach, used
//! to report reconstruction accuracy honestly (recon vs hull as well as recon vs object).
//!
//! A regular grid of voxel centres (spacing `voxel`, m) over a box is tested against the
//! hull oracle in one batch; the *boundary* voxels (inside, with a 6-neighbour outside) are
//! the hull's surface samples, accurate to half a voxel.

use grasp_core::{Point3, VisualHull};
use rayon::prelude::*;

use crate::error::ReconError;

/// The carved hull's boundary samples.
#[derive(Debug, Clone)]
pub struct CarvedHull {
    /// Centres of the boundary voxels (`world`, m).
    pub boundary: Vec<Point3>,
    /// Number of inside voxels.
    pub inside_voxels: usize,
    /// Voxel spacing (m).
    pub voxel: f64,
}

/// Most voxels of a carved hull: 20 million (a centre and a flag each, about 500 MB).
pub const MAX_HULL_VOXELS: usize = 20_000_000;

/// Carves `hull` on a grid over the box `[lo, hi]` with spacing `voxel`; errors on more than
/// [`MAX_HULL_VOXELS`] voxels.
pub fn carve_hull(
    hull: &dyn VisualHull,
    lo: &Point3,
    hi: &Point3,
    voxel: f64,
) -> Result<CarvedHull, ReconError> {
    if !(voxel.is_finite() && voxel > 0.0) {
        return Err(ReconError::Accuracy {
            message: format!("voxel size {voxel} must be finite and > 0"),
        });
    }
    // Counted in f64 first: a tiny voxel must not overflow the product.
    let cells: Vec<f64> = (0..3)
        .map(|k| ((hi[k] - lo[k]) / voxel).ceil().max(1.0) + 2.0)
        .collect();
    let total = cells[0] * cells[1] * cells[2];
    if total.is_nan() || total > MAX_HULL_VOXELS as f64 {
        return Err(ReconError::Accuracy {
            message: format!(
                "{total:.3e} voxels of {voxel} m is more than {MAX_HULL_VOXELS} \
                 (MAX_HULL_VOXELS, about 500 MB): use a coarser --hull-voxel"
            ),
        });
    }
    let dims: Vec<usize> = cells.iter().map(|&c| c as usize).collect();
    let n = dims[0] * dims[1] * dims[2];
    let centre = |i: usize, j: usize, k: usize| {
        Point3::new(
            lo.x + (i as f64 - 0.5) * voxel,
            lo.y + (j as f64 - 0.5) * voxel,
            lo.z + (k as f64 - 0.5) * voxel,
        )
    };
    let mut points = Vec::with_capacity(n);
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                points.push(centre(i, j, k));
            }
        }
    }
    let mut inside = vec![false; n];
    hull.contains_batch(&points, &mut inside);
    let idx = |i: usize, j: usize, k: usize| (k * dims[1] + j) * dims[0] + i;
    let mut boundary = Vec::new();
    for k in 1..dims[2] - 1 {
        for j in 1..dims[1] - 1 {
            for i in 1..dims[0] - 1 {
                if inside[idx(i, j, k)]
                    && !(inside[idx(i - 1, j, k)]
                        && inside[idx(i + 1, j, k)]
                        && inside[idx(i, j - 1, k)]
                        && inside[idx(i, j + 1, k)]
                        && inside[idx(i, j, k - 1)]
                        && inside[idx(i, j, k + 1)])
                {
                    boundary.push(points[idx(i, j, k)]);
                }
            }
        }
    }
    Ok(CarvedHull {
        boundary,
        inside_voxels: inside.iter().filter(|b| **b).count(),
        voxel,
    })
}

/// Mean and maximum distance from each of `from` to its nearest point of `to` (brute force,
/// data-parallel; deterministic). Errors when either set is empty.
pub fn nearest_point_distances(from: &[Point3], to: &[Point3]) -> Result<(f64, f64), ReconError> {
    if from.is_empty() || to.is_empty() {
        return Err(ReconError::Accuracy {
            message: "nearest-point distances need two non-empty point sets".into(),
        });
    }
    let d: Vec<f64> = from
        .par_iter()
        .map(|p| {
            to.iter()
                .map(|q| (p - q).norm_squared())
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .collect();
    Ok((
        d.iter().sum::<f64>() / d.len() as f64,
        d.iter().copied().fold(0.0, f64::max),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Ball(f64);
    impl VisualHull for Ball {
        fn contains(&self, p: &Point3) -> bool {
            p.coords.norm() <= self.0
        }
    }

    #[test]
    fn a_carved_ball_has_its_radius_to_half_a_voxel() {
        let c = carve_hull(
            &Ball(0.05),
            &Point3::new(-0.06, -0.06, -0.06),
            &Point3::new(0.06, 0.06, 0.06),
            0.002,
        )
        .unwrap();
        assert!(!c.boundary.is_empty());
        for p in &c.boundary {
            let r = p.coords.norm();
            assert!(r <= 0.05 && r > 0.05 - 0.002 * 3f64.sqrt(), "{r}");
        }
        let vol = c.inside_voxels as f64 * 0.002f64.powi(3);
        assert!((vol / (4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3)) - 1.0).abs() < 0.05);
        let (mean, max) =
            nearest_point_distances(&[Point3::new(0.0, 0.0, 0.07)], &c.boundary).unwrap();
        assert!(nearest_point_distances(&[], &c.boundary).is_err());
        assert!((mean - 0.02).abs() < 0.003 && mean == max);
        assert!(
            carve_hull(
                &Ball(1.0),
                &Point3::origin(),
                &Point3::new(1.0, 1.0, 1.0),
                0.0
            )
            .is_err()
        );
    }
}
