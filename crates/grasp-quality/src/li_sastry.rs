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

/// Cholesky factor `L` (lower) of `a − shift·I` (lower triangle of `a` read), or `None`
/// when that matrix is not positive definite.
fn cholesky<const N: usize>(a: &[[f64; N]; N], shift: f64) -> Option<[[f64; N]; N]> {
    let mut l = [[0.0; N]; N];
    for j in 0..N {
        let mut d = a[j][j] - shift;
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let djj = d.sqrt();
        l[j][j] = djj;
        let inv = 1.0 / djj;
        for i in j + 1..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s * inv;
        }
    }
    Some(l)
}

/// `(tr R, tr R²)` for `R = (L Lᵀ)⁻¹`: the sums `Σ 1/(λᵢ − x)` and `Σ 1/(λᵢ − x)²` of
/// the shifted spectrum whose Cholesky factor is `L`.
fn resolvent_traces<const N: usize>(l: &[[f64; N]; N]) -> (f64, f64) {
    // M = L⁻¹ (lower triangular), R = Mᵀ M.
    let mut m = [[0.0; N]; N];
    let inv: [f64; N] = std::array::from_fn(|i| 1.0 / l[i][i]);
    for j in 0..N {
        m[j][j] = inv[j];
        for i in j + 1..N {
            let mut s = 0.0;
            for k in j..i {
                s -= l[i][k] * m[k][j];
            }
            m[i][j] = s * inv[i];
        }
    }
    let mut tr = 0.0;
    let mut tr2 = 0.0;
    for i in 0..N {
        for j in 0..=i {
            // R_ij = Σ_k M_ki M_kj, k ≥ max(i, j) = i.
            let mut r = 0.0;
            for k in i..N {
                r += m[k][i] * m[k][j];
            }
            if i == j {
                tr += r;
                tr2 += r * r;
            } else {
                tr2 += 2.0 * r * r;
            }
        }
    }
    (tr, tr2)
}

/// `(λ_min, trace, √det)` of the symmetric positive semi-definite `a` (lower triangle),
/// without heap allocation: `√det = ∏ Lᵢᵢ` from the Cholesky factor, and λ_min by
/// Laguerre's iteration on `p(x) = det(a − x I)` from `x = 0`, using
/// `p'/p = −tr R` and `(p'/p)² − p''/p = tr R²` with `R = (a − x I)⁻¹` from the Cholesky
/// factor of the shifted matrix. For a polynomial with only real roots, Laguerre's method
/// started below the smallest root increases monotonically to it with cubic convergence
/// (also through clusters of equal eigenvalues), so `a − x I` stays positive definite;
/// it stops after a relative step ≤ 1e-9 (typically 2–4 iterations).
/// `(0, trace, 0)` when `a` is not positive definite.
fn smallest_eigenvalue<const N: usize>(a: &[[f64; N]; N]) -> (f64, f64, f64) {
    let trace: f64 = (0..N).map(|i| a[i][i]).sum();
    let Some(mut l) = cholesky(a, 0.0) else {
        return (0.0, trace, 0.0);
    };
    let sqrt_det: f64 = (0..N).map(|i| l[i][i]).product();
    let n = N as f64;
    let mut x = 0.0;
    for _ in 0..30 {
        let (g, h) = resolvent_traces(&l);
        let disc = ((n - 1.0) * (n * h - g * g)).max(0.0);
        let step = n / (g + disc.sqrt());
        let next = x + step;
        if !(step.is_finite()) || next == x {
            break;
        }
        match cholesky(a, next) {
            Some(ln) => {
                l = ln;
                x = next;
                // Cubic convergence: after a relative step of 1e-9 the remaining error is
                // at the rounding level.
                if step <= 1e-9 * next {
                    break;
                }
            }
            // Rounding put `next` at (or a hair past) λ_min: it is the answer.
            None => {
                x = next;
                break;
            }
        }
    }
    (x, trace, sqrt_det)
}
