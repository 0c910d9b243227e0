//! Test surfaces: parallels × meridians grids of spheres and ellipsoids with two poles, like
//! the reconstruction's reticulum (thesis Sec. 3.3), with outward normals.

use grasp_core::{Point3, SurfaceGrid, Vector3};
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
/// meridians plus two poles ([`SurfaceGrid::ellipsoid`]).
pub fn ellipsoid_grid(center: Point3, semi: Vector3, n: usize) -> SurfaceGrid {
    SurfaceGrid::ellipsoid(center, semi, n).unwrap()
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
