//! Eq. (4.13): the augmented projection method (Antonelli 2009) for any number of
//! prioritised secondary tasks, with smooth activation.
//!
//! With the primary (stacked) law `ẋ₀ = J̃† Gᵀ (v_d + K e_o)` and tasks `1..p` in
//! decreasing priority, each with Jacobian `J_k`, error `e_k`, gain `k_k` and activation
//! `h_k ∈ [0, 1]`:
//!
//! `ẋ = ẋ₀ + Σ_k h_k P_{k−1} J_k† k_k e_k`,
//!
//! where `P_0 = N(J̃)` (eq. (4.11)) and the *blended* projectors
//!
//! `P_k = (1 − h_k) P_{k−1} + h_k N([J̃; J_1; …; J_k])`
//!
//! (`N(A) = I − A†A`, only the tasks with `h_j > 0` stacked). With every `h = 1` this is
//! Antonelli's augmented projection, the **corrected form of eq. (4.13)**: task `b`'s term
//! is projected by `N([J̃; J_a])`, the kernel of the Jacobians *above* it. Eq. (4.13) as
//! printed projects it by `N_iab`, the kernel of `[J̃; J_a; J_b]`, which contains no motion
//! task `b` sees (`J_b N_iab = 0`), so the printed law would cancel task `b` altogether; the
//! kernel of `[J̃; J_a; J_b]` is what a *fourth* task would be projected by. With this form a
//! lower-priority task cannot disturb a higher one; an inactive task (`h = 0`) neither acts
//! nor blocks the lower ones; in between, the task's contribution and its blocking of lower
//! tasks both fade continuously, which is the smooth switching Mansard & Chaumette (2007)
//! ask for (their exact "intermediate inverse" is replaced by this convex blend of
//! projectors; each `P_k` maps into `ker J̃`, so the primary task is never disturbed).
//! The projections are applied to vectors through Cholesky factors of `A W⁻¹ Aᵀ`; no
//! `n × n` matrix is formed.

use nalgebra::{DMatrix, DVector};

use crate::error::ClikError;
use crate::pseudo_inverse::{Damping, PseudoInverseInfo, RightInverse, check_len};
use crate::task::TaskOutput;

/// Buffers of [`augmented_projection`]; reuse it across steps (sizes are kept).
#[derive(Debug, Clone, Default)]
pub struct PriorityWorkspace {
    primary: Option<RightInverse>,
    levels: Vec<RightInverse>,
    task_inv: Vec<RightInverse>,
    stacked: Vec<DMatrix<f64>>,
    level_active: Vec<bool>,
}

/// What the prioritised step found.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct PriorityInfo {
    /// The primary inverse.
    pub primary: PseudoInverseInfo,
    /// Each task's activation `h_k`, in priority order.
    pub activations: Vec<f64>,
}

impl PriorityWorkspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// The primary task's factorisation from the last [`augmented_projection`] call (e.g. to
    /// reuse it for a re-closure correction), if any.
    pub fn primary_inverse_mut(&mut self) -> Option<&mut RightInverse> {
        self.primary.as_mut()
    }

    /// `v ← P_level v` (`level = 0` is `N(J̃)`).
    fn apply_p(&mut self, level: usize, h: &[f64], v: &mut DVector<f64>) -> Result<(), ClikError> {
        if level == 0 {
            return self
                .primary
                .as_mut()
                .map_or(Ok(()), |p| p.project_in_place(v));
        }
        let hk = h[level - 1];
        if hk <= 0.0 || !self.level_active[level - 1] {
            return self.apply_p(level - 1, h, v);
        }
        if hk >= 1.0 {
            return self.levels[level - 1].project_in_place(v);
        }
        let mut a = v.clone();
        self.apply_p(level - 1, h, &mut a)?;
        self.levels[level - 1].project_in_place(v)?;
        *v *= hk;
        v.axpy(1.0 - hk, &a, 1.0);
        Ok(())
    }
}

/// The prioritised velocity `ẋ` (module docs): `primary_j` is the stacked `J̃` (m × n),
/// `primary_rhs` its right-hand side `Gᵀ (v_d + K e_o)` (m), `tasks` in decreasing priority,
/// `weights` per variable (see [`RightInverse::factor`]); `damping` applies to the primary
/// inverse (task inverses and augmented projectors always use the damping law with
/// `ε = 1e-3`, `λ_max = 0.05`, so a task Jacobian that becomes dependent on higher ones is
/// handled, not an error).
pub fn augmented_projection(
    primary_j: &DMatrix<f64>,
    primary_rhs: &DVector<f64>,
    tasks: &[&TaskOutput],
    weights: Option<&DVector<f64>>,
    damping: &Damping,
    ws: &mut PriorityWorkspace,
    out: &mut DVector<f64>,
) -> Result<PriorityInfo, ClikError> {
    let (m, n) = primary_j.shape();
    check_len("primary rhs", m, primary_rhs.len())?;
    check_len("output", n, out.len())?;
    let p = tasks.len();
    let primary = ws.primary.get_or_insert_with(|| RightInverse::new(m, n));
    let info = primary.factor(primary_j, weights, damping)?;
    primary.solve_into(primary_rhs, out)?;
    while ws.levels.len() < p {
        ws.levels.push(RightInverse::new(1, n));
        ws.task_inv.push(RightInverse::new(1, n));
        ws.stacked.push(DMatrix::zeros(1, n));
        ws.level_active.push(false);
    }
    let h: Vec<f64> = tasks.iter().map(|t| t.activation.clamp(0.0, 1.0)).collect();
    let task_damping = Damping {
        epsilon: 1e-3,
        lambda_max: 0.05,
    };
    // Factor the augmented levels.
    let mut rows = m;
    for k in 0..p {
        let t = tasks[k];
        check_len("task jacobian columns", n, t.jacobian.ncols())?;
        check_len("task error", t.jacobian.nrows(), t.error.len())?;
        if h[k] > 0.0 {
            rows += t.jacobian.nrows();
        }
        ws.level_active[k] = h[k] > 0.0;
        if k + 1 < p && h[k] > 0.0 && rows <= n {
            let a = &mut ws.stacked[k];
            if a.shape() != (rows, n) {
                *a = DMatrix::zeros(rows, n);
            }
            a.view_mut((0, 0), (m, n)).copy_from(primary_j);
            let mut r0 = m;
            for (j, tj) in tasks.iter().enumerate().take(k + 1) {
                if h[j] > 0.0 {
                    let mj = tj.jacobian.nrows();
                    a.view_mut((r0, 0), (mj, n)).copy_from(&tj.jacobian);
                    r0 += mj;
                }
            }
            ws.levels[k].factor(a, weights, &task_damping)?;
        } else if k + 1 < p && h[k] > 0.0 {
            return Err(ClikError::DimensionMismatch {
                what: "augmented Jacobian rows (exceed the variables)",
                expected: n,
                got: rows,
            });
        }
    }
    for k in 0..p {
        if h[k] <= 0.0 {
            continue;
        }
        let t = tasks[k];
        let inv = &mut ws.task_inv[k];
        inv.factor(&t.jacobian, weights, &task_damping)?;
        let mut v = DVector::zeros(n);
        inv.solve_into(&(&t.error * (t.gain * h[k])), &mut v)?;
        ws.apply_p(k, &h, &mut v)?;
        *out += v;
    }
    if out.iter().any(|v| !v.is_finite()) {
        return Err(ClikError::NonFinite {
            what: "prioritised velocity",
        });
    }
    Ok(PriorityInfo {
        primary: info,
        activations: h,
    })
}
