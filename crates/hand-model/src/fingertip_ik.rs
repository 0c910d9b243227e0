//! Fingertip position inverse kinematics: damped least squares (Levenberg–Marquardt) CLIK.
//!
//! Iterates on the finger's actuated joints `x` (the columns of the actuated-reduced
//! position Jacobian `J = J_P C`, 3 × n):
//!
//! `Δx = Jᵀ (J Jᵀ + λ² I)⁻¹ e`, `e = p_d − p(x)`,
//!
//! clamped to the joint limits (joints pushed against a limit drop out of `J` for that
//! step: an active-set projection), with the damping `λ` halved after an improving step and
//! tripled after a rejected one. The solver is warm-started from the `q` it is given, keeps
//! the best configuration found, and writes it back — so an unreachable target returns
//! `converged = false` with the closest fingertip position found. Mimic joints of the hand
//! are re-derived from their masters. No allocation per call: the caller provides an
//! [`IkWorkspace`].

use grasp_core::{Matrix3, Point3, Vector3};
use nalgebra::{DVector, Matrix3xX};

use crate::error::HandError;
use crate::hand::Hand;

/// Parameters of [`Hand::solve_fingertip_position`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkParams {
    /// Iteration budget, counting rejected steps (default 200).
    pub max_iterations: usize,
    /// Position tolerance (m, default 1e-7).
    pub tolerance: f64,
    /// Initial damping λ (m, default 1e-3).
    pub initial_damping: f64,
    /// Largest change of one joint in one step (rad or m, default 0.3).
    pub max_step: f64,
    /// Stop early on a target the finger cannot reach (default `None`: run to the budget or
    /// until no descent direction is left).
    pub give_up: Option<IkGiveUp>,
}

/// When [`Hand::solve_fingertip_position`] stops on a target out of the finger's reach: after
/// [`IkGiveUp::stalled_steps`] accepted steps in a row that each lower the residual by less
/// than [`IkGiveUp::min_improvement`] of itself while it stays above
/// [`IkGiveUp::residual`]. Damped Gauss–Newton converges superlinearly on a reachable target
/// (a few steps from a nearby start), while on an unreachable one it creeps along the
/// workspace boundary for tens of steps toward a residual that stays large: the rule cuts
/// those steps and keeps the best point found (the residual reported is then above
/// `residual`, never a false "reached").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkGiveUp {
    /// Residual (m) above which the solve may give up; set it above the caller's "reached"
    /// tolerance (e.g. 10×), so a target that is reached is never given up on.
    pub residual: f64,
    /// Relative decrease of the residual per accepted step below which the step counts as
    /// stalled (e.g. 0.02).
    pub min_improvement: f64,
    /// Stalled accepted steps in a row before giving up (≥ 1, e.g. 3).
    pub stalled_steps: usize,
}

impl Default for IkParams {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-7,
            initial_damping: 1e-3,
            max_step: 0.3,
            give_up: None,
        }
    }
}

/// What [`Hand::solve_fingertip_position`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkInfo {
    /// Iterations used (including rejected steps).
    pub iterations: usize,
    /// Distance (m) between the target and the best fingertip position found.
    pub residual: f64,
    /// Whether `residual ≤ tolerance`.
    pub converged: bool,
}

/// Caller-provided workspace of the IK solver; build once per hand with
/// [`IkWorkspace::new`].
#[derive(Debug, Clone)]
pub struct IkWorkspace {
    jac: Matrix3xX<f64>,
    dx: DVector<f64>,
    trial: Vec<f64>,
    best: Vec<f64>,
    blocked: Vec<bool>,
    axes: Vec<Vector3>,
    origins: Vec<Vector3>,
}

impl IkWorkspace {
    /// A workspace sized for `hand`.
    pub fn new(hand: &Hand) -> Self {
        let n = hand.max_chain_len();
        Self {
            jac: Matrix3xX::zeros(n),
            dx: DVector::zeros(n),
            trial: vec![0.0; hand.dof()],
            best: vec![0.0; hand.dof()],
            blocked: vec![false; n],
            axes: vec![Vector3::zeros(); n],
            origins: vec![Vector3::zeros(); n],
        }
    }
}

impl Hand {
    /// Moves finger `f`'s actuated joints so that its fingertip reaches `target` (`base`
    /// frame, m), starting from and writing back into the full configuration `q`.
    ///
    /// ```
    /// use hand_model::{Hand, HandOptions, IkParams, IkWorkspace};
    /// let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    /// let f = hand.finger_index("index").unwrap();
    /// let mut goal = hand.mid_configuration();
    /// goal[hand.joint_names().iter().position(|n| *n == "index_mcp").unwrap()] += 0.3;
    /// let target = hand.fingertip_pose(f, &goal).unwrap().translation.vector.into();
    /// let mut q = hand.mid_configuration();
    /// let mut ws = IkWorkspace::new(&hand);
    /// let info = hand.solve_fingertip_position(f, &target, &mut q, &IkParams::default(), &mut ws).unwrap();
    /// assert!(info.converged && info.residual < 1e-7);
    /// ```
    pub fn solve_fingertip_position(
        &self,
        f: usize,
        target: &Point3,
        q: &mut [f64],
        params: &IkParams,
        ws: &mut IkWorkspace,
    ) -> Result<IkInfo, HandError> {
        self.check_configuration(q)?;
        let finger = self.finger(f)?;
        if target.iter().any(|v| !v.is_finite()) {
            return Err(HandError::NonFiniteInput { what: "IK target" });
        }
        for (name, value, ok) in [
            ("tolerance", params.tolerance, params.tolerance > 0.0),
            (
                "initial_damping",
                params.initial_damping,
                params.initial_damping > 0.0,
            ),
            ("max_step", params.max_step, params.max_step > 0.0),
        ] {
            if !(value.is_finite() && ok) {
                return Err(HandError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        if let Some(g) = params.give_up {
            for (name, value, ok, expected) in [
                (
                    "give_up.residual",
                    g.residual,
                    g.residual > 0.0,
                    "finite and > 0",
                ),
                (
                    "give_up.min_improvement",
                    g.min_improvement,
                    g.min_improvement > 0.0 && g.min_improvement < 1.0,
                    "in (0, 1)",
                ),
                (
                    "give_up.stalled_steps",
                    g.stalled_steps as f64,
                    g.stalled_steps >= 1,
                    ">= 1",
                ),
            ] {
                if !(value.is_finite() && ok) {
                    return Err(HandError::InvalidParameter {
                        name,
                        value,
                        expected,
                    });
                }
            }
        }
        if ws.trial.len() != self.dof() || ws.axes.len() < self.max_chain_len() {
            *ws = IkWorkspace::new(self);
        }
        let n = finger.actuated.len();
        let act_dof = |a: usize| self.actuated_joints()[finger.actuated[a]];
        // Start inside the limits, mimic joints consistent.
        for a in 0..n {
            let d = act_dof(a);
            q[d] = self.dof_joint(d).limits.clamp(q[d]);
        }
        self.apply_mimic(q);
        ws.trial.copy_from_slice(q);
        ws.best.copy_from_slice(q);

        let error_at = |hand: &Hand, cfg: &[f64], axes: &mut [Vector3], origins: &mut [Vector3]| {
            let tip = hand.chain_fk(finger, cfg, axes, origins);
            target.coords - tip.t
        };
        let mut e = error_at(self, &ws.best, &mut ws.axes, &mut ws.origins);
        let mut err = e.norm();
        let mut lambda = params.initial_damping;
        let mut iterations = 0;
        let mut stalled = 0;
        while iterations < params.max_iterations && err > params.tolerance {
            iterations += 1;
            // Reduced position Jacobian at `best` (axes/origins are from the last FK of best).
            let tip = target.coords - e;
            ws.jac.columns_mut(0, n).fill(0.0);
            for (k, &(a, m)) in finger.coupling.iter().enumerate() {
                let z = ws.axes[k];
                let col = if finger.steps[k].rotational {
                    z.cross(&(tip - ws.origins[k]))
                } else {
                    z
                };
                let mut c = ws.jac.column_mut(a);
                c += col * m;
            }
            // Active set: joints on a limit that the step would push further out.
            ws.blocked[..n].fill(false);
            for _pass in 0..2 {
                let mut a_mat = Matrix3::identity() * (lambda * lambda);
                for a in 0..n {
                    if !ws.blocked[a] {
                        let c = ws.jac.column(a);
                        a_mat += c * c.transpose();
                    }
                }
                let y = a_mat
                    .cholesky()
                    .map(|ch| ch.solve(&e))
                    .unwrap_or_else(Vector3::zeros);
                let mut changed = false;
                for a in 0..n {
                    ws.dx[a] = if ws.blocked[a] {
                        0.0
                    } else {
                        ws.jac.column(a).dot(&y)
                    };
                    let d = act_dof(a);
                    let lim = self.dof_joint(d).limits;
                    let v = ws.best[d];
                    if !ws.blocked[a]
                        && ((v <= lim.lower && ws.dx[a] < 0.0)
                            || (v >= lim.upper && ws.dx[a] > 0.0))
                    {
                        ws.blocked[a] = true;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            let largest = ws.dx.rows(0, n).amax();
            let scale = if largest > params.max_step {
                params.max_step / largest
            } else {
                1.0
            };
            ws.trial.copy_from_slice(&ws.best);
            for a in 0..n {
                let d = act_dof(a);
                ws.trial[d] = self
                    .dof_joint(d)
                    .limits
                    .clamp(ws.best[d] + scale * ws.dx[a]);
            }
            for &j in &finger.joints {
                let d = self.joints()[j].dof.expect("movable");
                let (a, m, o) = self.dof_source(d);
                let master = self.actuated_joints()[a];
                if master != d {
                    ws.trial[d] = m * ws.trial[master] + o;
                }
            }
            let e_new = error_at(self, &ws.trial, &mut ws.axes, &mut ws.origins);
            let err_new = e_new.norm();
            if err_new < err {
                let improvement = (err - err_new) / err;
                ws.best.copy_from_slice(&ws.trial);
                e = e_new;
                err = err_new;
                lambda = (lambda * 0.5).max(1e-9);
                if let Some(g) = params.give_up {
                    stalled = if err > g.residual && improvement < g.min_improvement {
                        stalled + 1
                    } else {
                        0
                    };
                    if stalled >= g.stalled_steps {
                        break; // creeping along the workspace boundary: out of reach
                    }
                }
            } else {
                lambda *= 3.0;
                // Restore axes/origins of `best` for the next Jacobian.
                e = error_at(self, &ws.best, &mut ws.axes, &mut ws.origins);
                if lambda > 1e3 {
                    break; // no descent direction left: a local minimum or the workspace boundary
                }
            }
        }
        q.copy_from_slice(&ws.best);
        self.apply_mimic(q);
        Ok(IkInfo {
            iterations,
            residual: err,
            converged: err <= params.tolerance,
        })
    }
}
