//! The longitude–latitude chart of the unit sphere, which the sphere and ellipsoid charts
//! scale: `s(u, v) = (cos v cos u, cos v sin u, sin v)` and its derivatives, singular at the
//! poles.

use grasp_core::Vector3;
use nalgebra::Vector2;

use crate::error::{ContactKinematicsError, all_finite};

/// The unit sphere's point and derivatives at `xi = (u, v)`:
/// `[s, s_u, s_v, s_uu, s_uv, s_vv]`. Errors on a non-finite `xi` and at the poles
/// (`|cos v| < 1e-9`), naming `chart`.
pub(crate) fn unit_sphere_derivatives(
    chart: &'static str,
    xi: &Vector2<f64>,
) -> Result<[Vector3; 6], ContactKinematicsError> {
    all_finite("xi", xi.iter())?;
    let (su, cu) = xi[0].sin_cos();
    let (sv, cv) = xi[1].sin_cos();
    if cv.abs() < 1e-9 {
        return Err(ContactKinematicsError::ChartSingular {
            chart,
            u: xi[0],
            v: xi[1],
            reason: "pole of the longitude-latitude chart (|cos v| < 1e-9)",
        });
    }
    Ok([
        Vector3::new(cv * cu, cv * su, sv),
        Vector3::new(-cv * su, cv * cu, 0.0),
        Vector3::new(-sv * cu, -sv * su, cv),
        Vector3::new(-cv * cu, -cv * su, 0.0),
        Vector3::new(sv * su, -sv * cu, 0.0),
        Vector3::new(-cv * cu, -cv * su, -sv),
    ])
}

/// The chart parameters `(u, v)` of the direction `d` (longitude, latitude).
pub(crate) fn longitude_latitude(d: &Vector3) -> Vector2<f64> {
    Vector2::new(d.y.atan2(d.x), d.z.atan2(d.x.hypot(d.y)))
}
