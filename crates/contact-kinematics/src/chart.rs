//! Surface charts `c^o(ξ)`, ξ = (u, v), of an object's surface (thesis Sec. 4.2).
//!
//! A chart maps coordinates ξ to points of the surface in the **object** frame. It must be
//! right-handed with respect to the outward normal: `∂c/∂u × ∂c/∂v` points **out of** the
//! object. The thesis assumes orthogonal charts (`∂c/∂u · ∂c/∂v = 0`); this crate also
//! accepts non-orthogonal ones (ellipsoid, fitted quadric patch) — see [`crate::GaussFrame`].

use nalgebra::Vector2;

use grasp_core::{Point3, Vector3};

use crate::error::ContactKinematicsError;

/// A chart point and its first and second partial derivatives, object frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartDerivatives {
    /// `c^o(ξ)` (m).
    pub point: Point3,
    /// `∂c/∂u`.
    pub c_u: Vector3,
    /// `∂c/∂v`.
    pub c_v: Vector3,
    /// `∂²c/∂u²`.
    pub c_uu: Vector3,
    /// `∂²c/∂u∂v`.
    pub c_uv: Vector3,
    /// `∂²c/∂v²`.
    pub c_vv: Vector3,
}

/// A chart `c^o(ξ)` of an object's surface, in the object frame, with outward
/// `∂c/∂u × ∂c/∂v`.
pub trait SurfaceChart: std::fmt::Debug {
    /// A short name for error messages.
    fn name(&self) -> &'static str;

    /// `c^o(ξ)` with its first and second derivatives. Errors outside the chart's domain or
    /// at a point where the chart is known to be singular (e.g. the sphere's poles).
    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError>;

    /// A starting value of ξ for the foot point of `p` (object frame) on the surface.
    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64>;
}
