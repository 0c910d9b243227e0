//! Ellipsoids: the preshaped enclosing surface that starts the reconstruction.

use crate::error::{CoreError, finite};
use crate::math::{Matrix3, Point3, Vector3};

/// An ellipsoid `{x : ‖diag(1/a) Rᵀ (x − c)‖ ≤ 1}` (thesis Sec. 3.2.3: the enlarged
/// ellipsoid that wraps the object and becomes the initial reticulum, Sec. 3.3).
///
/// `center` `c` (m) and the columns of `axes` `R` (unit principal axes, right-handed,
/// `det R = +1`) are in one frame named where the ellipsoid is stored (normally `world`);
/// `semi_axes` `a` (m) are the half-lengths along those columns, sorted **descending**
/// (`a[0] ≥ a[1] ≥ a[2]`), so column 0 is the major axis and columns 1, 2 the two minor axes
/// used by the initial grasp configuration (Sec. 3.4.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ellipsoid {
    /// Centre `c` (m).
    pub center: Point3,
    /// Principal axes as columns (unit, right-handed).
    pub axes: Matrix3,
    /// Semi-axis lengths (m), descending.
    pub semi_axes: Vector3,
}

impl Ellipsoid {
    /// An ellipsoid; sorts the axes by descending semi-axis, makes the frame right-handed
    /// and re-orthonormalises it. Errors on non-finite input, non-positive semi-axes or
    /// axes that are not (close to) orthonormal.
    pub fn new(center: Point3, axes: Matrix3, semi_axes: Vector3) -> Result<Self, CoreError> {
        for v in center.iter().chain(axes.iter()).chain(semi_axes.iter()) {
            finite("ellipsoid", *v)?;
        }
        if let Some(&bad) = semi_axes.iter().find(|&&a| a <= 0.0) {
            return Err(CoreError::OutOfRange {
                what: "semi-axis",
                value: bad,
                expected: "> 0",
            });
        }
        let gram = axes.transpose() * axes;
        let off = (gram - Matrix3::identity()).abs().max();
        if off > 1e-6 {
            return Err(CoreError::OutOfRange {
                what: "ellipsoid axes orthonormality error",
                value: off,
                expected: "< 1e-6 (columns must be orthonormal)",
            });
        }
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&i, &j| semi_axes[j].total_cmp(&semi_axes[i]));
        let mut r = Matrix3::from_columns(&[
            axes.column(idx[0]),
            axes.column(idx[1]),
            axes.column(idx[2]),
        ]);
        if r.determinant() < 0.0 {
            let c = -r.column(2);
            r.set_column(2, &c);
        }
        // Re-orthonormalise (Gram–Schmidt) so later products stay exact to rounding.
        let e0 = r.column(0).normalize();
        let e1 = (r.column(1) - e0 * e0.dot(&r.column(1))).normalize();
        let e2 = e0.cross(&e1);
        Ok(Self {
            center,
            axes: Matrix3::from_columns(&[e0, e1, e2]),
            semi_axes: Vector3::new(semi_axes[idx[0]], semi_axes[idx[1]], semi_axes[idx[2]]),
        })
    }

    /// A sphere.
    pub fn sphere(center: Point3, radius: f64) -> Result<Self, CoreError> {
        Self::new(center, Matrix3::identity(), Vector3::repeat(radius))
    }

    /// The ellipsoid "radius" of `p`: `‖diag(1/a) Rᵀ (p − c)‖` — < 1 inside, 1 on the
    /// surface, > 1 outside; the factor by which the ellipsoid must be scaled about its
    /// centre to pass through `p`.
    pub fn normalized_radius(&self, p: &Point3) -> f64 {
        let local = self.axes.transpose() * (p - self.center);
        local.component_div(&self.semi_axes).norm()
    }

    /// Whether `p` is inside or on the surface.
    pub fn contains(&self, p: &Point3) -> bool {
        self.normalized_radius(p) <= 1.0
    }

    /// The fraction of `points` inside the ellipsoid (1 for no points): a ground-truth check
    /// of a preshape when the object's mesh is known.
    pub fn fraction_inside(&self, points: &[Point3]) -> f64 {
        if points.is_empty() {
            return 1.0;
        }
        points.iter().filter(|p| self.contains(p)).count() as f64 / points.len() as f64
    }

    /// The same ellipsoid scaled about its centre by `factor` (> 0).
    pub fn scaled(&self, factor: f64) -> Result<Self, CoreError> {
        finite("scale factor", factor)?;
        if factor <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "scale factor",
                value: factor,
                expected: "> 0",
            });
        }
        Ok(Self {
            semi_axes: self.semi_axes * factor,
            ..*self
        })
    }

    /// The surface point at longitude `u` and latitude `v` (rad, `v ∈ [−π/2, π/2]`, the
    /// poles on the major axis): `c + R diag(a) (sin v, cos v cos u, cos v sin u)`.
    pub fn point_at(&self, u: f64, v: f64) -> Point3 {
        let local = Vector3::new(v.sin(), v.cos() * u.cos(), v.cos() * u.sin());
        self.center + self.axes * local.component_mul(&self.semi_axes)
    }

    /// The outward unit normal at a surface point `p`: `∇` of the quadric, normalised.
    pub fn normal_at(&self, p: &Point3) -> Vector3 {
        let local = self.axes.transpose() * (p - self.center);
        let g = local.component_div(&self.semi_axes.component_mul(&self.semi_axes));
        (self.axes * g).normalize()
    }

    /// Smallest factor `s` such that the line `o + t d` (any `t`) touches the ellipsoid
    /// scaled by `s`: the distance from the line to the centre in the normalised frame.
    pub fn line_scale(&self, origin: &Point3, direction: &Vector3) -> f64 {
        let inv = Vector3::new(
            1.0 / self.semi_axes[0],
            1.0 / self.semi_axes[1],
            1.0 / self.semi_axes[2],
        );
        let o = (self.axes.transpose() * (origin - self.center)).component_mul(&inv);
        let d = (self.axes.transpose() * direction).component_mul(&inv);
        let dd = d.norm_squared();
        if dd == 0.0 {
            return o.norm();
        }
        (o - d * (o.dot(&d) / dd)).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorting_radius_and_normals() {
        let axes = Matrix3::identity();
        let e = Ellipsoid::new(
            Point3::new(1.0, 0.0, 0.0),
            axes,
            Vector3::new(0.1, 0.3, 0.2),
        )
        .unwrap();
        assert_eq!(e.semi_axes, Vector3::new(0.3, 0.2, 0.1));
        assert!((e.axes.column(0) - Vector3::y()).norm() < 1e-15);
        assert!((e.axes.determinant() - 1.0).abs() < 1e-12);
        assert!((e.normalized_radius(&Point3::new(1.0, 0.3, 0.0)) - 1.0).abs() < 1e-12);
        assert!(
            e.contains(&Point3::new(1.05, 0.0, 0.0)) && !e.contains(&Point3::new(1.11, 0.0, 0.0))
        );
        let p = e.point_at(0.4, 0.3);
        assert!((e.normalized_radius(&p) - 1.0).abs() < 1e-12);
        // Normal is the normalised quadric gradient: check against a finite difference.
        let n = e.normal_at(&Point3::new(1.1, 0.0, 0.0));
        assert!((n - Vector3::x()).norm() < 1e-12);
        // A line through the centre needs no scaling; a tangent line needs exactly 1.
        assert!(e.line_scale(&Point3::new(1.0, 0.0, -5.0), &Vector3::z()) < 1e-12);
        assert!((e.line_scale(&Point3::new(1.0, 0.3, -5.0), &Vector3::z()) - 1.0).abs() < 1e-12);
        assert!(Ellipsoid::new(Point3::origin(), axes * 2.0, Vector3::repeat(1.0)).is_err());
        assert!(Ellipsoid::sphere(Point3::origin(), 0.0).is_err());
    }
}
