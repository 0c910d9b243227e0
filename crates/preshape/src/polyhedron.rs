//! The polyhedron `P = {x : A x ≤ d}` of eq. (3.1) and its vertices, by halfspace
//! intersection through the dual convex hull (thesis Sec. 3.2.3: the vertices `x_v`, the
//! LP's basic feasible solutions).

use grasp_core::{Matrix3, Point3, Vector3};
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::transformation::try_convex_hull;

use crate::error::PreshapeError;
use crate::halfspaces::HalfspaceSystem;
use crate::interior_point::chebyshev_center;

/// Parameters of [`polyhedron_vertices`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolyhedronParams {
    /// Vertices closer than `merge_tolerance × extent` are merged (`extent` = the largest
    /// distance of a vertex from the interior point, m). Default `1e-9`.
    pub merge_tolerance: f64,
    /// Every vertex must satisfy `A x ≤ d + feasibility_tolerance × extent`. Default `1e-9`.
    pub feasibility_tolerance: f64,
    /// Half-width of the LP's search box and the largest admissible vertex distance from the
    /// interior point, in units of the system's length scale `L` (the largest distance from
    /// the planes' least-squares point to a plane). A polyhedron reaching farther than
    /// `search_box × L` is reported as unbounded. Default `1e4`.
    pub search_box: f64,
}

impl Default for PolyhedronParams {
    fn default() -> Self {
        Self {
            merge_tolerance: 1e-9,
            feasibility_tolerance: 1e-9,
            search_box: 1e4,
        }
    }
}

impl PolyhedronParams {
    fn validate(&self) -> Result<(), PreshapeError> {
        for (name, value) in [
            ("merge_tolerance", self.merge_tolerance),
            ("feasibility_tolerance", self.feasibility_tolerance),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PreshapeError::InvalidParameter {
                    name,
                    value,
                    expected: "finite, ≥ 0",
                });
            }
        }
        if !(self.search_box.is_finite() && self.search_box > 1.0) {
            return Err(PreshapeError::InvalidParameter {
                name: "search_box",
                value: self.search_box,
                expected: "finite, > 1",
            });
        }
        Ok(())
    }
}

/// What [`polyhedron_vertices`] did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolyhedronInfo {
    /// Smallest distance of the interior point from a plane (m): the radius of the largest
    /// inscribed ball (Chebyshev radius).
    pub inscribed_radius: f64,
    /// Interior-point iterations of the LP (clarabel).
    pub lp_iterations: u32,
    /// Length scale `L` of the system (m), see [`PolyhedronParams::search_box`].
    pub length_scale: f64,
    /// Rows of `A x ≤ d`.
    pub planes: usize,
    /// Planes that support a face of `P` (vertices of the dual hull).
    pub active_planes: usize,
    /// Triangles of the dual convex hull (each maps to a primal vertex before merging).
    pub facets: usize,
    /// Dual triangles of (near) zero area, skipped (their plane is undefined).
    pub degenerate_facets: usize,
    /// Primal vertices merged as duplicates (several dual triangles on one dual plane, i.e.
    /// more than three planes through one vertex).
    pub merged_duplicates: usize,
    /// Largest distance of a vertex from the interior point (m).
    pub extent: f64,
    /// `max_{v,i} (a_i·x_v − d_i)` over the output vertices (m); ≤ tolerance.
    pub max_violation: f64,
}

/// The bounded polyhedron `P = {x : A x ≤ d}` of eq. (3.1), in `world` (m).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Polyhedron {
    /// The vertices `x_v` (duplicates merged), `world` (m).
    pub vertices: Vec<Point3>,
    /// A strictly interior point: the Chebyshev centre found by the LP, `world` (m).
    pub interior_point: Point3,
    /// Counts and residuals.
    pub info: PolyhedronInfo,
}

/// The smallest slack, in units of the length scale `L`, an interior-point hint of
/// [`polyhedron_vertices_about`] must have from every plane.
pub const HINT_SLACK: f64 = 0.02;

/// The vertices of `P = {x : A x ≤ d}` (eq. (3.1)), in `world`.
///
/// 1. Reference point `r` = least-squares point of the planes and length scale `L`
///    (planes with coplanar normals, or all passing through one point, cannot bound `P`:
///    [`PreshapeError::UnboundedPolyhedron`]).
/// 2. Interior point `x0` by LP (clarabel): maximise `t` s.t. `a_i·x + t ≤ d_i`, `t` and
///    `x − r` capped by `search_box × L` (the Chebyshev centre). `t ≤ 0`:
///    [`PreshapeError::EmptyPolyhedron`].
/// 3. Dual points `y_i = a_i / (d_i − a_i·x0)` (scaled by `L`), their 3-D convex hull
///    (`parry3d_f64::transformation::try_convex_hull`). `P` is bounded iff `0` is strictly
///    inside the hull; every hull facet `{y : n·y = c}` (`n` unit, outward, `c > 0`) is a
///    primal vertex `x0 + n / c` (then refined by least squares on its active planes).
///    A facet with `c < 1/search_box` (a vertex beyond `search_box × L`) means `P` is
///    unbounded.
/// 4. Duplicates within `merge_tolerance × extent` are merged; every vertex is checked
///    against `A x ≤ d + feasibility_tolerance × extent`.
///
/// Normals need not be unit on input (rows are normalised). Errors: empty or mismatched
/// input, NaN, zero normals, unbounded or empty `P`, a hull or LP failure.
pub fn polyhedron_vertices(
    h: &HalfspaceSystem,
    params: &PolyhedronParams,
) -> Result<Polyhedron, PreshapeError> {
    polyhedron_vertices_about(h, None, params)
}

/// [`polyhedron_vertices`], with a guess of an interior point: when `hint` lies inside
/// every plane by at least [`HINT_SLACK`] `× L`, it is the interior point and the LP of
/// step 2 is skipped (`info.lp_iterations` is then 0, `inscribed_radius` the hint's
/// smallest slack); otherwise the LP runs as without it. The vertices are the same either
/// way (to the merge tolerance); only their order may differ.
pub fn polyhedron_vertices_about(
    h: &HalfspaceSystem,
    hint: Option<Point3>,
    params: &PolyhedronParams,
) -> Result<Polyhedron, PreshapeError> {
    params.validate()?;
    let h = h.normalized()?;
    let d = dual_vertices(&h, hint, params)?;
    let (x0, scale) = (d.interior_point, d.length_scale);
    let raw: Vec<Point3> = d.raw.iter().map(|v| refine(&h, *v, scale)).collect();

    // 4. Merge and verify.
    let extent = raw.iter().map(|v| (v - x0).norm()).fold(0.0, f64::max);
    let merge_tol = params.merge_tolerance * extent;
    let (vertices, merged) = merge_duplicates(raw, merge_tol);
    let tol = params.feasibility_tolerance * extent;
    let mut max_violation = f64::NEG_INFINITY;
    for (iv, v) in vertices.iter().enumerate() {
        for (ip, (a, d)) in h.normals.iter().zip(&h.offsets).enumerate() {
            let viol = a.dot(&v.coords) - d;
            if viol > tol {
                return Err(PreshapeError::VertexOutside {
                    vertex: iv,
                    plane: ip,
                    violation: viol,
                    tolerance: tol,
                });
            }
            max_violation = max_violation.max(viol);
        }
    }
    Ok(Polyhedron {
        vertices,
        interior_point: x0,
        info: PolyhedronInfo {
            inscribed_radius: d.inscribed_radius,
            lp_iterations: d.lp_iterations,
            length_scale: scale,
            planes: h.len(),
            active_planes: d.active_planes,
            facets: d.facets,
            degenerate_facets: d.degenerate_facets,
            merged_duplicates: merged,
            extent,
            max_violation,
        },
    })
}

/// The vertices of `P = {x : A x ≤ d}` as steps 1–3 of [`polyhedron_vertices`] find them:
/// one per facet of the dual hull, neither refined nor merged (a vertex where more than
/// three planes meet appears several times), each exact to rounding. Enough for a maximum
/// over `P`'s vertices (a convex function's maximum over `P`), at a fraction of the cost
/// with many planes. `hint` as in [`polyhedron_vertices_about`].
pub fn unrefined_vertices(
    h: &HalfspaceSystem,
    hint: Option<Point3>,
    params: &PolyhedronParams,
) -> Result<Vec<Point3>, PreshapeError> {
    params.validate()?;
    Ok(dual_vertices(&h.normalized()?, hint, params)?.raw)
}

/// Steps 1–3 of [`polyhedron_vertices`] on a normalised system.
struct DualVertices {
    raw: Vec<Point3>,
    interior_point: Point3,
    length_scale: f64,
    inscribed_radius: f64,
    lp_iterations: u32,
    active_planes: usize,
    facets: usize,
    degenerate_facets: usize,
}

fn dual_vertices(
    h: &HalfspaceSystem,
    hint: Option<Point3>,
    params: &PolyhedronParams,
) -> Result<DualVertices, PreshapeError> {
    let m = h.len();
    if m < 4 {
        return Err(PreshapeError::unbounded(m));
    }
    // 1. Least-squares point and length scale.
    let mut n = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (a, d) in h.normals.iter().zip(&h.offsets) {
        n += a * a.transpose();
        rhs += a * *d;
    }
    let eig = n.symmetric_eigen();
    let (lmin, lmax) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    if lmin.is_nan() || lmin <= 1e-12 * lmax {
        // All normals (near) coplanar: P contains a line.
        return Err(PreshapeError::unbounded(m));
    }
    let reference = Point3::from(
        eig.eigenvectors * (eig.eigenvectors.transpose() * rhs).component_div(&eig.eigenvalues),
    );
    let scale = h
        .normals
        .iter()
        .zip(&h.offsets)
        .map(|(a, d)| (d - a.dot(&reference.coords)).abs())
        .fold(0.0, f64::max);
    if scale.is_nan() || scale <= 1e-12 * reference.coords.norm() || scale == 0.0 {
        // Every plane passes through one point: P is a cone (unbounded) or that point.
        return Err(PreshapeError::unbounded(m));
    }

    // 2. Interior point: the hint when it is well inside, else the Chebyshev centre.
    let hinted = hint.filter(|x| {
        x.iter().all(|v| v.is_finite())
            && h.normals
                .iter()
                .zip(&h.offsets)
                .all(|(a, d)| d - a.dot(&x.coords) >= HINT_SLACK * scale)
    });
    let cheb = match hinted {
        Some(center) => crate::interior_point::ChebyshevCenter {
            center,
            radius: f64::INFINITY,
            iterations: 0,
        },
        None => chebyshev_center(h, &reference, scale, params.search_box)?,
    };
    let x0 = cheb.center;
    let slacks: Vec<f64> = h
        .normals
        .iter()
        .zip(&h.offsets)
        .map(|(a, d)| d - a.dot(&x0.coords))
        .collect();
    let inscribed = slacks.iter().copied().fold(f64::INFINITY, f64::min);
    if !(cheb.radius > 0.0 && inscribed > 1e-12 * scale) {
        return Err(PreshapeError::EmptyPolyhedron {
            inscribed_radius: inscribed.min(cheb.radius),
        });
    }

    // 3. Dual hull.
    let dual: Vec<Point3> = h
        .normals
        .iter()
        .zip(&slacks)
        .map(|(a, s)| Point3::from(a * (scale / s)))
        .collect();
    // parry (glam) takes points as vectors; nalgebra ↔ glam at the call.
    let dual_parry: Vec<_> = dual
        .iter()
        .map(|p| ParryVector::new(p.x, p.y, p.z))
        .collect();
    let (hull_pts, tris) = try_convex_hull(&dual_parry).map_err(|e| PreshapeError::ConvexHull {
        reason: format!("{e:?}"),
    })?;
    let hull: Vec<Point3> = hull_pts
        .into_iter()
        .map(|v| Point3::new(v.x, v.y, v.z))
        .collect();
    if hull.len() < 4 || tris.len() < 4 {
        return Err(PreshapeError::unbounded(m));
    }
    let centroid = Point3::from(hull.iter().map(|p| p.coords).sum::<Vector3>() / hull.len() as f64);
    let dual_size = hull.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
    let mut raw = Vec::with_capacity(tris.len());
    let mut degenerate = 0usize;
    for t in &tris {
        let [p0, p1, p2] = t.map(|i| hull[i as usize]);
        let cross = (p1 - p0).cross(&(p2 - p0));
        let area2 = cross.norm();
        if area2.is_nan() || area2 <= 1e-13 * dual_size * dual_size {
            degenerate += 1;
            continue;
        }
        let mut nrm = cross / area2;
        if nrm.dot(&(p0 - centroid)) < 0.0 {
            nrm = -nrm;
        }
        let c = nrm.dot(&p0.coords);
        if c.is_nan() || c <= 1.0 / params.search_box {
            return Err(PreshapeError::unbounded(m));
        }
        raw.push(x0 + nrm * (scale / c));
    }
    if raw.len() < 4 {
        return Err(PreshapeError::unbounded(m));
    }
    Ok(DualVertices {
        raw,
        interior_point: x0,
        length_scale: scale,
        inscribed_radius: inscribed,
        lp_iterations: cheb.iterations,
        active_planes: hull.len(),
        facets: tris.len(),
        degenerate_facets: degenerate,
    })
}

/// `points` with every point within `tol` of an earlier kept one dropped (the first of a
/// cluster is kept, in order), and how many were dropped. The kept points are indexed by
/// their x coordinate, so a point is compared only with those whose x is within `tol` of
/// its own (the same answer as comparing with all of them, without the quadratic cost).
fn merge_duplicates(points: Vec<Point3>, tol: f64) -> (Vec<Point3>, usize) {
    // f64 → i64 that sorts as `f64::total_cmp` does.
    let key = |x: f64| {
        let b = x.to_bits() as i64;
        b ^ (((b >> 63) as u64) >> 1) as i64
    };
    let mut kept: Vec<Point3> = Vec::with_capacity(points.len());
    let mut by_x: std::collections::BTreeMap<i64, Vec<usize>> = std::collections::BTreeMap::new();
    let mut merged = 0;
    for v in points {
        // ±0 compare equal but sort apart: widen a zero bound to take both.
        let (lo, hi) = (v.x - tol, v.x + tol);
        let lo = if lo == 0.0 { -0.0 } else { lo };
        let hi = if hi == 0.0 { 0.0 } else { hi };
        let near = by_x
            .range(key(lo)..=key(hi))
            .any(|(_, ids)| ids.iter().any(|&i| (kept[i] - v).norm() <= tol));
        if near {
            merged += 1;
        } else {
            by_x.entry(key(v.x)).or_default().push(kept.len());
            kept.push(v);
        }
    }
    (kept, merged)
}

/// Least-squares refinement of a vertex on its active planes (those within `1e-7 L`), kept
/// only when the active normals are well conditioned and the correction is small.
fn refine(h: &HalfspaceSystem, v: Point3, scale: f64) -> Point3 {
    let tol = 1e-7 * scale;
    let mut n = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    let mut count = 0;
    for (a, d) in h.normals.iter().zip(&h.offsets) {
        let r = a.dot(&v.coords) - d;
        if r.abs() <= tol {
            n += a * a.transpose();
            rhs += a * (-r);
            count += 1;
        }
    }
    if count < 3 {
        return v;
    }
    let eig = n.symmetric_eigen();
    if eig.eigenvalues.min().is_nan() || eig.eigenvalues.min() <= 1e-6 * eig.eigenvalues.max() {
        return v;
    }
    let dv =
        eig.eigenvectors * (eig.eigenvectors.transpose() * rhs).component_div(&eig.eigenvalues);
    if dv.norm() <= tol { v + dv } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis_box(lo: [f64; 3], hi: [f64; 3]) -> HalfspaceSystem {
        let mut h = HalfspaceSystem {
            normals: vec![],
            offsets: vec![],
        };
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            h.normals.push(e);
            h.offsets.push(hi[k]);
            h.normals.push(-e * 2.0); // not unit on purpose
            h.offsets.push(-lo[k] * 2.0);
        }
        h
    }

    #[test]
    fn box_vertices_and_chebyshev_centre() {
        let h = axis_box([0.0, 0.0, 0.0], [2.0, 1.0, 1.0]);
        let p = polyhedron_vertices(&h, &PolyhedronParams::default()).unwrap();
        assert_eq!(p.vertices.len(), 8);
        assert_eq!(p.info.facets, 8);
        assert_eq!(p.info.active_planes, 6);
        assert!(
            (p.info.inscribed_radius - 0.5).abs() < 1e-6,
            "{}",
            p.info.inscribed_radius
        );
        for s in 0..8 {
            let corner = Point3::new(
                if s & 1 == 0 { 0.0 } else { 2.0 },
                if s & 2 == 0 { 0.0 } else { 1.0 },
                if s & 4 == 0 { 0.0 } else { 1.0 },
            );
            assert!(
                p.vertices.iter().any(|v| (v - corner).norm() < 1e-12),
                "{corner} missing"
            );
        }
        // A redundant plane changes nothing.
        let mut h2 = h.clone();
        h2.normals.push(Vector3::new(1.0, 1.0, 1.0));
        h2.offsets.push(10.0);
        let p2 = polyhedron_vertices(&h2, &PolyhedronParams::default()).unwrap();
        assert_eq!((p2.vertices.len(), p2.info.active_planes), (8, 6));
    }

    #[test]
    fn tetrahedron_unbounded_and_empty() {
        let h = HalfspaceSystem {
            normals: vec![
                -Vector3::x(),
                -Vector3::y(),
                -Vector3::z(),
                Vector3::repeat(1.0),
            ],
            offsets: vec![0.0, 0.0, 0.0, 1.0],
        };
        let p = polyhedron_vertices(&h, &PolyhedronParams::default()).unwrap();
        assert_eq!(p.vertices.len(), 4);
        // Drop a face of the box: unbounded.
        let mut open = axis_box([0.0; 3], [1.0; 3]);
        open.normals.pop();
        open.offsets.pop();
        let err = polyhedron_vertices(&open, &PolyhedronParams::default()).unwrap_err();
        assert!(
            matches!(
                err,
                PreshapeError::UnboundedPolyhedron {
                    views: 2,
                    needed_more: 0
                }
            ),
            "{err:?}"
        );
        // A slab only (normals coplanar): unbounded.
        let mut slab = axis_box([0.0; 3], [1.0; 3]);
        slab.normals.truncate(4);
        slab.offsets.truncate(4);
        assert!(matches!(
            polyhedron_vertices(&slab, &PolyhedronParams::default()),
            Err(PreshapeError::UnboundedPolyhedron { .. })
        ));
        // x ≥ 1 and x ≤ 0: empty.
        let mut empty = axis_box([1.0, 0.0, 0.0], [0.0, 1.0, 1.0]);
        empty.offsets[0] = 0.0;
        assert!(matches!(
            polyhedron_vertices(&empty, &PolyhedronParams::default()),
            Err(PreshapeError::EmptyPolyhedron { .. })
        ));
        // Mismatched lengths, NaN, zero normal, bad parameters.
        let mut bad = h.clone();
        bad.offsets.pop();
        assert!(matches!(
            polyhedron_vertices(&bad, &PolyhedronParams::default()),
            Err(PreshapeError::LengthMismatch { .. })
        ));
        let mut bad = h.clone();
        bad.offsets[1] = f64::NAN;
        assert!(matches!(
            polyhedron_vertices(&bad, &PolyhedronParams::default()),
            Err(PreshapeError::NonFinite { index: 1, .. })
        ));
        let mut bad = h.clone();
        bad.normals[2] = Vector3::zeros();
        assert!(matches!(
            polyhedron_vertices(&bad, &PolyhedronParams::default()),
            Err(PreshapeError::ZeroDirection { index: 2, .. })
        ));
        let params = PolyhedronParams {
            merge_tolerance: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            polyhedron_vertices(&h, &params),
            Err(PreshapeError::InvalidParameter { .. })
        ));
    }
}
