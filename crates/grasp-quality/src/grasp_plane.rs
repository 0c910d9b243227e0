//! The grasp plane Π: the least-squares plane of the contact points (thesis Sec. 3.4.2), also
//! the grip plane of the Mirtich–Canny index (App. A.2) for three contacts.

use grasp_core::{Matrix3, Point3, Unit, Vector3};

use crate::error::QualityError;

/// Relative tolerance of the geometric degeneracy tests of this crate's force-field and
/// Mirtich–Canny code: lengths below `GEOMETRY_TOLERANCE × size` (size = the largest distance
/// of a contact from the contacts' centroid) count as zero, areas below
/// `GEOMETRY_TOLERANCE × size²` as zero.
pub const GEOMETRY_TOLERANCE: f64 = 1e-9;

/// Four or more contacts are collinear when the scatter matrix's middle eigenvalue is below
/// this fraction of its largest.
const COLLINEAR_EIGENVALUE_RATIO: f64 = 1e-12;

/// An oriented plane: a point on it and its unit normal, in the frame of the contacts
/// (normally `object` or `world`), metres.
///
/// [`GraspPlane::fit`] returns the least-squares plane of an **ordered** set of contacts
/// (the fingers in their order around the grasp polygon) with a deterministic orientation:
/// the normal `n` is oriented along the polygon's vector area `Σ_i (p_i − c) × (p_{i+1} − c)`
/// (`c` the centroid, `i + 1` wrapping), i.e. the contacts run **counter-clockwise about
/// `n`** (right-hand rule). The orientation is therefore invariant under rigid motions and
/// cyclic relabelling of the contacts, and flips when their order is reversed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspPlane {
    /// A point on the plane: the centroid of the contacts for a fitted plane (m).
    pub point: Point3,
    /// The unit normal, oriented as described on the type.
    pub normal: Unit<Vector3>,
}

impl Default for GraspPlane {
    /// The plane `z = 0` with normal `+z`.
    fn default() -> Self {
        Self {
            point: Point3::origin(),
            normal: Vector3::z_axis(),
        }
    }
}

impl GraspPlane {
    /// The least-squares plane of `points` (ordered around the grasp polygon), oriented so
    /// that they run counter-clockwise about its normal (see the type's doc).
    ///
    /// The plane passes through the centroid `c`; its normal is the eigenvector of the
    /// smallest eigenvalue of the scatter matrix `Σ (p_i − c)(p_i − c)ᵀ`, which minimises
    /// the sum of squared distances `Σ (nᵀ(p_i − c))²`. For three points this is the plane
    /// through them, computed exactly as `(p_2 − p_1) × (p_3 − p_1)`.
    ///
    /// When the vector area projected on the normal vanishes (a self-intersecting order such
    /// as a "bow tie"), the sign is taken from `(p_1 − c) × (p_2 − c)`, and if that vanishes
    /// too, from the first non-zero coordinate of the normal (positive). Only that
    /// degenerate case depends on the labelling or the frame.
    ///
    /// # Errors
    /// [`QualityError::TooFewContacts`] for fewer than 3 points (two points span a pencil
    /// of planes), [`QualityError::NonFinite`] for a non-finite coordinate,
    /// [`QualityError::CoincidentContacts`] for two coincident points (relative to the size
    /// of the grasp, see [`GEOMETRY_TOLERANCE`]) and [`QualityError::Degenerate`] when all
    /// points are collinear (three points: the triangle's doubled area below
    /// `GEOMETRY_TOLERANCE × size²`; more: RMS distance from the best-fit line below about
    /// 1e-6 of their spread) or when the least-squares plane is not unique (the two
    /// smallest eigenvalues of the scatter tie, e.g. the vertices of a regular tetrahedron).
    ///
    /// ```
    /// use grasp_core::{Point3, Vector3};
    /// use grasp_quality::GraspPlane;
    ///
    /// // Counter-clockwise about -z seen from above: the normal points down.
    /// let p = [Point3::new(1.0, 0.0, 2.0), Point3::new(0.0, -1.0, 2.0), Point3::new(-1.0, 0.0, 2.0)];
    /// let plane = GraspPlane::fit(&p).unwrap();
    /// assert!((plane.normal.into_inner() + Vector3::z()).norm() < 1e-15);
    /// assert!((plane.signed_distance(&Point3::new(3.0, 4.0, 1.5)) - 0.5).abs() < 1e-15);
    /// ```
    pub fn fit(points: &[Point3]) -> Result<Self, QualityError> {
        let n = points.len();
        if n < 3 {
            return Err(QualityError::TooFewContacts {
                found: n,
                min: 3,
                why: "a plane needs three non-collinear contacts",
            });
        }
        for (i, p) in points.iter().enumerate() {
            check_point("contact position", i, p)?;
        }
        let centroid =
            Point3::from(points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64);
        let size = size_about(points, &centroid);
        check_coincident(points, size)?;

        // Vector area of the ordered polygon (twice its area times the mean normal).
        let mut area = Vector3::zeros();
        for i in 0..n {
            let a = points[i] - centroid;
            let b = points[(i + 1) % n] - centroid;
            area += a.cross(&b);
        }

        let normal = if n == 3 {
            let c = (points[1] - points[0]).cross(&(points[2] - points[0]));
            if c.norm() <= GEOMETRY_TOLERANCE * size * size {
                return Err(QualityError::Degenerate {
                    reason: ("the contacts are collinear: no grasp plane").into(),
                });
            }
            c.normalize()
        } else {
            let mut scatter = Matrix3::zeros();
            for p in points {
                let d = p - centroid;
                scatter += d * d.transpose();
            }
            smallest_eigenvector(&scatter)?
        };

        let mut s = normal.dot(&area);
        if s.abs() <= GEOMETRY_TOLERANCE * size * size {
            s = normal.dot(&(points[0] - centroid).cross(&(points[1] - centroid)));
        }
        if s.abs() <= GEOMETRY_TOLERANCE * size * size {
            s = normal
                .iter()
                .copied()
                .find(|c| c.abs() > GEOMETRY_TOLERANCE)
                .unwrap_or(1.0);
        }
        let normal = if s < 0.0 { -normal } else { normal };
        Ok(Self {
            point: centroid,
            normal: Unit::new_unchecked(normal),
        })
    }

    /// The signed distance of `p` from the plane along its normal (m).
    pub fn signed_distance(&self, p: &Point3) -> f64 {
        self.normal.dot(&(p - self.point))
    }

    /// The orthogonal projection of `p` on the plane.
    pub fn project(&self, p: &Point3) -> Point3 {
        p - self.normal.into_inner() * self.signed_distance(p)
    }

    /// The component of the vector `v` lying in the plane.
    pub fn project_vector(&self, v: &Vector3) -> Vector3 {
        v - self.normal.into_inner() * self.normal.dot(v)
    }
}

/// The unit eigenvector of the smallest eigenvalue of the symmetric positive semi-definite
/// scatter matrix `a`, in closed form (allocation- and iteration-free): the eigenvalues by
/// the trigonometric method (Smith 1961), the eigenvector as the longest cross product of
/// two rows of `a − λ I`, computed twice — the second time with `λ` refined to the Rayleigh
/// quotient of the first estimate, which removes the trigonometric method's loss of
/// precision when the two largest eigenvalues are close (a regular polygon).
///
/// Errors with [`QualityError::Degenerate`] when, in the plane normal to the eigenvector,
/// the scatter's smaller eigenvalue vanishes (collinear points) or ties with the smallest
/// (no unique least-squares plane, e.g. the vertices of a regular tetrahedron), both
/// relative to the largest eigenvalue.
fn smallest_eigenvector(a: &Matrix3) -> Result<Vector3, QualityError> {
    let [l_min, _, l_max] = symmetric_eigenvalues(a);
    let collinear = || QualityError::Degenerate {
        reason: ("the contacts are collinear: no grasp plane").into(),
    };
    let v = null_vector(a, l_min).ok_or_else(collinear)?;
    let lambda = v.dot(&(a * v));
    let v = null_vector(a, lambda).ok_or_else(collinear)?;
    let lambda = v.dot(&(a * v));
    // The scatter restricted to the plane normal to v: a 2×2 symmetric matrix, whose
    // eigenvalues the closed form gives accurately.
    let e1 = v
        .cross(&if v.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        })
        .normalize();
    let e2 = v.cross(&e1);
    let (p, q, r) = (e1.dot(&(a * e1)), e1.dot(&(a * e2)), e2.dot(&(a * e2)));
    let in_plane_min = 0.5 * (p + r) - (0.25 * (p - r).powi(2) + q * q).sqrt();
    // Collinear ⇔ the in-plane spread vanishes in one direction too. Relative to the largest
    // eigenvalue: RMS distance from the best-fit line below ~1e-6 of the spread.
    if in_plane_min <= COLLINEAR_EIGENVALUE_RATIO * l_max {
        return Err(collinear());
    }
    if in_plane_min - lambda <= COLLINEAR_EIGENVALUE_RATIO * l_max {
        return Err(QualityError::Degenerate {
            reason:
                ("the contacts spread equally out of every plane: no unique least-squares plane")
                    .into(),
        });
    }
    Ok(v)
}

/// The unit vector spanning the (near) null space of `a − λ I`: the longest cross product of
/// two of its rows; `None` if all vanish (rank ≤ 1).
fn null_vector(a: &Matrix3, lambda: f64) -> Option<Vector3> {
    let m = a - Matrix3::identity() * lambda;
    let (r0, r1, r2) = (
        m.row(0).transpose(),
        m.row(1).transpose(),
        m.row(2).transpose(),
    );
    let candidates = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let best = candidates
        .iter()
        .max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))?;
    let len = best.norm();
    (len > f64::MIN_POSITIVE.sqrt() && len.is_finite()).then(|| best / len)
}

/// The eigenvalues `[min, mid, max]` of a symmetric 3×3 matrix (trigonometric closed form).
fn symmetric_eigenvalues(a: &Matrix3) -> [f64; 3] {
    let p1 = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    let q = a.trace() / 3.0;
    let p2 = (a[(0, 0)] - q).powi(2) + (a[(1, 1)] - q).powi(2) + (a[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p <= f64::MIN_POSITIVE {
        return [q; 3];
    }
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let l_max = q + 2.0 * p * phi.cos();
    let l_min = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let l_mid = 3.0 * q - l_max - l_min;
    [l_min, l_mid, l_max]
}

/// The largest distance of a point from `centre` (the grasp's size for the tolerances).
pub(crate) fn size_about(points: &[Point3], centre: &Point3) -> f64 {
    points
        .iter()
        .map(|p| (p - centre).norm())
        .fold(0.0, f64::max)
}

/// Errors if two points coincide within `GEOMETRY_TOLERANCE × size`.
pub(crate) fn check_coincident(points: &[Point3], size: f64) -> Result<(), QualityError> {
    let tol2 = (GEOMETRY_TOLERANCE * size).powi(2);
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            if (points[i] - points[j]).norm_squared() <= tol2 {
                return Err(QualityError::CoincidentContacts {
                    first: i,
                    second: j,
                });
            }
        }
    }
    Ok(())
}

/// Errors on a non-finite coordinate of `p`.
pub(crate) fn check_point(
    what: &'static str,
    index: usize,
    p: &Point3,
) -> Result<(), QualityError> {
    check_vector(what, index, &p.coords)
}

/// Errors on a non-finite component of `v`.
pub(crate) fn check_vector(
    what: &'static str,
    index: usize,
    v: &Vector3,
) -> Result<(), QualityError> {
    match v.iter().find(|c| !c.is_finite()) {
        Some(&value) => Err(QualityError::NonFinite { what, index, value }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_plane_of_a_lifted_square() {
        // Square in z = 0, one corner lifted by h: LS plane by symmetry tilts, residuals ±h/4.
        let h = 0.01;
        let p = [
            Point3::new(1.0, 0.0, h),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(-1.0, 0.0, 0.0),
            Point3::new(0.0, -1.0, 0.0),
        ];
        let plane = GraspPlane::fit(&p).unwrap();
        assert!(plane.normal.z > 0.99, "counter-clockwise about +z");
        let d: Vec<f64> = p.iter().map(|q| plane.signed_distance(q)).collect();
        // Residuals of a best-fit plane sum to zero and are ± equal in magnitude here.
        assert!(d.iter().sum::<f64>().abs() < 1e-15);
        assert!(d[0] > 0.0 && d[2] > 0.0 && d[1] < 0.0 && d[3] < 0.0);
        // Scatter block [[2, h], [h, 3h²/4]] in (x, z): normal ≈ (−h/2, 0, 1), residuals ±h/4.
        for (k, dk) in d.iter().enumerate() {
            let expected = if k % 2 == 0 { h / 4.0 } else { -h / 4.0 };
            assert!((dk - expected).abs() < 1e-3 * h, "{d:?}");
        }
    }

    #[test]
    fn closed_form_eigenvector_matches_nalgebra() {
        // Deterministic pseudo-random point sets, from nearly planar to fully 3-D.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..500 {
            let flat = [1e-6, 1e-3, 0.1, 0.5][case % 4];
            let n = 4 + case % 5;
            let pts: Vec<Point3> = (0..n)
                .map(|_| Point3::new(next(), next(), flat * next()))
                .collect();
            let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
            let mut s = Matrix3::zeros();
            for p in &pts {
                let d = p.coords - c;
                s += d * d.transpose();
            }
            let eig = s.symmetric_eigen();
            let mut idx = [0usize, 1, 2];
            idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
            let ours = symmetric_eigenvalues(&s);
            for k in 0..3 {
                assert!((ours[k] - eig.eigenvalues[idx[k]]).abs() < 1e-12 * ours[2]);
            }
            let gap = (ours[1] - ours[0]) / ours[2];
            let v = smallest_eigenvector(&s).unwrap();
            let reference = eig.eigenvectors.column(idx[0]).normalize();
            assert!(
                1.0 - v.dot(&reference).abs() < 1e-20 / (gap * gap) + 1e-14,
                "case {case}: gap {gap}"
            );
        }
        // Regular polygons (two equal large eigenvalues: the trigonometric method's worst
        // case), slightly warped, in a rotated frame.
        let rot = grasp_core::Rotation3::new(Vector3::new(0.3, -1.2, 0.8));
        for n in 4..=8 {
            let pts: Vec<Point3> = (0..n)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / n as f64;
                    let z = if i % 2 == 0 { 1e-3 } else { -1e-3 } * (n % 2 == 0) as u8 as f64;
                    Point3::from(rot * Vector3::new(0.05 * a.cos(), 0.05 * a.sin(), z))
                })
                .collect();
            let plane = GraspPlane::fit(&pts).unwrap();
            let ez = rot * Vector3::z();
            assert!(1.0 - plane.normal.dot(&ez).abs() < 1e-15, "n = {n}");
        }
        // The vertices of a regular tetrahedron: isotropic scatter, no unique plane.
        let tet = [
            Point3::new(1.0, 1.0, 1.0),
            Point3::new(1.0, -1.0, -1.0),
            Point3::new(-1.0, 1.0, -1.0),
            Point3::new(-1.0, -1.0, 1.0),
        ];
        assert!(matches!(
            GraspPlane::fit(&tet),
            Err(QualityError::Degenerate { .. })
        ));
    }

    #[test]
    fn degenerate_sets_are_rejected() {
        let a = Point3::origin();
        let b = Point3::new(1.0, 0.0, 0.0);
        let c = Point3::new(2.0, 0.0, 0.0);
        assert!(matches!(
            GraspPlane::fit(&[a, b]),
            Err(QualityError::TooFewContacts { found: 2, .. })
        ));
        assert!(matches!(
            GraspPlane::fit(&[a, b, c]),
            Err(QualityError::Degenerate { .. })
        ));
        assert!(matches!(
            GraspPlane::fit(&[a, b, c, Point3::new(3.0, 0.0, 0.0)]),
            Err(QualityError::Degenerate { .. })
        ));
        // Four points 1e-9 (relative) off a line: degenerate; 1e-4 off: a plane.
        for (eps, ok) in [(1e-9, false), (1e-4, true)] {
            let q = [
                a,
                Point3::new(1.0, eps, 0.0),
                Point3::new(2.0, -eps, eps),
                c + Vector3::x(),
            ];
            assert_eq!(GraspPlane::fit(&q).is_ok(), ok, "eps = {eps}");
        }
        assert!(matches!(
            GraspPlane::fit(&[a, b, a]),
            Err(QualityError::CoincidentContacts {
                first: 0,
                second: 2
            })
        ));
        assert!(matches!(
            GraspPlane::fit(&[a, b, Point3::new(0.0, f64::NAN, 0.0)]),
            Err(QualityError::NonFinite { index: 2, .. })
        ));
    }
}
