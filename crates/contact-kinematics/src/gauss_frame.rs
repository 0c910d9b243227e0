//! The Gauss frame `R_c^o(ξ)` of a chart and the matrix `C(ξ)` of eq. (4.4).
//!
//! For an orthogonal chart the thesis' Gauss frame is
//! `R_c^o = [c_u/‖c_u‖, c_v/‖c_v‖, (c_u × c_v)/‖c_u × c_v‖]`. This crate builds it as
//! `x = c_u/‖c_u‖, z = n = (c_u × c_v)/‖c_u × c_v‖, y = z × x`, which is the same frame for an
//! orthogonal chart and the Gram–Schmidt completion (still orthonormal, right-handed and
//! smooth in ξ) for a non-orthogonal one.
//!
//! `C(ξ)` (3 × 2) gives the angular velocity of the contact frame relative to the object,
//! in the object frame: `ω_{o,c}^o = C(ξ) ξ̇` (eq. (4.4)). Column k is the angular velocity
//! `½ Σ_j e_j × ∂e_j/∂ξ_k` of the frame axes e_j, from the chart's second derivatives. It is
//! zero for a plane.

use nalgebra::{Matrix3x2, Vector2};

use grasp_core::{Matrix3, Point3, Vector3};

use crate::chart::SurfaceChart;
use crate::error::{ContactKinematicsError, all_finite};

/// Relative threshold below which `‖c_u‖` or `‖c_u × c_v‖` counts as vanishing.
const SINGULAR_EPS: f64 = 1e-12;

/// The contact frame Σ_c on the object at chart coordinates ξ, in the **object** frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussFrame {
    /// Chart coordinates ξ = (u, v).
    pub xi: Vector2<f64>,
    /// Contact point `c^o(ξ)` (object frame, m).
    pub point: Point3,
    /// `∂c^o/∂ξ = [c_u c_v]` (3 × 2, object frame).
    pub dc: Matrix3x2<f64>,
    /// `R_c^o = [x y n]` (object frame): x along c_u, n the outward unit normal.
    pub rotation: Matrix3,
    /// `C(ξ)` of eq. (4.4): `ω_{o,c}^o = C(ξ) ξ̇` (3 × 2, object frame).
    pub curvature: Matrix3x2<f64>,
}

impl GaussFrame {
    /// The Gauss frame of `chart` at `xi`. Errors on non-finite ξ, where the chart is
    /// undefined, or where `c_u` or `c_u × c_v` vanishes (a singular point of the chart).
    pub fn new(
        chart: &dyn SurfaceChart,
        xi: &Vector2<f64>,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("xi", xi.iter())?;
        let d = chart.derivatives(xi)?;
        let singular = |reason| ContactKinematicsError::ChartSingular {
            chart: chart.name(),
            u: xi[0],
            v: xi[1],
            reason,
        };
        let lu = d.c_u.norm();
        let w = d.c_u.cross(&d.c_v);
        let lw = w.norm();
        let scale = lu * d.c_v.norm();
        if lu.is_nan() || lw.is_nan() || lu < SINGULAR_EPS || lw <= SINGULAR_EPS * scale {
            return Err(singular("dc/du x dc/dv vanishes"));
        }
        let x = d.c_u / lu;
        let n = w / lw;
        let y = n.cross(&x);
        // Derivatives of the axes with respect to u (k = 0) and v (k = 1).
        let dcu = [d.c_uu, d.c_uv];
        let dcv = [d.c_uv, d.c_vv];
        let mut curvature = Matrix3x2::zeros();
        for k in 0..2 {
            let dx = (dcu[k] - x * x.dot(&dcu[k])) / lu;
            let dw = dcu[k].cross(&d.c_v) + d.c_u.cross(&dcv[k]);
            let dn = (dw - n * n.dot(&dw)) / lw;
            let dy = dn.cross(&x) + n.cross(&dx);
            let omega: Vector3 = 0.5 * (x.cross(&dx) + y.cross(&dy) + n.cross(&dn));
            curvature.set_column(k, &omega);
        }
        let mut dc = Matrix3x2::zeros();
        dc.set_column(0, &d.c_u);
        dc.set_column(1, &d.c_v);
        Ok(Self {
            xi: *xi,
            point: d.point,
            dc,
            rotation: Matrix3::from_columns(&[x, y, n]),
            curvature,
        })
    }

    /// The outward unit normal n (object frame): the frame's z axis.
    pub fn normal(&self) -> Vector3 {
        self.rotation.column(2).into_owned()
    }
}
