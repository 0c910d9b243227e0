//! The cylinder chart (azimuth, height) of a cylinder's lateral surface.

use nalgebra::Vector2;

use grasp_core::{Point3, Rotation3, Vector3};

use crate::chart::{ChartDerivatives, SurfaceChart};
use crate::error::{ContactKinematicsError, all_finite, positive};

/// The lateral surface of a circular cylinder of radius ρ whose axis is the third column of
/// `axes` through `centre` (object frame), charted by azimuth u (rad) and height v (m):
/// `c(u, v) = centre + axes · [ρ cos u, ρ sin u, v]`.
///
/// Orthogonal and right-handed (`c_u × c_v = ρ [cos u, sin u, 0]` outward); never singular
/// on the lateral surface. `C(ξ) = [axis  0]`: moving in azimuth spins the frame about the
/// axis, moving along the axis does not rotate it. If `half_height` is set, `|v|` beyond it
/// (the caps, which this chart does not cover) is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderChart {
    /// A point of the axis, v = 0 (object frame, m).
    pub centre: Point3,
    /// Orientation: the third column is the cylinder's axis.
    pub axes: Rotation3,
    /// Radius ρ (m, > 0).
    pub radius: f64,
    /// Optional half length of the lateral surface (m).
    pub half_height: Option<f64>,
}

impl CylinderChart {
    /// A cylinder chart; errors on non-finite input or a radius / half height not > 0.
    pub fn new(
        centre: Point3,
        axes: Rotation3,
        radius: f64,
        half_height: Option<f64>,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("cylinder centre", centre.iter())?;
        all_finite("cylinder axes", axes.matrix().iter())?;
        positive("cylinder radius", radius)?;
        if let Some(h) = half_height {
            positive("cylinder half height", h)?;
        }
        Ok(Self {
            centre,
            axes,
            radius,
            half_height,
        })
    }
}

impl SurfaceChart for CylinderChart {
    fn name(&self) -> &'static str {
        "cylinder"
    }

    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError> {
        all_finite("xi", xi.iter())?;
        if let Some(h) = self.half_height {
            if xi[1].abs() > h {
                return Err(ContactKinematicsError::ChartSingular {
                    chart: "cylinder",
                    u: xi[0],
                    v: xi[1],
                    reason: "beyond the lateral surface (|v| > half_height)",
                });
            }
        }
        let (su, cu) = xi[0].sin_cos();
        let r = self.radius;
        let a = &self.axes;
        Ok(ChartDerivatives {
            point: self.centre + a * Vector3::new(r * cu, r * su, xi[1]),
            c_u: a * Vector3::new(-r * su, r * cu, 0.0),
            c_v: a * Vector3::z(),
            c_uu: a * Vector3::new(-r * cu, -r * su, 0.0),
            c_uv: Vector3::zeros(),
            c_vv: Vector3::zeros(),
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        let d = self.axes.inverse() * (p - self.centre);
        Vector2::new(d.y.atan2(d.x), d.z)
    }
}
