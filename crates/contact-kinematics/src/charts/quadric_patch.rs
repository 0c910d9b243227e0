//! A local chart on a reconstructed surface: a quadric (Monge) patch fitted to a
//! `grasp_core::SurfaceGrid`, so that a reconstructed object can be manipulated.

use nalgebra::Vector2;

use grasp_core::{CoreError, MongePatch, Point3, SurfaceGrid, Vector3};

use crate::chart::{ChartDerivatives, SurfaceChart};
use crate::error::{ContactKinematicsError, all_finite};

/// Parameters of [`QuadricPatch::fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadricPatchParams {
    /// Number k of nearest grid points fitted (≥ 6, the quadric's unknowns). Default 24:
    /// two rings of a quadrilateral reticulum around the centre point.
    pub neighbours: usize,
    /// The chart's domain is the disc `u² + v² ≤ (domain_scale · ρ_k)²`, ρ_k the largest
    /// in-plane distance of the fitted points. Default 1.5.
    pub domain_scale: f64,
}

impl Default for QuadricPatchParams {
    fn default() -> Self {
        Self {
            neighbours: 24,
            domain_scale: 1.5,
        }
    }
}

/// A Monge patch `c(u, v) = o + u e₁ + v e₂ + h(u, v) n` with the height
/// `h = a u² + b uv + c v² + d u + e v + f`, fitted by least squares to the k grid points nearest to a query point, in the
/// local tangent frame (e₁, e₂, n) at the grid point nearest to it (n the mean outward
/// normal; u, v in m): the fit of [`grasp_core::MongePatch`] as a chart. Object frame = the
/// grid's frame.
///
/// Right-handed (`c_u × c_v = n − h_u e₁ − h_v e₂`, outward for a small slope), not exactly
/// orthogonal (Gram–Schmidt Gauss frame, see [`crate::GaussFrame`]). Valid only near the
/// centre: ξ outside the fitted disc (times `domain_scale`) is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadricPatch {
    /// Patch origin o: the grid point nearest to the query (m).
    pub origin: Point3,
    /// In-plane axis e₁ (unit).
    pub e1: Vector3,
    /// In-plane axis e₂ = n × e₁ (unit).
    pub e2: Vector3,
    /// Outward unit normal n of the local frame.
    pub normal: Vector3,
    /// Coefficients (a, b, c, d, e, f) of h(u, v).
    pub coefficients: [f64; 6],
    /// Radius (m) of the disc in (u, v) where the patch is valid.
    pub domain_radius: f64,
    /// Root-mean-square fit residual along n (m).
    pub rms_residual: f64,
}

impl QuadricPatch {
    /// Fits a patch around `query` (grid frame, m). Errors on a non-finite query, an empty
    /// grid, fewer than 6 points or `params.neighbours < 6`, or points that do not determine
    /// a quadric (e.g. all on a line in the tangent plane).
    pub fn fit(
        grid: &SurfaceGrid,
        query: &Point3,
        params: &QuadricPatchParams,
    ) -> Result<Self, ContactKinematicsError> {
        all_finite("quadric patch query", query.iter())?;
        if !(params.domain_scale.is_finite() && params.domain_scale >= 1.0) {
            return Err(ContactKinematicsError::InvalidParameter {
                name: "domain_scale",
                value: params.domain_scale,
                expected: "a finite number >= 1",
            });
        }
        if params.neighbours < 6 {
            return Err(ContactKinematicsError::InvalidParameter {
                name: "neighbours",
                value: params.neighbours as f64,
                expected: "at least 6 (the quadric's unknowns)",
            });
        }
        if grid.len() < 6 {
            return Err(ContactKinematicsError::Degenerate {
                what: "surface grid has fewer than 6 points",
            });
        }
        let k = params.neighbours.min(grid.len());
        let mut order: Vec<(f64, usize)> = grid
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| ((p - query).norm_squared(), i))
            .collect();
        order.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
        order.truncate(k);
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let centre = order[0].1;
        let indices: Vec<usize> = order.iter().map(|&(_, i)| i).collect();
        let patch = MongePatch::fit(grid, centre, &indices).map_err(|e| match e {
            CoreError::DegenerateSurfacePatch { reason } => {
                ContactKinematicsError::Degenerate { what: reason }
            }
            _ => ContactKinematicsError::Degenerate {
                what: "quadric patch fit failed",
            },
        })?;
        Ok(Self {
            origin: patch.origin,
            e1: patch.e1,
            e2: patch.e2,
            normal: patch.normal,
            coefficients: patch.coefficients,
            domain_radius: params.domain_scale * patch.fit_radius,
            rms_residual: patch.rms_residual,
        })
    }

    /// The height `h(u, v)` along n (m).
    pub fn height(&self, u: f64, v: f64) -> f64 {
        let [a, b, c, d, e, f] = self.coefficients;
        a * u * u + b * u * v + c * v * v + d * u + e * v + f
    }
}

impl SurfaceChart for QuadricPatch {
    fn name(&self) -> &'static str {
        "quadric patch"
    }

    fn derivatives(&self, xi: &Vector2<f64>) -> Result<ChartDerivatives, ContactKinematicsError> {
        all_finite("xi", xi.iter())?;
        let (u, v) = (xi[0], xi[1]);
        if u.hypot(v) > self.domain_radius {
            return Err(ContactKinematicsError::ChartSingular {
                chart: "quadric patch",
                u,
                v,
                reason: "outside the fitted patch",
            });
        }
        let [a, b, c, d, e, _] = self.coefficients;
        let n = self.normal;
        let h_u = 2.0 * a * u + b * v + d;
        let h_v = b * u + 2.0 * c * v + e;
        Ok(ChartDerivatives {
            point: self.origin + self.e1 * u + self.e2 * v + n * self.height(u, v),
            c_u: self.e1 + n * h_u,
            c_v: self.e2 + n * h_v,
            c_uu: n * (2.0 * a),
            c_uv: n * b,
            c_vv: n * (2.0 * c),
        })
    }

    fn foot_point_guess(&self, p: &Point3) -> Vector2<f64> {
        let d = p - self.origin;
        Vector2::new(d.dot(&self.e1), d.dot(&self.e2))
    }
}
