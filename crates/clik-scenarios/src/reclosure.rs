//! The re-closure after each Euler step of the CLIK law (eq. (4.10)), shared by the
//! scenarios.
//!
//! The Euler step moves the state along `ẋ` computed at the step's start, so the closure
//! constraint of the grasp (each contact's estimated object pose equals the commanded one,
//! eqs. (4.5)–(4.9)) is met only to `O(dt²)`. A chord-Newton iteration restores it: the
//! correction `δx = J̃⁺ Gᵀ r` reuses the step's factorisation of `J̃` (its `O(dt)` change
//! over the step only slows the quadratic convergence to linear with ratio `~ dt‖ẋ‖`), and
//! takes a fresh factorisation at the current state when the residual stalls (it shrinks by
//! less than a factor 10 in one iteration).

use clik::{Damping, PriorityWorkspace, RightInverse};
use nalgebra::{DMatrix, DVector};

use crate::ScenarioError;

/// At most this many chord-Newton corrections a step.
pub(crate) const MAX_CLOSURE_ITERATIONS: usize = 12;

/// A residual above this multiple of the tolerance after the last iteration is a failure
/// ([`ScenarioError::ClosureFailed`]); between the tolerance and it the step goes on.
const FAILURE_FACTOR: f64 = 1e3;

/// The parts of a scenario's step workspace the re-closure works in.
pub(crate) struct ReclosureBuffers<'w> {
    /// `J̃` as last written by [`ClosureConstraint::closure_jacobian`] or by the step.
    pub jacobian: &'w DMatrix<f64>,
    /// The correction's right-hand side `Gᵀ r`, as written by
    /// [`ClosureConstraint::closure_residual`].
    pub rhs: &'w DVector<f64>,
    /// The correction `δx` (scratch).
    pub correction: &'w mut DVector<f64>,
    /// The step's priority workspace, whose primary factorisation is reused.
    pub priority: &'w mut PriorityWorkspace,
    /// The fresh factorisation taken when the residual stalls.
    pub fresh: &'w mut RightInverse,
}

/// Which factorisation of `J̃` the re-closure starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Factorisation {
    /// The step's own (right after the Euler step, the chord iteration).
    ReuseStep,
    /// A fresh one at the current state (after the state was re-expressed on new charts,
    /// where the step's columns no longer apply).
    Fresh,
}

/// A scenario whose closure constraint the chord-Newton iteration re-imposes.
pub(crate) trait ClosureConstraint {
    /// The scenario's step workspace.
    type Workspace;

    /// Writes `Gᵀ r` for the closure residual `r` at `x` into the workspace's right-hand
    /// side and returns `max |r|` (m and rad).
    fn closure_residual(
        &self,
        x: &DVector<f64>,
        ws: &mut Self::Workspace,
    ) -> Result<f64, ScenarioError>;

    /// Recomputes `J̃` at `x` into the workspace.
    fn closure_jacobian(
        &self,
        x: &DVector<f64>,
        ws: &mut Self::Workspace,
    ) -> Result<(), ScenarioError>;

    /// The variable weights of `J̃`'s right inverse (`None`: unweighted).
    fn closure_weights(&self) -> Option<&DVector<f64>>;

    /// The residual (`max |r|`) at which the iteration stops.
    fn closure_tolerance(&self) -> f64;

    /// The workspace's re-closure buffers.
    fn buffers(ws: &mut Self::Workspace) -> ReclosureBuffers<'_>;
}

/// Re-imposes `c`'s closure constraint on `x` (the state just after the Euler step at time
/// `t`) and returns the index of the last iteration (0: the Euler step already met the
/// tolerance). `factorisation` says whether the step's factorisation of `J̃` may be reused.
/// Errors with [`ScenarioError::ClosureFailed`] when the residual stays above `1e3 ×` the
/// tolerance, and [`ScenarioError::NonFinite`] on a non-finite state.
pub(crate) fn reclose<C: ClosureConstraint>(
    c: &C,
    x: &mut DVector<f64>,
    t: f64,
    ws: &mut C::Workspace,
    factorisation: Factorisation,
) -> Result<usize, ScenarioError> {
    let tolerance = c.closure_tolerance();
    let mut residual = f64::INFINITY;
    // Once fresh, every correction re-factors at the current state (Newton).
    let mut fresh = factorisation == Factorisation::Fresh;
    let mut iterations = 0;
    for it in 0..MAX_CLOSURE_ITERATIONS {
        let rn = c.closure_residual(x, ws)?;
        iterations = it;
        if rn <= tolerance {
            residual = rn;
            break;
        }
        let stalled = rn > 0.1 * residual;
        residual = rn;
        let reuse = !fresh && !stalled && C::buffers(ws).priority.primary_inverse_mut().is_some();
        if !reuse {
            c.closure_jacobian(x, ws)?;
            let b = C::buffers(ws);
            b.fresh
                .factor(b.jacobian, c.closure_weights(), &Damping::none())?;
            fresh = true;
        }
        let b = C::buffers(ws);
        let inverse = match b.priority.primary_inverse_mut() {
            Some(step) if reuse => step,
            _ => b.fresh,
        };
        inverse.solve_into(b.rhs, b.correction)?;
        *x += &*b.correction;
    }
    if residual.is_nan() || residual > FAILURE_FACTOR * tolerance {
        return Err(ScenarioError::ClosureFailed { t, residual });
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(ScenarioError::NonFinite { what: "state" });
    }
    Ok(iterations)
}
