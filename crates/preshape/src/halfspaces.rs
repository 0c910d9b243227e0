//! The bounding planes of the views' box cones stacked as `A x ≤ d` (thesis eq. (3.1)).

use grasp_core::{Point3, Vector3};

use crate::error::{PreshapeError, check_finite};
use crate::view_cone::ViewCone;

/// Relative tolerance for the convexity check of a view's cone (sin of the angle by which a
/// corner ray may lie outside a bounding plane).
const CONE_TOLERANCE: f64 = 1e-9;

/// The halfspace system `A x ≤ d` of eq. (3.1) in `world`: row `i` is `normals[i]·x ≤
/// offsets[i]`; normals are unit and point **out of** the polyhedron (out of the view's box
/// cone); offsets in m. [`bounding_planes`] emits 4 rows per view, view by view.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HalfspaceSystem {
    /// Unit outward normals `a_i` (rows of `A`).
    pub normals: Vec<Vector3>,
    /// Offsets `d_i` (m).
    pub offsets: Vec<f64>,
}

impl HalfspaceSystem {
    /// Number of rows (halfspaces).
    pub fn len(&self) -> usize {
        self.normals.len()
    }

    /// Whether the system has no rows.
    pub fn is_empty(&self) -> bool {
        self.normals.is_empty()
    }

    /// `max_i (a_i·x − d_i)` (m): ≤ 0 iff `x` satisfies every halfspace.
    pub fn max_violation(&self, x: &Point3) -> f64 {
        self.normals
            .iter()
            .zip(&self.offsets)
            .map(|(a, d)| a.dot(&x.coords) - d)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The system with unit normals, after checking lengths, finiteness and zero normals.
    pub(crate) fn normalized(&self) -> Result<Self, PreshapeError> {
        if self.normals.len() != self.offsets.len() {
            return Err(PreshapeError::LengthMismatch {
                what: "halfspace normals vs offsets",
                left: self.normals.len(),
                right: self.offsets.len(),
            });
        }
        if self.normals.is_empty() {
            return Err(PreshapeError::EmptyInput { what: "halfspaces" });
        }
        let mut out = Self {
            normals: Vec::with_capacity(self.len()),
            offsets: Vec::with_capacity(self.len()),
        };
        for (i, (a, d)) in self.normals.iter().zip(&self.offsets).enumerate() {
            check_finite("halfspace", i, a.iter().chain(std::iter::once(d)))?;
            let n = a.norm();
            if n == 0.0 {
                return Err(PreshapeError::ZeroDirection {
                    what: "halfspace normal",
                    index: i,
                });
            }
            out.normals.push(a / n);
            out.offsets.push(d / n);
        }
        Ok(out)
    }
}

/// The bounding planes of every view (thesis Sec. 3.2.3, eq. (3.1)), in `world`.
///
/// For view `v` and corner pair `(k, k+1 mod 4)` the plane through the camera centre `c`
/// spanned by the two corner rays `r_k`, `r_{k+1}` has normal `a = ±(r_k × r_{k+1})/‖·‖`,
/// signed so that the cone's central ray (mean of the unit corner rays) lies inside
/// (`a·m < 0`), and offset `d = a·c`. Rows come view by view, 4 per view. Both corner
/// orders (clockwise, counter-clockwise) give the same system.
///
/// Errors: no views; NaN / infinite / zero-length input; adjacent corner rays parallel, or
/// corner rays not in order around a convex box (a corner outside another pair's plane).
pub fn bounding_planes(views: &[ViewCone]) -> Result<HalfspaceSystem, PreshapeError> {
    if views.is_empty() {
        return Err(PreshapeError::EmptyInput { what: "views" });
    }
    let mut h = HalfspaceSystem {
        normals: Vec::with_capacity(4 * views.len()),
        offsets: Vec::with_capacity(4 * views.len()),
    };
    for (v, view) in views.iter().enumerate() {
        view.validate(v)?;
        let rays = view.corner_rays.map(|r| r.normalize());
        let m = view.central_ray();
        for k in 0..4 {
            let cross = rays[k].cross(&rays[(k + 1) % 4]);
            let len = cross.norm();
            if len < CONE_TOLERANCE {
                return Err(PreshapeError::DegenerateView {
                    view: v,
                    reason: "two adjacent corner rays are parallel",
                });
            }
            let mut a = cross / len;
            if a.dot(&m) > 0.0 {
                a = -a;
            }
            // The two other corners must lie inside this plane (box order, convex cone).
            for (j, r) in rays.iter().enumerate() {
                if j != k && j != (k + 1) % 4 && a.dot(r) > CONE_TOLERANCE {
                    return Err(PreshapeError::DegenerateView {
                        view: v,
                        reason: "corner rays are not in order around the box (the cone is not convex)",
                    });
                }
            }
            if a.dot(&m) > -CONE_TOLERANCE {
                return Err(PreshapeError::DegenerateView {
                    view: v,
                    reason: "the central ray lies on a bounding plane (flat cone)",
                });
            }
            h.offsets.push(a.dot(&view.camera_center.coords));
            h.normals.push(a);
        }
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_view_planes_point_out_and_order_is_free() {
        let c = Point3::new(1.0, 2.0, 3.0);
        let rays = [
            Vector3::new(-1.0, -1.0, 1.0),
            Vector3::new(1.0, -1.0, 1.0),
            Vector3::new(1.0, 1.0, 1.0),
            Vector3::new(-1.0, 1.0, 1.0),
        ];
        let view = ViewCone {
            camera_center: c,
            corner_rays: rays,
        };
        let h = bounding_planes(&[view]).unwrap();
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let expect = [
            Vector3::new(0.0, -s, -s),
            Vector3::new(s, 0.0, -s),
            Vector3::new(0.0, s, -s),
            Vector3::new(-s, 0.0, -s),
        ];
        for (n, e) in h.normals.iter().zip(expect) {
            assert!((n - e).norm() < 1e-15, "{n} vs {e}");
        }
        for (n, d) in h.normals.iter().zip(&h.offsets) {
            assert!((d - n.dot(&c.coords)).abs() < 1e-15);
        }
        // A point on the central ray is inside, one beside the cone outside.
        assert!(h.max_violation(&(c + Vector3::z())) < 0.0);
        assert!(h.max_violation(&(c + Vector3::new(2.0, 0.0, 1.0))) > 0.0);
        let mut rev = view;
        rev.corner_rays.reverse();
        let h2 = bounding_planes(&[rev]).unwrap();
        for n in &h.normals {
            assert!(h2.normals.iter().any(|m| (m - n).norm() < 1e-15));
        }
        assert!(matches!(
            bounding_planes(&[]),
            Err(PreshapeError::EmptyInput { .. })
        ));
        let mut flat = view;
        flat.corner_rays[1] = flat.corner_rays[0] * 2.0;
        assert!(matches!(
            bounding_planes(&[flat]),
            Err(PreshapeError::DegenerateView { .. })
        ));
    }
}
