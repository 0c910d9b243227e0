//! The cones of the silhouettes' outlines, circumscribed by a few planes each: a tighter
//! convex bound of the visual hull than the bounding-box polyhedron `P` of eq. (3.1), used
//! to make the enlarged ellipsoid contain the hull by construction ([`crate::preshape`]).

use grasp_core::{Point3, Vector3};

use crate::halfspaces::HalfspaceSystem;

/// Planes per view of [`outline_planes`]: the circumscribed polygon of `OUTLINE_PLANES`
/// sides reaches at most `1 / cos(π / 32) − 1 ≈ 0.5 %` beyond the outline's convex hull.
pub const OUTLINE_PLANES: usize = 32;

/// Planes bounding each view's silhouette cone, in `world` (m), [`OUTLINE_PLANES`] per
/// view. `boundary_rays` are rays `(camera centre, direction)` through a silhouette's
/// outline (any points of it, in any order: only their convex hull matters), **one view's
/// rays consecutive**; a view is a run of rays with the same origin.
///
/// Per view: the rays are projected centrally onto the plane perpendicular to their mean
/// direction `c` at unit distance, `p_j = (r_j·u, r_j·v) / (r_j·c)` (`u` along the first
/// ray's part across `c`, so the planes move with the scene); for each of the
/// directions `w_k` at angles `2πk / OUTLINE_PLANES`, the supporting line
/// `p·w_k = h_k = max_j p_j·w_k` is the trace of the plane through the camera centre with
/// normal `w_k,x u + w_k,y v − h_k c`. Every point in front of the camera that projects
/// inside the outline is inside all of them, so their intersection over the views contains
/// the visual hull. A view with fewer than 3 rays, a non-finite one, one at 90° or more
/// from the mean (no central projection), or all along one line gives no plane: the bound is then looser, never
/// wrong.
pub fn outline_planes(boundary_rays: &[(Point3, Vector3)]) -> HalfspaceSystem {
    let mut out = HalfspaceSystem {
        normals: Vec::new(),
        offsets: Vec::new(),
    };
    let mut start = 0;
    while start < boundary_rays.len() {
        let origin = boundary_rays[start].0;
        let end = boundary_rays[start..]
            .iter()
            .position(|(o, _)| *o != origin)
            .map_or(boundary_rays.len(), |k| start + k);
        if let Some(planes) = view_planes(&boundary_rays[start..end]) {
            for n in planes {
                out.offsets.push(n.dot(&origin.coords));
                out.normals.push(n);
            }
        }
        start = end;
    }
    out
}

/// The unit outward normals of one view's circumscribed cone (see [`outline_planes`]).
fn view_planes(rays: &[(Point3, Vector3)]) -> Option<Vec<Vector3>> {
    if rays.len() < 3 {
        return None;
    }
    let mut c = Vector3::zeros();
    for (_, d) in rays {
        let n = d.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        c += d / n;
    }
    let c = c.try_normalize(1e-12)?;
    // The in-plane basis from the view's own rays (the first one not along `c`), so the
    // planes move with the scene: the bound does not depend on the world frame.
    let u = rays
        .iter()
        .find_map(|(_, d)| (d - c * d.dot(&c)).try_normalize(1e-9 * d.norm()))?;
    let v = c.cross(&u);
    let mut projected = Vec::with_capacity(rays.len());
    for (_, d) in rays {
        let depth = d.dot(&c);
        if depth <= 1e-9 * d.norm() {
            return None;
        }
        projected.push((d.dot(&u) / depth, d.dot(&v) / depth));
    }
    Some(
        (0..OUTLINE_PLANES)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / OUTLINE_PLANES as f64;
                let (wx, wy) = (a.cos(), a.sin());
                let h = projected
                    .iter()
                    .map(|(x, y)| x * wx + y * wy)
                    .fold(f64::NEG_INFINITY, f64::max);
                (u * wx + v * wy - c * h).normalize()
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rays from `o` through a regular `m`-gon at distance 1 along -z, radius `r`.
    fn polygon_rays(o: Point3, m: usize, r: f64) -> Vec<(Point3, Vector3)> {
        (0..m)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / m as f64 + 0.1;
                (o, Vector3::new(r * a.cos(), r * a.sin(), -1.0))
            })
            .collect()
    }

    #[test]
    fn the_cone_holds_every_ray_and_circumscribes_the_outline_closely() {
        let o = Point3::new(0.0, 0.0, 1.0);
        let rays = polygon_rays(o, 40, 0.1);
        let h = outline_planes(&rays);
        assert_eq!(h.len(), OUTLINE_PLANES);
        // Every point along every ray (in front of the camera) is inside; the axis strictly.
        assert!(h.max_violation(&Point3::new(0.0, 0.0, 0.0)) < -0.05);
        for (_, d) in &rays {
            for t in [0.2, 0.7, 1.5] {
                assert!(h.max_violation(&(o + d * t)) < 1e-12);
            }
        }
        // Close: 1.5 % beyond the outline is outside in every direction (the 32-gon reaches
        // at most 1/cos(π/32) − 1 ≈ 0.5 % beyond a circle, the 40-gon is 0.3 % inside one).
        for (_, d) in &rays {
            let out = Vector3::new(d.x * 1.015, d.y * 1.015, d.z);
            assert!(h.max_violation(&(o + out * 0.7)) > 0.0);
        }
        // Views are runs of one origin; the order of a view's rays does not matter.
        let mut two = rays.clone();
        let mut other = polygon_rays(Point3::new(1.0, 0.0, 0.0), 9, 0.2);
        other.swap(1, 5);
        two.extend(
            other
                .iter()
                .map(|(o, d)| (*o, Vector3::new(-d.z, d.y, d.x))),
        );
        assert_eq!(outline_planes(&two).len(), 2 * OUTLINE_PLANES);
        assert!(outline_planes(&rays[..2]).is_empty());
    }
}
