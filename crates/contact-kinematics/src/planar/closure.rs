//! Planar closure: the contact variables η = [ξ, θ] from the object and fingertip poses, and
//! the closed-chain residual.
//!
//! For a given object pose and fingertip pose the contact variables are unique (thesis
//! Sec. 4.3): ξ is the foot point of the tip on the curve, θ = φ_c − φ_f the angle from the
//! fingertip frame to the contact frame.

use nalgebra::{Isometry2, Point2, Vector2, Vector3};

use crate::closure_params::{ClosureInfo, ClosureParams};
use crate::error::{ContactKinematicsError, all_finite};
use crate::euler::unwrap_near;
use crate::foot_point_line_search::backtracking_step;
use crate::planar::curve::{PlanarContactFrame, PlanarCurve};

/// The planar contact variables `η = [ξ, θ]`: the chart coordinate ξ of the contact point
/// and the angle θ (rad) from the fingertip frame to the contact frame (`φ_c = φ_f + θ`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarContactVariables {
    /// Chart coordinate ξ (the curve's unit: m for a [`crate::PlanarLine`], rad for a
    /// [`crate::PlanarCircle`]).
    pub xi: f64,
    /// Ball-joint angle θ (rad).
    pub theta: f64,
}

impl PlanarContactVariables {
    /// `η = [ξ, θ]`.
    pub fn to_vector(&self) -> Vector2<f64> {
        Vector2::new(self.xi, self.theta)
    }

    /// From `η = [ξ, θ]`.
    pub fn from_vector(eta: &Vector2<f64>) -> Self {
        Self {
            xi: eta[0],
            theta: eta[1],
        }
    }
}

/// Computes η from the object pose, the fingertip pose (tip position and fingertip frame
/// angle φ_f, both in the base frame) and a guess (the previous η: ξ seeds the foot-point
/// Newton iteration, θ picks the 2π branch).
///
/// Errors: non-finite input, tip farther than `params.surface_tolerance` from the curve
/// ([`ContactKinematicsError::OffSurface`]), non-convergence, a singular chart.
pub fn planar_closure(
    curve: &dyn PlanarCurve,
    object_pose: &Isometry2<f64>,
    tip_pose: &Isometry2<f64>,
    guess: &PlanarContactVariables,
    params: &ClosureParams,
) -> Result<(PlanarContactVariables, ClosureInfo), ContactKinematicsError> {
    params.validate()?;
    all_finite("tip position", tip_pose.translation.vector.iter())?;
    all_finite("object position", object_pose.translation.vector.iter())?;
    all_finite("planar closure guess", [guess.xi, guess.theta].iter())?;
    let p = object_pose.inverse_transform_point(&Point2::from(tip_pose.translation.vector));
    let (xi, iterations) = foot_point(curve, &p, guess.xi, params)?;
    let frame = PlanarContactFrame::new(curve, xi)?;
    let d = p - frame.point;
    let signed_distance = d.dot(&frame.normal);
    let distance = d.norm();
    if distance > params.surface_tolerance {
        return Err(ContactKinematicsError::OffSurface {
            distance,
            tolerance: params.surface_tolerance,
        });
    }
    let phi_c = object_pose.rotation.angle() + frame.angle;
    let theta = unwrap_near(phi_c - tip_pose.rotation.angle(), guess.theta);
    Ok((
        PlanarContactVariables { xi, theta },
        ClosureInfo {
            iterations,
            distance,
            signed_distance,
        },
    ))
}

/// The planar closed-chain residual `[p_f − p_c; φ_f + θ − φ_c]` (base frame, m and rad,
/// the angle wrapped to (−π, π]) for given contact variables: zero when the fingertip and the
/// object's contact frame coincide. Its time derivative is `J q̇ + J_η η̇ − Gᵀ v_o`.
pub fn planar_closure_residual(
    curve: &dyn PlanarCurve,
    object_pose: &Isometry2<f64>,
    tip_pose: &Isometry2<f64>,
    eta: &PlanarContactVariables,
) -> Result<Vector3<f64>, ContactKinematicsError> {
    let frame = PlanarContactFrame::new(curve, eta.xi)?;
    let pc = object_pose * frame.point;
    let phi_c = object_pose.rotation.angle() + frame.angle;
    let dp = Point2::from(tip_pose.translation.vector) - pc;
    let dphi = unwrap_near(tip_pose.rotation.angle() + eta.theta - phi_c, 0.0);
    Ok(Vector3::new(dp.x, dp.y, dphi))
}

/// Foot point of `p` (object frame) on the curve: Newton on `F(ξ) = c'(ξ)·(c(ξ) − p) = 0`
/// (Gauss–Newton where the Hessian is not positive), with step halving on `‖c − p‖²`.
fn foot_point(
    curve: &dyn PlanarCurve,
    p: &Point2<f64>,
    start: f64,
    params: &ClosureParams,
) -> Result<(f64, usize), ContactKinematicsError> {
    let mut xi = start;
    let mut d = curve.derivatives(xi)?;
    let mut f = d.tangent.dot(&(d.point - p));
    for it in 0..params.max_iterations {
        if f.abs() <= params.stationarity_tolerance {
            return Ok((xi, it));
        }
        let gn = d.tangent.norm_squared();
        if gn < 1e-24 {
            return Err(ContactKinematicsError::ChartSingular {
                chart: curve.name(),
                u: xi,
                v: 0.0,
                reason: "dc/dxi vanishes",
            });
        }
        let h = gn + d.second.dot(&(d.point - p));
        let step = if h > 0.1 * gn { -f / h } else { -f / gn };
        // Displacement along the curve the step would make (m): below 1e-15 m it is noise.
        if step.abs() * gn.sqrt() <= 1e-15 * (1.0 + p.coords.norm()) {
            return Ok((xi, it));
        }
        let e0 = (d.point - p).norm_squared();
        let accepted = backtracking_step(e0, |alpha| {
            let cand = xi + alpha * step;
            let dc = curve.derivatives(cand).ok()?;
            let e = (dc.point - p).norm_squared();
            Some((cand, dc, e))
        });
        let Some((cand, dc)) = accepted else {
            // No descent: stationary to machine precision.
            return Ok((xi, it + 1));
        };
        xi = cand;
        d = dc;
        f = d.tangent.dot(&(d.point - p));
    }
    Err(ContactKinematicsError::NotConverged {
        what: "planar foot-point Newton iteration",
        iterations: params.max_iterations,
        residual: f.abs(),
    })
}
