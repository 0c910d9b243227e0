//! Right (weighted, damped) pseudo-inverses of a Jacobian — the `J̃†` of eq. (4.10).
//!
//! For a "fat" Jacobian `J` (m × n, m ≤ n) and a diagonal positive weight `W` (one entry per
//! column, i.e. per joint or contact variable; larger weight = more expensive to move):
//!
//! `J_W† = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹`,
//!
//! the minimiser of `‖J ẋ − y‖² + λ² ‖ẋ‖²_W`. With `λ = 0` and `J` of full row rank it is
//! the exact weighted right inverse (`J J_W† = I`). The damping follows Nakamura and
//! Chiaverini: it is zero away from singularities and grows smoothly as the smallest
//! (weighted) singular value `σ_min` drops below a threshold `ε`:
//!
//! `λ² = λ_max² (1 − (σ_min/ε)²)` if `σ_min < ε`, else `λ² = 0`.
//!
//! [`RightInverse`] factors `J W⁻¹ Jᵀ` once (Cholesky, plus its eigenvalues when damping is
//! enabled) and then applies `J†` and the null-space projector `N = I − J†J` of eq. (4.11)
//! to vectors without forming any n × n matrix. [`pseudo_inverse`] is the general SVD
//! version for any shape and rank, returning the explicit matrix.
//!
//! Libraries, by measurement (`cargo bench -p clik --bench factorisation`, nalgebra beside
//! faer in one run at the sizes the hand scenarios factor, 18 × 21 … 33 × 35): the product
//! `(J W^{-1/2})(J W^{-1/2})ᵀ` is faer's `matmul` (1.4–2.3× faster than nalgebra's `gemm`);
//! the m × m Cholesky and the symmetric eigenvalues stay nalgebra's (faster up to m ≈ 33;
//! faer's Cholesky wins only from m ≈ 60, its eigenvalues at no size measured).

use faer::{Accum, Mat, Par};
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use crate::error::{ClikError, check_non_negative, check_positive};

/// Damping law of the damped least-squares inverse (Nakamura/Chiaverini).
///
/// Not in the thesis (which uses the plain pseudo-inverse); the defaults keep the damping
/// off unless `σ_min` (of `J W^{-1/2}`, in the Jacobian's units) falls below 0.01.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Damping {
    /// Threshold `ε` on the smallest singular value below which damping starts. Default 0.01.
    pub epsilon: f64,
    /// Maximum damping `λ_max` reached at `σ_min = 0`. Default 0.05. Zero disables damping.
    pub lambda_max: f64,
}

impl Default for Damping {
    fn default() -> Self {
        Self {
            epsilon: 0.01,
            lambda_max: 0.05,
        }
    }
}

impl Damping {
    /// No damping: the exact pseudo-inverse (a singular Jacobian is then an error).
    pub fn none() -> Self {
        Self {
            epsilon: 0.0,
            lambda_max: 0.0,
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<(), ClikError> {
        check_non_negative("damping.epsilon", self.epsilon)?;
        check_non_negative("damping.lambda_max", self.lambda_max)
    }

    /// `λ²` for a smallest singular value `sigma_min`.
    ///
    /// ```
    /// let d = clik::Damping { epsilon: 0.1, lambda_max: 0.2 };
    /// assert_eq!(d.lambda_squared(0.5), 0.0);
    /// assert!((d.lambda_squared(0.0) - 0.04).abs() < 1e-15);
    /// assert!((d.lambda_squared(0.05) - 0.04 * 0.75).abs() < 1e-15);
    /// ```
    pub fn lambda_squared(&self, sigma_min: f64) -> f64 {
        if self.lambda_max <= 0.0 || self.epsilon <= 0.0 || sigma_min >= self.epsilon {
            0.0
        } else {
            let r = sigma_min / self.epsilon;
            self.lambda_max * self.lambda_max * (1.0 - r * r)
        }
    }

    fn enabled(&self) -> bool {
        self.lambda_max > 0.0 && self.epsilon > 0.0
    }
}

/// What a factorisation found.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PseudoInverseInfo {
    /// Smallest singular value of `J W^{-1/2}` — or, when it clears the damping threshold,
    /// the lower bound `1/√trace((J W⁻¹ Jᵀ)⁻¹)` that proved it; NaN when damping is off.
    pub sigma_min: f64,
    /// The damping `λ` applied (0 away from singularities).
    pub lambda: f64,
}

/// Rank tolerance of the undamped factorisation: a Cholesky pivot of `J W⁻¹ Jᵀ` below
/// `SINGULAR_TOL²` times its largest diagonal entry (a relative singular value of about
/// `SINGULAR_TOL`) is a singular Jacobian.
pub const SINGULAR_TOL: f64 = 1e-7;

/// A factored fat Jacobian: applies `J_W†` and `N = I − J_W† J` (eqs. (4.10), (4.11)).
///
/// Allocation happens in [`RightInverse::factor`] only when sizes change; `solve_into` and
/// `project_into` reuse internal buffers.
#[derive(Debug, Clone)]
pub struct RightInverse {
    j: DMatrix<f64>,
    w_inv: DVector<f64>,
    /// Cholesky of `J W⁻¹ Jᵀ + λ² I` (the solve).
    chol: Option<Cholesky<f64, Dyn>>,
    /// Cholesky of `J W⁻¹ Jᵀ` (the exact projector), when damping is active.
    chol_exact: Option<Cholesky<f64, Dyn>>,
    m: DMatrix<f64>,
    /// `J W^{-1/2}` and the product `M` in faer's layout (the Gram product).
    scaled: Mat<f64>,
    gram: Mat<f64>,
    tmp_m: DVector<f64>,
    tmp_n: DVector<f64>,
    info: PseudoInverseInfo,
}

impl RightInverse {
    /// An empty factorisation for `rows × cols` Jacobians.
    pub fn new(rows: usize, cols: usize) -> Self {
        Self {
            j: DMatrix::zeros(rows, cols),
            w_inv: DVector::from_element(cols, 1.0),
            chol: None,
            chol_exact: None,
            m: DMatrix::zeros(rows, rows),
            scaled: Mat::zeros(rows, cols),
            gram: Mat::zeros(rows, rows),
            tmp_m: DVector::zeros(rows),
            tmp_n: DVector::zeros(cols),
            info: PseudoInverseInfo::default(),
        }
    }

    /// Factors `j` with optional per-column weights `weights` (all > 0; `None` = identity)
    /// and the damping law `damping`.
    ///
    /// Errors: non-finite entries, bad weights, more rows than columns, and — when damping is
    /// off — a rank-deficient `j` ([`ClikError::Singular`]).
    pub fn factor(
        &mut self,
        j: &DMatrix<f64>,
        weights: Option<&DVector<f64>>,
        damping: &Damping,
    ) -> Result<PseudoInverseInfo, ClikError> {
        let (m, n) = j.shape();
        if m > n {
            return Err(ClikError::DimensionMismatch {
                what: "right pseudo-inverse: rows must not exceed columns",
                expected: n,
                got: m,
            });
        }
        if j.as_slice().iter().any(|v| !v.is_finite()) {
            return Err(ClikError::NonFinite { what: "Jacobian" });
        }
        damping.validate()?;
        if self.j.shape() != (m, n) {
            *self = Self::new(m, n);
        }
        self.j.copy_from(j);
        match weights {
            Some(w) => {
                if w.len() != n {
                    return Err(ClikError::DimensionMismatch {
                        what: "weights",
                        expected: n,
                        got: w.len(),
                    });
                }
                for (k, &wk) in w.iter().enumerate() {
                    check_positive("weight", wk)?;
                    self.w_inv[k] = 1.0 / wk;
                }
            }
            None => self.w_inv.fill(1.0),
        }
        // M = (J W^{-1/2})(J W^{-1/2})ᵀ = J W⁻¹ Jᵀ (symmetric m × m; its lower triangle
        // mirrored so that M is exactly symmetric).
        for c in 0..n {
            let s = self.w_inv[c].sqrt();
            let src = &self.j.as_slice()[c * m..(c + 1) * m];
            for (dst, &v) in self.scaled.col_as_slice_mut(c).iter_mut().zip(src) {
                *dst = v * s;
            }
        }
        faer::linalg::matmul::matmul(
            self.gram.as_mut(),
            Accum::Replace,
            self.scaled.as_ref(),
            self.scaled.transpose(),
            1.0,
            Par::Seq,
        );
        for s in 0..m {
            let col = self.gram.col_as_slice(s);
            self.m.as_mut_slice()[s * m..(s + 1) * m].copy_from_slice(col);
        }
        // Mirror the lower triangle (the product is symmetric only up to rounding).
        for s in 0..m {
            for r in s + 1..m {
                self.m[(s, r)] = self.m[(r, s)];
            }
        }
        let scale = (0..m)
            .map(|r| self.m[(r, r)])
            .fold(0.0_f64, f64::max)
            .max(1e-300);
        let mut info = PseudoInverseInfo {
            sigma_min: f64::NAN,
            lambda: 0.0,
        };
        // Cheap exit: λ_min(M) ≥ 1/trace(M⁻¹), so when that bound already clears ε² no
        // damping is needed and the eigenvalues are not computed. trace(M⁻¹) = ‖L⁻¹‖²_F
        // (forward substitutions only).
        if damping.enabled() {
            if let Some(c) = Cholesky::new(self.m.clone()) {
                let bound = 1.0 / inverse_frobenius_squared(c.l_dirty(), &mut self.tmp_m);
                if bound.is_finite() && bound >= damping.epsilon * damping.epsilon {
                    info.sigma_min = bound.sqrt();
                    self.chol = Some(c);
                    self.chol_exact = None;
                    self.info = info;
                    return Ok(info);
                }
            }
        }
        if damping.enabled() {
            let eig = self.m.clone().symmetric_eigenvalues();
            let sigma_min = eig.min().max(0.0).sqrt();
            info.sigma_min = sigma_min;
            let l2 = damping.lambda_squared(sigma_min);
            info.lambda = l2.sqrt();
            if l2 > 0.0 {
                let mut damped = self.m.clone();
                for r in 0..m {
                    damped[(r, r)] += l2;
                }
                self.chol = Cholesky::new(damped);
                // The exact projector needs an invertible M; near an exact singularity fall
                // back to the damped one (J N is then O(λ²) instead of 0).
                self.chol_exact = if sigma_min * sigma_min > SINGULAR_TOL * SINGULAR_TOL * scale {
                    Cholesky::new(self.m.clone())
                } else {
                    None
                };
                self.info = info;
                return Ok(info);
            }
        }
        self.chol_exact = None;
        self.chol = Cholesky::new(self.m.clone());
        let ok = self.chol.as_ref().is_some_and(|c| {
            let l = c.l_dirty();
            (0..m).all(|r| l[(r, r)] * l[(r, r)] > SINGULAR_TOL * SINGULAR_TOL * scale)
        });
        if !ok {
            self.chol = None;
            return Err(ClikError::Singular {
                what: "Jacobian (undamped right inverse)",
                sigma_min: if info.sigma_min.is_nan() {
                    0.0
                } else {
                    info.sigma_min
                },
                tolerance: SINGULAR_TOL * scale.sqrt(),
            });
        }
        self.info = info;
        Ok(info)
    }

    /// The last factorisation's info.
    pub fn info(&self) -> PseudoInverseInfo {
        self.info
    }

    /// Rows of the factored Jacobian.
    pub fn rows(&self) -> usize {
        self.j.nrows()
    }

    /// Columns of the factored Jacobian.
    pub fn cols(&self) -> usize {
        self.j.ncols()
    }

    /// `out = J_W† y` (`y`: m, `out`: n).
    pub fn solve_into(
        &mut self,
        y: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Result<(), ClikError> {
        check_len("y", self.j.nrows(), y.len())?;
        check_len("out", self.j.ncols(), out.len())?;
        self.tmp_m.copy_from(y);
        let chol = self.chol.as_ref().ok_or(ClikError::Singular {
            what: "Jacobian (not factored)",
            sigma_min: 0.0,
            tolerance: SINGULAR_TOL,
        })?;
        chol.solve_mut(&mut self.tmp_m);
        out.gemv_tr(1.0, &self.j, &self.tmp_m, 0.0);
        out.component_mul_assign(&self.w_inv);
        Ok(())
    }

    /// `J_W† y` as a new vector.
    pub fn solve(&mut self, y: &DVector<f64>) -> Result<DVector<f64>, ClikError> {
        let mut out = DVector::zeros(self.j.ncols());
        self.solve_into(y, &mut out)?;
        Ok(out)
    }

    /// `v ← N v = v − J_W† J v`, the null-space projector of eq. (4.11), applied in place.
    ///
    /// Uses the undamped factor when damping is active, so `J N v = 0` to rounding.
    pub fn project_in_place(&mut self, v: &mut DVector<f64>) -> Result<(), ClikError> {
        check_len("v", self.j.ncols(), v.len())?;
        self.tmp_m.gemv(1.0, &self.j, v, 0.0);
        let chol = match (self.chol_exact.as_ref(), self.chol.as_ref()) {
            (Some(c), _) | (None, Some(c)) => c,
            (None, None) => {
                return Err(ClikError::Singular {
                    what: "Jacobian (not factored)",
                    sigma_min: 0.0,
                    tolerance: SINGULAR_TOL,
                });
            }
        };
        chol.solve_mut(&mut self.tmp_m);
        self.tmp_n.gemv_tr(1.0, &self.j, &self.tmp_m, 0.0);
        self.tmp_n.component_mul_assign(&self.w_inv);
        *v -= &self.tmp_n;
        Ok(())
    }

    /// The explicit `n × n` projector `N = I − J_W† J` (eq. (4.11)), for inspection and tests.
    pub fn projector(&mut self) -> Result<DMatrix<f64>, ClikError> {
        let n = self.j.ncols();
        let mut out = DMatrix::identity(n, n);
        let mut col = DVector::zeros(n);
        for c in 0..n {
            col.fill(0.0);
            col[c] = 1.0;
            self.project_in_place(&mut col)?;
            out.set_column(c, &col);
        }
        Ok(out)
    }
}

/// `‖L⁻¹‖²_F` of the lower-triangular `l` (entries above the diagonal ignored), one column
/// of `L⁻¹` at a time by column-oriented forward substitution into `x` (length m): m³/6
/// multiply-adds, no allocation. Equals `trace(M⁻¹)` for `M = L Lᵀ`.
fn inverse_frobenius_squared(l: &DMatrix<f64>, x: &mut DVector<f64>) -> f64 {
    let m = l.nrows();
    let data = l.as_slice();
    let x = x.as_mut_slice();
    let mut total = 0.0;
    for j in 0..m {
        x[j..].fill(0.0);
        x[j] = 1.0;
        for k in j..m {
            let col = &data[k * m..(k + 1) * m];
            let xk = x[k] / col[k];
            x[k] = xk;
            total += xk * xk;
            for (xi, lik) in x[k + 1..].iter_mut().zip(&col[k + 1..]) {
                *xi -= lik * xk;
            }
        }
    }
    total
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ClikError> {
    if expected == got {
        Ok(())
    } else {
        Err(ClikError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

/// The explicit (weighted, damped) pseudo-inverse of any `m × n` matrix by SVD.
///
/// `J_W† = W^{-1/2} (J W^{-1/2})^†_λ` with `(A)^†_λ = V diag(σ/(σ² + λ²)) Uᵀ`; singular values
/// below `rank_tol · σ_max` are treated as zero (when undamped). Returns the n × m matrix and
/// the info.
///
/// ```
/// use nalgebra::DMatrix;
/// let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let (p, _) = clik::pseudo_inverse(&j, None, &clik::Damping::none(), 1e-12)?;
/// assert!((p[(0, 0)] - 0.5).abs() < 1e-14 && (p[(1, 0)] - 0.5).abs() < 1e-14);
/// # Ok::<(), clik::ClikError>(())
/// ```
pub fn pseudo_inverse(
    j: &DMatrix<f64>,
    weights: Option<&DVector<f64>>,
    damping: &Damping,
    rank_tol: f64,
) -> Result<(DMatrix<f64>, PseudoInverseInfo), ClikError> {
    damping.validate()?;
    check_non_negative("rank_tol", rank_tol)?;
    if j.iter().any(|v| !v.is_finite()) {
        return Err(ClikError::NonFinite { what: "Jacobian" });
    }
    let n = j.ncols();
    let mut w_isqrt = DVector::from_element(n, 1.0);
    if let Some(w) = weights {
        check_len("weights", n, w.len())?;
        for (k, &wk) in w.iter().enumerate() {
            check_positive("weight", wk)?;
            w_isqrt[k] = 1.0 / wk.sqrt();
        }
    }
    let mut a = j.clone();
    for c in 0..n {
        let s = w_isqrt[c];
        a.column_mut(c).scale_mut(s);
    }
    let svd = a.svd(true, true);
    let (u, vt) = match (svd.u.as_ref(), svd.v_t.as_ref()) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return Err(ClikError::NonFinite { what: "SVD" }),
    };
    let k = svd.singular_values.len();
    let smax = svd.singular_values.max();
    let sigma_min = if j.nrows() <= n {
        svd.singular_values.min()
    } else {
        0.0
    };
    let l2 = damping.lambda_squared(sigma_min);
    let mut p = DMatrix::zeros(n, j.nrows());
    for i in 0..k {
        let s = svd.singular_values[i];
        let inv = if l2 > 0.0 {
            s / (s * s + l2)
        } else if s > rank_tol * smax && s > 0.0 {
            1.0 / s
        } else {
            0.0
        };
        if inv == 0.0 {
            continue;
        }
        p += (vt.row(i).transpose() * u.column(i).transpose()) * inv;
    }
    for r in 0..n {
        let s = w_isqrt[r];
        p.row_mut(r).scale_mut(s);
    }
    Ok((
        p,
        PseudoInverseInfo {
            sigma_min,
            lambda: l2.sqrt(),
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `‖L⁻¹‖²_F` equals `trace(M⁻¹)` from nalgebra's inverse, for SPD matrices with one
    /// small eigenvalue (a near-dependent priority level) and without.
    #[test]
    fn inverse_frobenius_is_the_trace_of_the_inverse() {
        for (k, m) in [1usize, 3, 7, 18, 21, 33].into_iter().enumerate() {
            let mut st = 11 + k as u64;
            let a = DMatrix::from_fn(m, m + 2, |_, _| {
                st = st
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((st >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
            });
            for small in [None, Some(1e-4)] {
                let mut j = a.clone();
                if let (Some(s), true) = (small, m > 1) {
                    let first = j.row(0).clone_owned();
                    j.set_row(m - 1, &(first + j.row(m - 1) * s));
                }
                let mm = &j * j.transpose();
                let c = Cholesky::new(mm).unwrap();
                let mut x = DVector::zeros(m);
                let s1 = inverse_frobenius_squared(c.l_dirty(), &mut x);
                let t = c.inverse().trace();
                assert!((s1 - t).abs() <= 1e-8 * t, "m {m}: {s1} vs {t}");
            }
        }
    }
}
