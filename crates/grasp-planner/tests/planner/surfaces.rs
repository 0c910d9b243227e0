//! Test surfaces: parallels × meridians grids of spheres and ellipsoids with two poles, like
//! the reconstruction's reticulum (thesis Sec. 3.3), with outward normals.

use grasp_core::{Point3, SurfaceGrid, Unit, Vector3};
use hand_model::{Hand, HandOptions};

/// The DEXMART-like hand bundled with hand-model.
pub fn dexmart() -> Hand {
    Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap()
}

/// Finger indices of the named fingers.
pub fn fingers(hand: &Hand, names: &[&str]) -> Vec<usize> {
    names
        .iter()
        .map(|n| hand.finger_index(n).unwrap())
        .collect()
}

/// An ellipsoid `((x-c)/a)² + ((y-c)/b)² + ((z-c)/c)² = 1` sampled on `n` parallels × `n`
/// meridians plus two poles; cross neighbours wrap along parallels; poles link to their
/// nearest parallel.
pub fn ellipsoid_grid(center: Point3, semi: Vector3, n: usize) -> SurfaceGrid {
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let idx = |i: usize, j: usize| 2 + i * n + (j % n);
    // Poles first: 0 = top (+z), 1 = bottom.
    for s in [1.0, -1.0] {
        points.push(center + Vector3::new(0.0, 0.0, s * semi.z));
        normals.push(Unit::new_normalize(Vector3::new(0.0, 0.0, s)));
    }
    for i in 0..n {
        // Polar angle, avoiding the poles.
        let theta = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
        for j in 0..n {
            let phi = std::f64::consts::TAU * j as f64 / n as f64;
            let d = Vector3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let p = Vector3::new(semi.x * d.x, semi.y * d.y, semi.z * d.z);
            points.push(center + p);
            normals.push(Unit::new_normalize(Vector3::new(
                p.x / (semi.x * semi.x),
                p.y / (semi.y * semi.y),
                p.z / (semi.z * semi.z),
            )));
        }
    }
    let mut neighbours = vec![Vec::new(); points.len()];
    neighbours[0] = (0..n).map(|j| idx(0, j)).collect();
    neighbours[1] = (0..n).map(|j| idx(n - 1, j)).collect();
    for i in 0..n {
        for j in 0..n {
            let mut list = vec![idx(i, j + 1), idx(i, j + n - 1)];
            list.push(if i == 0 { 0 } else { idx(i - 1, j) });
            list.push(if i == n - 1 { 1 } else { idx(i + 1, j) });
            neighbours[idx(i, j)] = list;
        }
    }
    SurfaceGrid::new(points, normals, neighbours).unwrap()
}

/// A sphere grid.
pub fn sphere_grid(center: Point3, radius: f64, n: usize) -> SurfaceGrid {
    ellipsoid_grid(center, Vector3::repeat(radius), n)
}

/// Reticulum points nearest the equator at the given azimuths (degrees).
pub fn on_equator(center: Point3, radius: f64, azimuths_deg: &[f64]) -> Vec<Point3> {
    azimuths_deg
        .iter()
        .map(|a| {
            let a = a.to_radians();
            center + Vector3::new(a.cos(), a.sin(), 0.0) * radius
        })
        .collect()
}

/// Angles (deg) between consecutive contacts seen from `center`, about +z.
pub fn consecutive_angles(center: Point3, contacts: &[Point3]) -> Vec<f64> {
    let mut az: Vec<f64> = contacts
        .iter()
        .map(|p| {
            (p.y - center.y)
                .atan2(p.x - center.x)
                .to_degrees()
                .rem_euclid(360.0)
        })
        .collect();
    az.sort_by(f64::total_cmp);
    let n = az.len();
    (0..n)
        .map(|k| (az[(k + 1) % n] - az[k]).rem_euclid(360.0))
        .map(|d| if d == 0.0 { 360.0 } else { d })
        .collect()
}
