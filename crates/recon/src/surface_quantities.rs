//! Quantities of the current reticulum surface: outward unit normals, the enclosed signed
//! volume and its centroid (divergence theorem over the triangulation of
//! [`Reticulum::for_each_triangle`]). World frame, metres.

use grasp_core::{Point3, Unit, Vector3};

use crate::reticulum::Reticulum;

/// Signed volume (m³) enclosed by the triangulated reticulum, and its centroid: by the
/// divergence theorem each triangle `(a, b, c)` contributes the tetrahedron with a
/// reference point `o` (the point mean, to limit cancellation):
/// `V_t = (a − o)·((b − o) × (c − o))/6`, centroid `o + (a + b + c − 3o)/4`. Positive for an
/// outward-oriented surface. The centroid is `None` when `|V|` is (near) zero.
pub fn volume_and_centroid(reticulum: &Reticulum, positions: &[Point3]) -> (f64, Option<Point3>) {
    let o = positions.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / positions.len() as f64;
    let mut vol = 0.0;
    let mut moment = Vector3::zeros();
    reticulum.for_each_triangle(|[a, b, c]| {
        let (pa, pb, pc) = (
            positions[a].coords - o,
            positions[b].coords - o,
            positions[c].coords - o,
        );
        let v = pa.dot(&pb.cross(&pc)) / 6.0;
        vol += v;
        moment += (pa + pb + pc) * (v / 4.0);
    });
    let scale = positions
        .iter()
        .map(|p| (p.coords - o).norm())
        .fold(0.0, f64::max);
    let centroid = (vol.abs() > 1e-12 * scale.powi(3)).then(|| Point3::from(o + moment / vol));
    (vol, centroid)
}

/// Outward unit normals (thesis Sec. 3.4 needs them for the floating fingertips), written
/// into `out` (one per point; allocation-free).
///
/// Grid point `(i, j)`: `n ∝ (x_{i,j+1} − x_{i,j−1}) × (x_{i+1,j} − x_{i−1,j})` — the
/// parallel-direction difference crossed with the meridian-direction difference (the pole
/// standing in for the missing parallel); with the reticulum's `(u, v)` layout this points
/// outward. Poles: the sum of their fan triangles' area vectors. The whole field is then
/// flipped if the enclosed signed volume is negative, so the normals point away from the
/// enclosed volume whatever the surface's handedness. A degenerate normal falls back to the
/// direction away from the point mean.
pub fn compute_normals(reticulum: &Reticulum, positions: &[Point3], out: &mut [Unit<Vector3>]) {
    let n = reticulum.n_meridians();
    let (south, north) = (reticulum.south_pole(), reticulum.north_pole());
    let mean =
        positions.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / positions.len() as f64;
    let fallback =
        |p: &Point3| Unit::try_new(p.coords - mean, 1e-300).unwrap_or_else(Vector3::x_axis);
    let (vol, _) = volume_and_centroid(reticulum, positions);
    let sign = if vol < 0.0 { -1.0 } else { 1.0 };
    for i in 0..n {
        for j in 0..n {
            let p = i * n + j;
            let east = positions[i * n + (j + 1) % n];
            let west = positions[i * n + (j + n - 1) % n];
            let below = positions[if i == 0 { south } else { p - n }];
            let above = positions[if i + 1 == n { north } else { p + n }];
            let nrm = (east - west).cross(&(above - below)) * sign;
            out[p] = Unit::try_new(nrm, 1e-300).unwrap_or_else(|| fallback(&positions[p]));
        }
    }
    let mut s = Vector3::zeros();
    let mut nn = Vector3::zeros();
    let sp = positions[south];
    let np = positions[north];
    for j in 0..n {
        let (a, b) = (positions[j], positions[(j + 1) % n]);
        s += (b - sp).cross(&(a - sp));
        let (c, d) = (
            positions[(n - 1) * n + j],
            positions[(n - 1) * n + (j + 1) % n],
        );
        nn += (d - c).cross(&(np - c));
    }
    out[south] = Unit::try_new(s * sign, 1e-300).unwrap_or_else(|| fallback(&sp));
    out[north] = Unit::try_new(nn * sign, 1e-300).unwrap_or_else(|| fallback(&np));
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::Ellipsoid;

    #[test]
    fn sphere_volume_centroid_and_normals() {
        let c = Point3::new(0.1, -0.2, 0.3);
        let r = Reticulum::new(1602).unwrap();
        let pts = r.initial_positions(&Ellipsoid::sphere(c, 0.05).unwrap());
        let (v, cen) = volume_and_centroid(&r, &pts);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
        assert!(
            v > 0.0 && (v - exact).abs() / exact < 0.01,
            "{v} vs {exact}"
        );
        assert!((cen.unwrap() - c).norm() < 1e-9);
        let mut nrm = vec![Vector3::x_axis(); r.len()];
        compute_normals(&r, &pts, &mut nrm);
        for (p, n) in pts.iter().zip(&nrm) {
            let radial = (p - c).normalize();
            assert!(n.dot(&radial) > 0.99, "{}", n.dot(&radial));
        }
    }
}
