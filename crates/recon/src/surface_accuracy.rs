//! Accuracy of a reconstructed surface against a reference mesh (docs/conventions.md, File contracts:
//! `chamfer_mm`, `hausdorff_mm`).
//!
//! Sampling (documented contract, [`ACCURACY_SAMPLING`]): each direction draws `samples`
//! points uniformly **by area** on its source surface (seeded, deterministic: seed 5 on the
//! reconstruction, 7 on the reference), so a finely tessellated patch weighs what its area
//! weighs, not what its vertex count does. Each point's distance is the exact
//! point-to-triangle-mesh distance (parry `TriMesh`, BVH-accelerated). Chamfer = the mean of
//! the two directions' mean distances; Hausdorff = the largest distance found, over the
//! samples and over every vertex of both surfaces (vertices catch a spike the samples miss).

use grasp_core::Point3;
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::error::ReconError;

/// How [`surface_accuracy`] samples, in words (written beside the figures in reports).
pub const ACCURACY_SAMPLING: &str = "both ways area-uniform: N samples of each surface drawn \
     uniformly by area (seed 5 on the reconstruction, 7 on the reference), exact \
     point-to-triangle-mesh distance to the other; chamfer = mean of the two means, \
     hausdorff = largest distance over the samples and every vertex of both surfaces";

/// nalgebra point → parry (glam) vector, parry's point type.
fn to_parry(p: &Point3) -> ParryVector {
    ParryVector::new(p.x, p.y, p.z)
}

/// Symmetric distances between two surfaces (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceAccuracy {
    /// Chamfer distance: mean of the two directed mean distances (m).
    pub chamfer: f64,
    /// Hausdorff distance: max of the two directed maximum distances (m).
    pub hausdorff: f64,
    /// Mean distance from the reconstruction (area samples) to the reference (m).
    pub mean_to_reference: f64,
    /// Mean distance from the reference samples to the reconstruction (m).
    pub mean_from_reference: f64,
}

fn trimesh(vertices: &[Point3], triangles: &[[u32; 3]]) -> Result<TriMesh, ReconError> {
    TriMesh::new(vertices.iter().map(to_parry).collect(), triangles.to_vec()).map_err(|e| {
        ReconError::Accuracy {
            message: format!("invalid triangle mesh: {e:?}"),
        }
    })
}

/// `n` points uniformly distributed by area on a triangle mesh (seeded).
pub fn sample_surface(
    vertices: &[Point3],
    triangles: &[[u32; 3]],
    n: usize,
    seed: u64,
) -> Vec<Point3> {
    let areas: Vec<f64> = triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (
                vertices[t[0] as usize],
                vertices[t[1] as usize],
                vertices[t[2] as usize],
            );
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .collect();
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut total = 0.0;
    for a in &areas {
        total += a;
        cumulative.push(total);
    }
    if triangles.is_empty() || total.is_nan() || total <= 0.0 {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let x = rng.random_range(0.0..total);
            let k = cumulative
                .partition_point(|&c| c < x)
                .min(triangles.len() - 1);
            let t = triangles[k];
            let (a, b, c) = (
                vertices[t[0] as usize],
                vertices[t[1] as usize],
                vertices[t[2] as usize],
            );
            let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            a + (b - a) * u + (c - a) * v
        })
        .collect()
}

/// Mean and maximum exact distance from each of `points` to the triangle mesh
/// (`vertices`, `triangles`).
pub fn point_to_mesh_distances(
    points: &[Point3],
    vertices: &[Point3],
    triangles: &[[u32; 3]],
) -> Result<(f64, f64), ReconError> {
    if points.is_empty() || triangles.is_empty() {
        return Err(ReconError::Accuracy {
            message: "no points or no triangles".into(),
        });
    }
    let mesh = trimesh(vertices, triangles)?;
    let d: Vec<f64> = points
        .iter()
        .map(|p| mesh.distance_to_local_point(to_parry(p), false))
        .collect();
    Ok((
        d.iter().sum::<f64>() / d.len() as f64,
        d.iter().copied().fold(0.0, f64::max),
    ))
}

/// Distances between a reconstructed surface and a reference mesh (see the module docs),
/// `samples` area-uniform points each way.
pub fn surface_accuracy(
    recon_vertices: &[Point3],
    recon_triangles: &[[u32; 3]],
    reference_vertices: &[Point3],
    reference_triangles: &[[u32; 3]],
    samples: usize,
) -> Result<SurfaceAccuracy, ReconError> {
    if recon_vertices.is_empty() || reference_triangles.is_empty() || recon_triangles.is_empty() {
        return Err(ReconError::Accuracy {
            message: "both surfaces need triangles".into(),
        });
    }
    let n = samples.max(1);
    let to = sample_surface(recon_vertices, recon_triangles, n, 5);
    let from = sample_surface(reference_vertices, reference_triangles, n, 7);
    if to.is_empty() || from.is_empty() {
        return Err(ReconError::Accuracy {
            message: "a surface has no area to sample (degenerate or NaN triangles)".into(),
        });
    }
    let (to_mean, to_max) = point_to_mesh_distances(&to, reference_vertices, reference_triangles)?;
    let (from_mean, from_max) = point_to_mesh_distances(&from, recon_vertices, recon_triangles)?;
    let (_, to_vertex_max) =
        point_to_mesh_distances(recon_vertices, reference_vertices, reference_triangles)?;
    let (_, from_vertex_max) =
        point_to_mesh_distances(reference_vertices, recon_vertices, recon_triangles)?;
    Ok(SurfaceAccuracy {
        chamfer: 0.5 * (to_mean + from_mean),
        hausdorff: to_max.max(from_max).max(to_vertex_max).max(from_vertex_max),
        mean_to_reference: to_mean,
        mean_from_reference: from_mean,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of radius `r` about the origin: `n` stacks, `2n` slices, poles shared.
    fn sphere(r: f64, n: usize) -> (Vec<Point3>, Vec<[u32; 3]>) {
        use std::f64::consts::{PI, TAU};
        let slices = 2 * n;
        let mut v = vec![Point3::new(0.0, 0.0, r)];
        for i in 1..n {
            let t = PI * i as f64 / n as f64;
            for j in 0..slices {
                let p = TAU * j as f64 / slices as f64;
                v.push(Point3::new(
                    r * t.sin() * p.cos(),
                    r * t.sin() * p.sin(),
                    r * t.cos(),
                ));
            }
        }
        v.push(Point3::new(0.0, 0.0, -r));
        let ring = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
        let south = (v.len() - 1) as u32;
        let mut t = Vec::new();
        for j in 0..slices {
            t.push([0, ring(1, j), ring(1, j + 1)]);
            t.push([south, ring(n - 1, j + 1), ring(n - 1, j)]);
        }
        for i in 1..n - 1 {
            for j in 0..slices {
                let (a, b, c, d) = (
                    ring(i, j),
                    ring(i, j + 1),
                    ring(i + 1, j + 1),
                    ring(i + 1, j),
                );
                t.push([a, d, c]);
                t.push([a, c, b]);
            }
        }
        (v, t)
    }

    #[test]
    fn concentric_spheres_are_their_radius_difference_apart() {
        let (a, ta) = sphere(0.05, 48);
        let (b, tb) = sphere(0.052, 48);
        let acc = surface_accuracy(&b, &tb, &a, &ta, 4000).unwrap();
        assert!((acc.chamfer - 0.002).abs() < 1e-4, "{acc:?}");
        assert!((acc.hausdorff - 0.002).abs() < 2e-4, "{acc:?}");
        let same = surface_accuracy(&a, &ta, &a, &ta, 2000).unwrap();
        assert!(same.chamfer < 1e-6 && same.hausdorff < 1e-4, "{same:?}");
        // Samples lie on the surface and are deterministic.
        let s1 = sample_surface(&a, &ta, 100, 3);
        assert_eq!(s1, sample_surface(&a, &ta, 100, 3));
        assert!(s1.iter().all(|p| (p.coords.norm() - 0.05).abs() < 3e-4));
        assert!(surface_accuracy(&[], &[], &a, &ta, 10).is_err());
        assert!(sample_surface(&a, &[], 10, 1).is_empty());
    }

    /// A surface whose vertices crowd where it is exact: the left half of a unit square on the
    /// reference (a 100 × 100 grid, 10 201 vertices), the right half `d` above it (two
    /// triangles, 4 vertices). Vertex-weighted, the offset half would weigh 4 in 10 205;
    /// by area it weighs half. Expected, exactly: to = d/2, from = d/2 − d²/2 (a reference
    /// point right of x = 0.5 is nearer the left half's edge when closer than d).
    #[test]
    fn uneven_tessellation_weighs_by_area_not_by_vertex_count() {
        let d = 0.01;
        let m = 100;
        let mut v = Vec::new();
        let mut t = Vec::new();
        for j in 0..=m {
            for i in 0..=m {
                v.push(Point3::new(
                    0.5 * i as f64 / m as f64,
                    j as f64 / m as f64,
                    0.0,
                ));
            }
        }
        let at = |i: usize, j: usize| (j * (m + 1) + i) as u32;
        for j in 0..m {
            for i in 0..m {
                t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        let o = v.len() as u32;
        for (x, y) in [(0.5, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 1.0)] {
            v.push(Point3::new(x, y, d));
        }
        t.push([o, o + 1, o + 2]);
        t.push([o, o + 2, o + 3]);
        let reference = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let rt = [[0, 1, 2], [0, 2, 3]];
        let acc = surface_accuracy(&v, &t, &reference, &rt, 40_000).unwrap();
        let expected = 0.5 * (0.5 * d + 0.5 * d - 0.5 * d * d);
        assert!(
            (acc.mean_to_reference / (0.5 * d) - 1.0).abs() < 0.02,
            "{acc:?}"
        );
        assert!(
            (acc.mean_from_reference / (0.5 * d - 0.5 * d * d) - 1.0).abs() < 0.02,
            "{acc:?}"
        );
        assert!(
            (acc.chamfer / expected - 1.0).abs() < 0.02,
            "{acc:?} vs {expected}"
        );
        assert!((acc.hausdorff - d).abs() < 1e-12, "{acc:?}");
        // The vertex-weighted figure this replaced: the offset half all but vanishes.
        let (vertex_mean, _) = point_to_mesh_distances(&v, &reference, &rt).unwrap();
        assert!(vertex_mean < 0.001 * d, "{vertex_mean}");
    }
}
