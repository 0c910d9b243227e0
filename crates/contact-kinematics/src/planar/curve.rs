//! Planar charts: 2-D curves c^o(ξ) bounding a planar object, and their contact frames.
//!
//! The planar specialisation of eqs. (4.2)–(4.5) lives in the object's x–y plane; the third
//! axis z is the plane's normal. A planar contact frame Σ_c has its y axis along the
//! **outward** normal n of the curve and its x axis `t_c = n × z = [n_y, −n_x]`, so that
//! (t_c, n, z) is right-handed; its orientation in the object frame is the angle α(ξ) of t_c.
//! The chart's own tangent `dc/dξ` is parallel to ±t_c: a chart may run either way along
//! the boundary, [`PlanarCurve::outward_normal_sign`] says on which side the object is.

use nalgebra::{Point2, Vector2};

use crate::error::{ContactKinematicsError, finite, positive};

/// A curve point and its first two derivatives, in the object frame (m, m, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveDerivatives {
    /// `c^o(ξ)` (m).
    pub point: Point2<f64>,
    /// `dc^o/dξ`.
    pub tangent: Vector2<f64>,
    /// `d²c^o/dξ²`.
    pub second: Vector2<f64>,
}

/// A planar chart `c^o(ξ)` of (part of) an object's boundary, in the object frame.
pub trait PlanarCurve: std::fmt::Debug {
    /// A short name for error messages.
    fn name(&self) -> &'static str;

    /// `c^o(ξ)`, `dc^o/dξ`, `d²c^o/dξ²` at `xi`; errors outside the chart's domain.
    fn derivatives(&self, xi: f64) -> Result<CurveDerivatives, ContactKinematicsError>;

    /// `+1` if the outward normal is `dc/dξ` turned by +90° (the object lies to the right of
    /// the direction of travel), `−1` if it is turned by −90°.
    fn outward_normal_sign(&self) -> f64;

    /// A starting value of ξ for the foot point of `p` (object frame) on the curve.
    fn foot_point_guess(&self, p: &Point2<f64>) -> f64;
}

/// A straight side `c^o(ξ) = p₀ + ξ t` (ξ in metres along the unit direction t) with a given
/// outward unit normal n ⟂ t — e.g. the top (n = +y) or bottom (n = −y) side of a bar.
/// Never singular; `C(ξ) = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarLine {
    /// A point of the line, ξ = 0 (object frame, m).
    pub origin: Point2<f64>,
    /// Unit direction t of increasing ξ.
    pub direction: Vector2<f64>,
    /// Unit outward normal n (⟂ t).
    pub normal: Vector2<f64>,
}

impl PlanarLine {
    /// A line through `origin` along `direction` whose object side is opposite `outward`.
    /// `direction` is normalised; `outward` only picks the side (its component along
    /// `direction` is ignored). Errors on non-finite input, a zero direction, or an `outward`
    /// parallel to the line.
    pub fn new(
        origin: Point2<f64>,
        direction: Vector2<f64>,
        outward: Vector2<f64>,
    ) -> Result<Self, ContactKinematicsError> {
        for v in origin.iter().chain(direction.iter()).chain(outward.iter()) {
            finite("planar line coordinate", *v)?;
        }
        let len = direction.norm();
        if len < 1e-12 {
            return Err(ContactKinematicsError::Degenerate {
                what: "planar line direction has zero length",
            });
        }
        let t = direction / len;
        let left = Vector2::new(-t.y, t.x);
        let side = left.dot(&outward);
        if side.abs() < 1e-12 * outward.norm().max(1e-300) || outward.norm() < 1e-12 {
            return Err(ContactKinematicsError::Degenerate {
                what: "planar line outward vector is parallel to the line",
            });
        }
        Ok(Self {
            origin,
            direction: t,
            normal: left * side.signum(),
        })
    }
}

impl PlanarCurve for PlanarLine {
    fn name(&self) -> &'static str {
        "planar line"
    }

    fn derivatives(&self, xi: f64) -> Result<CurveDerivatives, ContactKinematicsError> {
        finite("xi", xi)?;
        Ok(CurveDerivatives {
            point: self.origin + self.direction * xi,
            tangent: self.direction,
            second: Vector2::zeros(),
        })
    }

    fn outward_normal_sign(&self) -> f64 {
        let left = Vector2::new(-self.direction.y, self.direction.x);
        left.dot(&self.normal).signum()
    }

    fn foot_point_guess(&self, p: &Point2<f64>) -> f64 {
        (p - self.origin).dot(&self.direction)
    }
}

/// A circle `c^o(ξ) = centre + r [cos ξ, sin ξ]` (ξ in rad, counter-clockwise), object
/// inside. Never singular; `C(ξ) = α'(ξ) = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarCircle {
    /// Centre (object frame, m).
    pub centre: Point2<f64>,
    /// Radius (m, > 0).
    pub radius: f64,
}

impl PlanarCircle {
    /// A circle; errors on a non-finite centre or a radius that is not finite and > 0.
    pub fn new(centre: Point2<f64>, radius: f64) -> Result<Self, ContactKinematicsError> {
        finite("circle centre x", centre.x)?;
        finite("circle centre y", centre.y)?;
        positive("circle radius", radius)?;
        Ok(Self { centre, radius })
    }
}

impl PlanarCurve for PlanarCircle {
    fn name(&self) -> &'static str {
        "planar circle"
    }

    fn derivatives(&self, xi: f64) -> Result<CurveDerivatives, ContactKinematicsError> {
        finite("xi", xi)?;
        let (s, c) = xi.sin_cos();
        let r = self.radius;
        Ok(CurveDerivatives {
            point: self.centre + Vector2::new(c, s) * r,
            tangent: Vector2::new(-s, c) * r,
            second: Vector2::new(-c, -s) * r,
        })
    }

    fn outward_normal_sign(&self) -> f64 {
        -1.0
    }

    fn foot_point_guess(&self, p: &Point2<f64>) -> f64 {
        let d = p - self.centre;
        d.y.atan2(d.x)
    }
}

/// The planar contact frame Σ_c at ξ on a [`PlanarCurve`], in the object frame: the planar
/// Gauss frame (x = t_c, y = outward n) and the planar `C(ξ)` of eq. (4.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarContactFrame {
    /// Chart coordinate ξ.
    pub xi: f64,
    /// Contact point `c^o(ξ)` (object frame, m).
    pub point: Point2<f64>,
    /// `dc^o/dξ` (object frame).
    pub tangent: Vector2<f64>,
    /// Outward unit normal n (object frame): the contact frame's y axis.
    pub normal: Vector2<f64>,
    /// Angle α(ξ) of the contact frame's x axis `t_c = [n_y, −n_x]` in the object frame (rad).
    pub angle: f64,
    /// `C(ξ) = dα/dξ` (rad per unit ξ): the signed curvature times `‖dc/dξ‖`; 0 for a line.
    pub curvature: f64,
}

impl PlanarContactFrame {
    /// The contact frame of `curve` at `xi`. Errors where the chart is undefined or
    /// `‖dc/dξ‖` vanishes.
    pub fn new(curve: &dyn PlanarCurve, xi: f64) -> Result<Self, ContactKinematicsError> {
        let d = curve.derivatives(xi)?;
        let len2 = d.tangent.norm_squared();
        if len2.is_nan() || len2 < 1e-24 {
            return Err(ContactKinematicsError::ChartSingular {
                chart: curve.name(),
                u: xi,
                v: 0.0,
                reason: "dc/dxi vanishes",
            });
        }
        let t = d.tangent / len2.sqrt();
        let s = curve.outward_normal_sign();
        let normal = Vector2::new(-t.y, t.x) * s;
        let tc = Vector2::new(normal.y, -normal.x);
        let curvature = (d.tangent.x * d.second.y - d.tangent.y * d.second.x) / len2;
        Ok(Self {
            xi,
            point: d.point,
            tangent: d.tangent,
            normal,
            angle: tc.y.atan2(tc.x),
            curvature,
        })
    }
}
