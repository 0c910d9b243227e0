//! The sphere chart (longitude, latitude).

use nalgebra::Vector2;

use grasp_core::{Point3, Vector3};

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
        all_finite("xi", xi.iter())?;
        let (su, cu) = xi[0].sin_cos();
        let (sv, cv) = xi[1].sin_cos();
        if cv.abs() < 1e-9 {
            return Err(ContactKinematicsError::ChartSingular {
                chart: "sphere",
                u: xi[0],
                v: xi[1],
                reason: "pole of the longitude-latitude chart (|cos v| < 1e-9)",
            });
        }
        let r = self.radius;
        Ok(ChartDerivatives {
            point: self.centre + Vector3::new(cv * cu, cv * su, sv) * r,
            c_u: Vector3::new(-cv * su, cv * cu, 0.0) * r,
            c_v: Vector3::new(-sv * cu, -sv * su, cv) * r,
            c_uu: Vector3::new(-cv * cu, -cv * su, 0.0) * r,
            c_uv: Vector3::new(sv * su, -sv * cu, 0.0) * r,
            c_vv: Vector3::new(-cv * cu, -cv * su, -sv) * r,
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        let d = p - self.centre;
        Vector2::new(d.y.atan2(d.x), d.z.atan2(d.x.hypot(d.y)))
    }
}
