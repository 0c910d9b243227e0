//! Closure in 3-D: the contact variables η_i = [ξ_i; θ_i] from the object pose and the
//! fingertip pose, and the closed-chain residual (thesis Sec. 4.3: for a given object pose
//! and finger configuration the contact variables are unique).
//!
//! ξ is the foot point of the fingertip on the chart (Newton's method on
//! `∂c/∂ξᵀ (c(ξ) − p) = 0`, Gauss–Newton where the Hessian is not positive definite, with
//! step halving on `‖c − p‖²`); θ are the XYZ Euler angles of
//! `R_c^f = R_fᵀ R_o R_c^o(ξ)`, the contact frame seen from the fingertip frame (eq. (4.6)).

use nalgebra::{Matrix2, Vector2};

use grasp_core::{Isometry3, Point3, Vector3, Vector6};

use crate::chart::SurfaceChart;
use crate::closure_params::{ClosureInfo, ClosureParams};
use crate::contact_jacobians::finger_side_contact_rotation;
use crate::error::{ContactKinematicsError, all_finite};
use crate::euler::{rotation_vector, xyz_euler_angles};
use crate::foot_point_line_search::backtracking_step;
use crate::gauss_frame::GaussFrame;

/// The contact variables `η = [ξ; θ]` of one contact: chart coordinates ξ = (u, v) of the
/// contact point on the object and XYZ Euler angles θ (rad) of the contact frame in the
/// fingertip frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactVariables {
    /// Chart coordinates ξ = (u, v) (the chart's units).
    pub xi: Vector2<f64>,
    /// Ball-joint XYZ Euler angles θ = (θ₁, θ₂, θ₃) (rad).
    pub theta: Vector3,
}

impl ContactVariables {
    /// `η = [ξ₁, ξ₂, θ₁, θ₂, θ₃]`.
    pub fn to_vector(&self) -> nalgebra::SVector<f64, 5> {
        nalgebra::SVector::<f64, 5>::from_column_slice(&[
            self.xi[0],
            self.xi[1],
            self.theta[0],
            self.theta[1],
            self.theta[2],
        ])
    }

    /// From `η = [ξ₁, ξ₂, θ₁, θ₂, θ₃]`.
    pub fn from_vector(eta: &nalgebra::SVector<f64, 5>) -> Self {
        Self {
            xi: Vector2::new(eta[0], eta[1]),
            theta: Vector3::new(eta[2], eta[3], eta[4]),
        }
    }
}

/// Computes η from the object pose `T_o` (object frame in the base frame), the fingertip
/// pose `T_f` (fingertip frame in the base frame, e.g. `hand-model` FK) and a guess (the
/// previous η: ξ seeds the Newton iteration, or pass `None` to start from the chart's own
/// guess; θ₁, θ₃ are unwrapped to within π of the guess).
///
/// Errors: non-finite input; the tip farther than `params.surface_tolerance` from the
/// surface ([`ContactKinematicsError::OffSurface`]); non-convergence; a singular chart point;
/// the Euler singularity `|cos θ₂| < params.euler_singularity_tolerance`.
pub fn contact_closure(
    chart: &dyn SurfaceChart,
    object_pose: &Isometry3,
    tip_pose: &Isometry3,
    guess: Option<&ContactVariables>,
    params: &ClosureParams,
) -> Result<(ContactVariables, ClosureInfo), ContactKinematicsError> {
    params.validate()?;
    all_finite("tip position", tip_pose.translation.vector.iter())?;
    all_finite("tip rotation", tip_pose.rotation.coords.iter())?;
    all_finite("object position", object_pose.translation.vector.iter())?;
    all_finite("object rotation", object_pose.rotation.coords.iter())?;
    let p = object_pose.inverse_transform_point(&Point3::from(tip_pose.translation.vector));
    let start = match guess {
        Some(g) => {
            all_finite("closure guess", g.xi.iter().chain(g.theta.iter()))?;
            g.xi
        }
        None => chart.foot_point_guess(&p),
    };
    let (xi, iterations) = foot_point(chart, &p, start, params)?;
    let frame = GaussFrame::new(chart, &xi)?;
    let d = p - frame.point;
    let distance = d.norm();
    let signed_distance = d.dot(&frame.normal());
    if distance > params.surface_tolerance {
        return Err(ContactKinematicsError::OffSurface {
            distance,
            tolerance: params.surface_tolerance,
        });
    }
    let r_f = tip_pose.rotation.to_rotation_matrix().into_inner();
    let r_o = object_pose.rotation.to_rotation_matrix().into_inner();
    let relative = r_f.transpose() * r_o * frame.rotation;
    let reference = guess.map_or(Vector3::zeros(), |g| g.theta);
    let theta = xyz_euler_angles(&relative, &reference, params.euler_singularity_tolerance)?;
    Ok((
        ContactVariables { xi, theta },
        ClosureInfo {
            iterations,
            distance,
            signed_distance,
        },
    ))
}

/// The closed-chain residual for given contact variables (base frame): `[p_f − p_c; e_O]`
/// with `p_c = o_o + R_o c^o(ξ)` and `e_O` the rotation vector (axis × angle) of
/// `(R_f R(θ)) (R_o R_c^o(ξ))ᵀ`, the mismatch between the contact frame reached through the
/// finger and through the object. Zero when the chain is closed; to first order its rate is
/// `J q̇ + J_η η̇ − G_iᵀ v_o` (eq. (4.9)).
pub fn closure_residual(
    chart: &dyn SurfaceChart,
    object_pose: &Isometry3,
    tip_pose: &Isometry3,
    eta: &ContactVariables,
) -> Result<Vector6, ContactKinematicsError> {
    all_finite("theta", eta.theta.iter())?;
    let frame = GaussFrame::new(chart, &eta.xi)?;
    let pc = object_pose * frame.point;
    let dp = Point3::from(tip_pose.translation.vector) - pc;
    let r_f = tip_pose.rotation.to_rotation_matrix().into_inner();
    let r_o = object_pose.rotation.to_rotation_matrix().into_inner();
    let finger_side = finger_side_contact_rotation(&r_f, &eta.theta);
    let object_side = r_o * frame.rotation;
    let e_o = rotation_vector(&(finger_side * object_side.transpose()));
    Ok(Vector6::new(dp.x, dp.y, dp.z, e_o.x, e_o.y, e_o.z))
}

/// Foot point of `p` (object frame) on the chart by damped Newton / Gauss–Newton.
fn foot_point(
    chart: &dyn SurfaceChart,
    p: &Point3,
    start: Vector2<f64>,
    params: &ClosureParams,
) -> Result<(Vector2<f64>, usize), ContactKinematicsError> {
    let mut xi = start;
    let mut d = chart.derivatives(&xi)?;
    let mut last = f64::INFINITY;
    for it in 0..params.max_iterations {
        let r = d.point - p;
        let f = Vector2::new(d.c_u.dot(&r), d.c_v.dot(&r));
        last = f.norm();
        if last <= params.stationarity_tolerance {
            return Ok((xi, it));
        }
        let gn = Matrix2::new(
            d.c_u.dot(&d.c_u),
            d.c_u.dot(&d.c_v),
            d.c_u.dot(&d.c_v),
            d.c_v.dot(&d.c_v),
        );
        let h = gn
            + Matrix2::new(
                d.c_uu.dot(&r),
                d.c_uv.dot(&r),
                d.c_uv.dot(&r),
                d.c_vv.dot(&r),
            );
        let step = match h.cholesky() {
            Some(ch) => ch.solve(&(-f)),
            None => match gn.cholesky() {
                Some(ch) => ch.solve(&(-f)),
                None => {
                    return Err(ContactKinematicsError::ChartSingular {
                        chart: chart.name(),
                        u: xi[0],
                        v: xi[1],
                        reason: "dc/dxi is rank deficient",
                    });
                }
            },
        };
        // Displacement on the surface the step would make (m): below 1e-15 m it is noise.
        let moved = (d.c_u * step[0] + d.c_v * step[1]).norm();
        if moved <= 1e-15 * (1.0 + p.coords.norm()) {
            return Ok((xi, it));
        }
        let e0 = r.norm_squared();
        let accepted = backtracking_step(e0, |alpha| {
            let cand = xi + step * alpha;
            let dc = chart.derivatives(&cand).ok()?;
            let e = (dc.point - p).norm_squared();
            Some((cand, dc, e))
        });
        let Some((cand, dc)) = accepted else {
            return Ok((xi, it + 1));
        };
        xi = cand;
        d = dc;
    }
    Err(ContactKinematicsError::NotConverged {
        what: "foot-point Newton iteration",
        iterations: params.max_iterations,
        residual: last,
    })
}
