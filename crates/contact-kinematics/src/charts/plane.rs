//! The plane chart and the faces of a box.

use nalgebra::Vector2;

use grasp_core::{Point3, Vector3};

use crate::chart::{ChartDerivatives, SurfaceChart};
use crate::error::{ContactKinematicsError, all_finite, positive};

/// A plane (or a rectangular face) `c(u, v) = origin + u e₁ + v e₂` (u, v in m, object frame)
/// with orthonormal in-plane axes e₁, e₂ and outward normal `e₁ × e₂`.
///
/// Orthogonal and right-handed; never singular; `C(ξ) = 0` (eq. (4.4): a plane does not
/// rotate the contact frame). If `half_extents` is set, `|u| > h₁` or `|v| > h₂` (off the
/// face) is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneChart {
    /// The point ξ = 0 (object frame, m).
    pub origin: Point3,
    /// Unit axis of u.
    pub e1: Vector3,
    /// Unit axis of v (⟂ e₁).
    pub e2: Vector3,
    /// Optional half extents (h₁, h₂) of a rectangular face (m).
    pub half_extents: Option<Vector2<f64>>,
}

/// A face of a box centred at the object origin with axes along the object axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxFace {
    /// The face x = +h_x (outward +x).
    PlusX,
    /// The face x = −h_x.
    MinusX,
    /// The face y = +h_y.
    PlusY,
    /// The face y = −h_y.
    MinusY,
    /// The face z = +h_z.
    PlusZ,
    /// The face z = −h_z.
    MinusZ,
}

impl PlaneChart {
    /// A plane through `origin` with axes `e1` and the component of `e2` orthogonal to it
    /// (both normalised); the outward normal is `e1 × e2`. Errors on non-finite input or
    /// (nearly) parallel axes.
    pub fn new(
        origin: Point3,
        e1: Vector3,
        e2: Vector3,
        half_extents: Option<Vector2<f64>>,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("plane origin", origin.iter())?;
        all_finite("plane axis", e1.iter().chain(e2.iter()))?;
        let n1 = e1.norm();
        if n1 < 1e-12 {
            return Err(ContactKinematicsError::Degenerate {
                what: "plane axis e1 has zero length",
            });
        }
        let e1 = e1 / n1;
        let e2 = e2 - e1 * e1.dot(&e2);
        let n2 = e2.norm();
        if n2 < 1e-12 {
            return Err(ContactKinematicsError::Degenerate {
                what: "plane axes are parallel",
            });
        }
        if let Some(h) = half_extents {
            positive("face half extent", h[0])?;
            positive("face half extent", h[1])?;
        }
        Ok(Self {
            origin,
            e1,
            e2: e2 / n2,
            half_extents,
        })
    }

    /// A face of the box `[−h, h]` (half extents `h`, object frame, centred at the origin),
    /// bounded to the face. The face's (e₁, e₂) are the two other object axes in cyclic
    /// order for a + face (e.g. +x: (y, z)) and reversed for a − face, so e₁ × e₂ is outward.
    pub fn box_face(half_extents: &Vector3, face: BoxFace) -> Result<Self, ContactKinematicsError> {
        for h in half_extents.iter() {
            positive("box half extent", *h)?;
        }
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let h = half_extents;
        let (normal_axis, e1, e2, d, h1, h2) = match face {
            BoxFace::PlusX => (x, y, z, h.x, h.y, h.z),
            BoxFace::MinusX => (-x, z, y, h.x, h.z, h.y),
            BoxFace::PlusY => (y, z, x, h.y, h.z, h.x),
            BoxFace::MinusY => (-y, x, z, h.y, h.x, h.z),
            BoxFace::PlusZ => (z, x, y, h.z, h.x, h.y),
            BoxFace::MinusZ => (-z, y, x, h.z, h.y, h.x),
        };
        Self::new(
            Point3::from(normal_axis * d),
            e1,
            e2,
            Some(Vector2::new(h1, h2)),
        )
    }

    /// The outward unit normal `e₁ × e₂`.
    pub fn normal(&self) -> Vector3 {
        self.e1.cross(&self.e2)
    }
}

impl SurfaceChart for PlaneChart {
    fn name(&self) -> &'static str {
        "plane"
    }

    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError> {
        all_finite("xi", xi.iter())?;
        if let Some(h) = self.half_extents {
            if xi[0].abs() > h[0] || xi[1].abs() > h[1] {
                return Err(ContactKinematicsError::ChartSingular {
                    chart: "plane",
                    u: xi[0],
                    v: xi[1],
                    reason: "off the face (|u| > h1 or |v| > h2)",
                });
            }
        }
        Ok(ChartDerivatives {
            point: self.origin + self.e1 * xi[0] + self.e2 * xi[1],
            c_u: self.e1,
            c_v: self.e2,
            c_uu: Vector3::zeros(),
            c_uv: Vector3::zeros(),
            c_vv: Vector3::zeros(),
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        let d = p - self.origin;
        Vector2::new(d.dot(&self.e1), d.dot(&self.e2))
    }
}
