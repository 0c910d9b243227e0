//! The sphere chart (longitude, latitude).

use nalgebra::Vector2;

use grasp_core::Point3;

use super::longitude_latitude::{longitude_latitude, unit_sphere_derivatives};
use crate::chart::{ChartDerivatives, SurfaceChart};
use crate::error::{ContactKinematicsError, all_finite, positive};

/// A sphere of radius ρ about `centre` (object frame), charted by longitude u and latitude
/// v (rad): `c(u, v) = centre + ρ [cos v cos u, cos v sin u, sin v]`.
///
/// Orthogonal and right-handed: `c_u` points east, `c_v` north, `c_u × c_v` outward. Singular
/// at the poles v = ±π/2 (`c_u = 0`); [`SurfaceChart::derivatives`] rejects
/// `|cos v| < 1e-9`. The Gauss frame is (east, north, up) and eq. (4.4) reads
/// `C(ξ) = [ẑ  −east] = [[0, sin u], [0, −cos u], [1, 0]]`: moving in longitude spins the
/// frame about the sphere's axis, moving in latitude tilts it about −east.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereChart {
    /// Centre (object frame, m).
    pub centre: Point3,
    /// Radius ρ (m, > 0).
    pub radius: f64,
}

impl SphereChart {
    /// A sphere chart; errors on a non-finite centre or a radius that is not finite and > 0.
    pub fn new(centre: Point3, radius: f64) -> Result<Self, ContactKinematicsError> {
        all_finite("sphere centre", centre.iter())?;
        positive("sphere radius", radius)?;
        Ok(Self { centre, radius })
    }
}

impl SurfaceChart for SphereChart {
    fn name(&self) -> &'static str {
        "sphere"
    }

    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError> {
        let [p, c_u, c_v, c_uu, c_uv, c_vv] = unit_sphere_derivatives("sphere", xi)?;
        let r = self.radius;
        Ok(ChartDerivatives {
            point: self.centre + p * r,
            c_u: c_u * r,
            c_v: c_v * r,
            c_uu: c_uu * r,
            c_uv: c_uv * r,
            c_vv: c_vv * r,
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        longitude_latitude(&(p - self.centre))
    }
}
