//! The ellipsoid chart (longitude, latitude of the parametric sphere).

use nalgebra::Vector2;

use grasp_core::{Matrix3, Point3, Rotation3, Vector3};

use super::longitude_latitude::{longitude_latitude, unit_sphere_derivatives};
use crate::chart::{ChartDerivatives, SurfaceChart};
use crate::error::{ContactKinematicsError, all_finite, positive};

/// An ellipsoid with semi-axes (a, b, c) along the columns of `axes` about `centre` (object
/// frame), charted by the parametric longitude u and latitude v (rad):
/// `c(u, v) = centre + axes · [a cos v cos u, b cos v sin u, c sin v]`.
///
/// Right-handed (`c_u × c_v` outward); **not orthogonal** unless a = b
/// (`c_u · c_v = (a² − b²) cos v sin v sin u cos u`), so the Gauss frame is the Gram–Schmidt
/// completion of `c_u/‖c_u‖` (see [`crate::GaussFrame`]). Singular at the poles v = ±π/2;
/// `|cos v| < 1e-9` is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsoidChart {
    /// Centre (object frame, m).
    pub centre: Point3,
    /// Orientation of the principal axes in the object frame.
    pub axes: Rotation3,
    /// Semi-axes (a, b, c) (m, each > 0).
    pub semi_axes: Vector3,
}

impl EllipsoidChart {
    /// An ellipsoid chart; errors on non-finite input or a semi-axis that is not > 0.
    pub fn new(
        centre: Point3,
        axes: Rotation3,
        semi_axes: Vector3,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("ellipsoid centre", centre.iter())?;
        all_finite("ellipsoid axes", axes.matrix().iter())?;
        for s in semi_axes.iter() {
            positive("ellipsoid semi-axis", *s)?;
        }
        Ok(Self {
            centre,
            axes,
            semi_axes,
        })
    }

    /// The chart of a [`grasp_core::Ellipsoid`] (e.g. the preshaped one of Sec. 3.2.3).
    pub fn from_ellipsoid(e: &grasp_core::Ellipsoid) -> Result<Self, ContactKinematicsError> {
        let m: Matrix3 = e.axes;
        Self::new(e.center, Rotation3::from_matrix_unchecked(m), e.semi_axes)
    }
}

impl SurfaceChart for EllipsoidChart {
    fn name(&self) -> &'static str {
        "ellipsoid"
    }

    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError> {
        let [p, c_u, c_v, c_uu, c_uv, c_vv] = unit_sphere_derivatives("ellipsoid", xi)?;
        let s = self.semi_axes;
        let m = |v: Vector3| self.axes * v.component_mul(&s);
        Ok(ChartDerivatives {
            point: self.centre + m(p),
            c_u: m(c_u),
            c_v: m(c_v),
            c_uu: m(c_uu),
            c_uv: m(c_uv),
            c_vv: m(c_vv),
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        longitude_latitude(
            &(self.axes.inverse() * (p - self.centre)).component_div(&self.semi_axes),
        )
    }
}
