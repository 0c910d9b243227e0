//! Q1, the minimum singular value of the grasp matrix, and Q2, the wrench-ellipsoid volume
//! measure (Li & Sastry 1988; thesis Sec. 3.6 "serial comparison").

// The fixed-size Cholesky loops index several rows with one k.
#![allow(clippy::needless_range_loop)]

use grasp_core::{Contact, ContactModel};

use crate::error::QualityError;
use crate::grasp_matrix::{GraspGeometry, basis_columns};
use crate::workspace::QualityWorkspace;

/// Relative threshold below which the smallest eigenvalue of `G Gᵀ` counts as zero:
/// `λ_min ≤ 1e-13 · trace(G Gᵀ)` (σ_min ≲ 3e-7 · ‖G‖_F) means G does not span the wrench
/// space and Q1 = Q2 = 0. `G Gᵀ` is formed explicitly for speed (fixed-size, no heap), so
/// σ_min carries an absolute error of about `1e-8 · ‖G‖`.
pub const RANK_THRESHOLD: f64 = 1e-13;

/// Q1 and Q2 of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularValueMeasures {
    /// Q1 = σ_min(G), the smallest singular value over all wrench dimensions (N per unit
    /// contact force, torques scaled); 0 when G does not span the wrench space.
    pub q1_min_singular_value: f64,
    /// Q2 = √det(G Gᵀ) = ∏ σᵢ(G), proportional to the volume of the wrench ellipsoid
    /// `{G x : ‖x‖ ≤ 1}`; 0 when G does not span. Dex-Net's "ellipsoid" metric reports the
    /// square root of this; GraspIt!'s "volume" metric is the volume of the grasp wrench
    /// space hull instead ([`crate::gws_volume`]).
    pub q2_ellipsoid_volume: f64,
}

/// Q1 and Q2 from the grasp matrix of [`basis_columns`] (Li & Sastry's contact basis).
/// `model_override` replaces every contact's own model when `Some`.
pub fn li_sastry_measures(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    ws: &mut QualityWorkspace,
) -> Result<SingularValueMeasures, QualityError> {
    if contacts.is_empty() {
        return Err(QualityError::InvalidInput {
            field: "contacts".into(),
            reason: "no contacts".into(),
        });
    }
    basis_columns(contacts, geometry, model_override, &mut ws.wrenches)?;
    Ok(measures_from_columns(geometry.dim(), &ws.wrenches))
}

/// Q1 and Q2 of the matrix whose columns are the first `dim` (3 or 6) entries of `columns`.
pub fn measures_from_columns(dim: usize, columns: &[[f64; 6]]) -> SingularValueMeasures {
    let zero = SingularValueMeasures {
        q1_min_singular_value: 0.0,
        q2_ellipsoid_volume: 0.0,
    };
    if columns.len() < dim {
        return zero;
    }
    let (lmin, trace, sqrt_det) = if dim == 6 {
        smallest_eigenvalue(&gram::<6>(columns))
    } else {
        smallest_eigenvalue(&gram::<3>(columns))
    };
    if lmin.is_nan() || lmin <= RANK_THRESHOLD * trace {
        return zero;
    }
    SingularValueMeasures {
        q1_min_singular_value: lmin.sqrt(),
        q2_ellipsoid_volume: sqrt_det,
    }
}

/// `G Gᵀ` (N × N, lower triangle filled) of the columns' first N entries.
fn gram<const N: usize>(columns: &[[f64; 6]]) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for g in columns {
        for i in 0..N {
            for j in 0..=i {
                m[i][j] += g[i] * g[j];
            }
        }
    }
    m
}

/// `det a` of the symmetric `a` (lower triangle read) as the product of its `L D Lᵀ`
/// pivots, or `None` when a pivot is not positive (`a` not positive definite). The pivots
/// keep the determinant's relative accuracy on graded matrices (force rows against
/// scaled torque rows), which a reduction to tridiagonal form would not.
///
/// A pivot at or below `floor` also gives `None`: pivot k is `1 / (B⁻¹)_kk` for the
/// leading k × k block B, so it is at least λ_min(B) ≥ λ_min(a); a pivot ≤ `floor` proves
/// λ_min(a) ≤ `floor` ([`smallest_eigenvalue`] passes `RANK_THRESHOLD · trace`, the rank
/// rule).
fn ldl_determinant<const N: usize>(a: &[[f64; N]; N], floor: f64) -> Option<f64> {
    let mut l = [[0.0; N]; N];
    let mut dpiv = [0.0; N];
    let mut det = 1.0;
    for j in 0..N {
        let mut dj = a[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * dpiv[k];
        }
        if dj.is_nan() || dj <= floor {
            return None;
        }
        dpiv[j] = dj;
        det *= dj;
        let inv = 1.0 / dj;
        for i in j + 1..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * dpiv[k];
            }
            l[i][j] = s * inv;
        }
    }
    Some(det)
}

/// Householder reduction of the symmetric `a` (lower triangle read) to a tridiagonal
/// `T = Qᵀ a Q` with the same spectrum (Golub & Van Loan, Algorithm 8.3.1): returns the
/// diagonal `d` and the sub-diagonal `e` (`e[k] = T[k+1][k]`, `k < N − 1`).
fn tridiagonalise<const N: usize>(a: &[[f64; N]; N]) -> ([f64; N], [f64; N]) {
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            m[i][j] = a[i][j];
            m[j][i] = a[i][j];
        }
    }
    let mut d = [0.0; N];
    let mut e = [0.0; N];
    for k in 0..N.saturating_sub(2) {
        // v: the Householder vector that maps column k below the diagonal onto ±|x| e₁.
        let mut v = [0.0; N];
        let mut norm2 = 0.0;
        for i in k + 1..N {
            v[i] = m[i][k];
            norm2 += v[i] * v[i];
        }
        let norm = norm2.sqrt();
        let alpha = if v[k + 1] > 0.0 { -norm } else { norm };
        v[k + 1] -= alpha;
        let vv = norm2 - 2.0 * alpha * m[k + 1][k] + alpha * alpha;
        d[k] = m[k][k];
        e[k] = alpha;
        if vv <= 0.0 {
            e[k] = m[k + 1][k];
            continue;
        }
        let beta = 2.0 / vv;
        // m ← H m H on the trailing block, H = I − β v vᵀ: with p = β m v,
        // q = p − (β vᵀp / 2) v, m −= v qᵀ + q vᵀ.
        let mut pv = [0.0; N];
        for i in k + 1..N {
            let mut s = 0.0;
            for j in k + 1..N {
                s += m[i][j] * v[j];
            }
            pv[i] = beta * s;
        }
        let mut vp = 0.0;
        for i in k + 1..N {
            vp += v[i] * pv[i];
        }
        let half = 0.5 * beta * vp;
        for i in k + 1..N {
            pv[i] -= half * v[i];
        }
        for i in k + 1..N {
            for j in k + 1..N {
                m[i][j] -= v[i] * pv[j] + pv[i] * v[j];
            }
        }
    }
    if N >= 2 {
        d[N - 2] = m[N - 2][N - 2];
        e[N - 2] = m[N - 1][N - 2];
    }
    d[N - 1] = m[N - 1][N - 1];
    (d, e)
}

/// `(p, p′/p, (p′/p)² − p″/p)` of `p(x) = det(T − x I)` for the tridiagonal `T = (d, e)`,
/// by the three-term recurrence `p_k = (d_k − x) p_{k−1} − e_{k−1}² p_{k−2}` and its
/// derivatives. When all roots are real, `−p′/p = Σ 1/(λᵢ − x)` and
/// `(p′/p)² − p″/p = Σ 1/(λᵢ − x)²`.
fn characteristic<const N: usize>(d: &[f64; N], e: &[f64; N], x: f64) -> (f64, f64, f64) {
    let (mut p0, mut p0d, mut p0dd) = (1.0, 0.0, 0.0);
    let (mut p1, mut p1d, mut p1dd) = (d[0] - x, -1.0, 0.0);
    for k in 1..N {
        let c = d[k] - x;
        let e2 = e[k - 1] * e[k - 1];
        let p = c * p1 - e2 * p0;
        let pd = -p1 + c * p1d - e2 * p0d;
        let pdd = -2.0 * p1d + c * p1dd - e2 * p0dd;
        (p0, p0d, p0dd) = (p1, p1d, p1dd);
        (p1, p1d, p1dd) = (p, pd, pdd);
    }
    let g = p1d / p1;
    (p1, g, g * g - p1dd / p1)
}

/// `(λ_min, trace, √det)` of the symmetric positive semi-definite `a` (lower triangle),
/// without heap allocation. `det` is the product of the `L D Lᵀ` pivots
/// ([`ldl_determinant`]). `a / trace` is reduced to tridiagonal form ([`tridiagonalise`])
/// and λ_min is found by Laguerre's iteration on `p` from `x = 0` ([`characteristic`]: `O(N)` per step,
/// no factorisation). For a polynomial with only real roots, Laguerre's method started
/// below the smallest root increases monotonically to it with cubic convergence (also
/// through clusters of equal eigenvalues), so `p(x) > 0` all along; it stops after a
/// relative step ≤ 1e-9 (typically 2–4 iterations), or at the first `x` where rounding
/// makes `p(x) ≤ 0` (a hair past λ_min: it is the answer). `(0, trace, 0)` when `a` is
/// not positive definite (a pivot ≤ 0).
fn smallest_eigenvalue<const N: usize>(a: &[[f64; N]; N]) -> (f64, f64, f64) {
    let trace: f64 = (0..N).map(|i| a[i][i]).sum();
    let Some(det) = ldl_determinant(a, RANK_THRESHOLD * trace) else {
        return (0.0, trace, 0.0);
    };
    let inv = 1.0 / trace;
    let mut scaled = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            scaled[i][j] = a[i][j] * inv;
        }
    }
    let (d, e) = tridiagonalise(&scaled);
    let (p0, mut gp, mut hp) = characteristic(&d, &e, 0.0);
    if p0.is_nan() || p0 <= 0.0 {
        return (0.0, trace, 0.0);
    }
    let sqrt_det = det.sqrt();
    let n = N as f64;
    let mut x = 0.0;
    for _ in 0..30 {
        // g = Σ 1/(λᵢ − x) = −p′/p, h = Σ 1/(λᵢ − x)².
        let (g, h) = (-gp, hp);
        let disc = ((n - 1.0) * (n * h - g * g)).max(0.0);
        let step = n / (g + disc.sqrt());
        let next = x + step;
        if !(step.is_finite()) || next == x {
            break;
        }
        let (p, g_next, h_next) = characteristic(&d, &e, next);
        x = next;
        if p.is_nan() || p <= 0.0 {
            break;
        }
        // Cubic convergence: after a relative step of 1e-9 the remaining error is at the
        // rounding level.
        if step <= 1e-9 * next {
            break;
        }
        (gp, hp) = (g_next, h_next);
    }
    (x * trace, trace, sqrt_det)
}
