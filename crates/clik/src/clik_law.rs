//! The CLIK laws of one extended finger (eqs. (4.10)–(4.12)) and their stacked and
//! decentralised compositions (Fig. 4.2).
//!
//! Extended finger `i`: active joints `q_i` and passive contact variables `η_i` with
//! `J̃_i [q̇_i; η̇_i] = G_iᵀ v_o` (eq. (4.9); `J̃_i = [J_i  J_ηi]`, rows `[linear; angular]` in
//! the `base` frame — 6 rows in 3-D, 3 rows `(ẋ, ẏ, φ̇)` in the plane).
//!
//! * eq. (4.10): `[q̇; η̇] = J̃† Gᵀ (v_d + K e_o) + N σ`;
//! * eq. (4.11): `N = I − J̃† J̃`;
//! * eq. (4.12): `[q̇; η̇] = J̃ᵀ Gᵀ K e_o + N σ` (transpose variant; stable for `v_d = 0`).
//!
//! Fingers that share joints (the two branches of a gripper share its trunk) cannot run
//! separate loops on the shared columns: [`stack_extended_fingers`] builds one stacked
//! Jacobian over the union of the variables, and the pseudo-inverse law is applied to it.
//! [`decentralised_step`] runs `n_f` independent loops on disjoint variables plus a
//! centralised term projected onto the kernel of all of them (Fig. 4.2).

use nalgebra::{DMatrix, DVector};

use crate::error::ClikError;
use crate::gain::Gain;
use crate::pseudo_inverse::{Damping, PseudoInverseInfo, RightInverse, check_len};

/// What one CLIK evaluation found.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ClikStepInfo {
    /// The primary inverse's singular value and damping.
    pub inverse: PseudoInverseInfo,
    /// `‖e_o‖` of the input error.
    pub error_norm: f64,
}

/// Eq. (4.10): `J̃† Gᵀ (v_d + K e) + N σ` for one extended finger.
///
/// `jt`: `J̃` (m × n); `gt`: `Gᵀ` (m × m); `v_d`, `e`: m; `sigma`: optional n-vector to
/// project into the null space (eq. (4.11)). `weights` are per-variable (see
/// [`RightInverse::factor`]).
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// // A 1-D "finger" with two redundant joints and G = I.
/// let jt = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let gt = DMatrix::identity(1, 1);
/// let k = clik::Gain::scalar(10.0, 1)?;
/// let (xdot, _) = clik::pseudo_inverse_clik(&jt, &gt, &DVector::zeros(1), &DVector::from_element(1, 0.1),
///     &k, None, &clik::Damping::none(), None)?;
/// assert!((xdot[0] - 0.5).abs() < 1e-14 && (xdot[1] - 0.5).abs() < 1e-14);
/// # Ok::<(), clik::ClikError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn pseudo_inverse_clik(
    jt: &DMatrix<f64>,
    gt: &DMatrix<f64>,
    v_d: &DVector<f64>,
    e: &DVector<f64>,
    k: &Gain,
    weights: Option<&DVector<f64>>,
    damping: &Damping,
    sigma: Option<&DVector<f64>>,
) -> Result<(DVector<f64>, ClikStepInfo), ClikError> {
    let m = jt.nrows();
    check_len("G^T rows", m, gt.nrows())?;
    check_len("G^T cols", m, gt.ncols())?;
    check_len("v_d", m, v_d.len())?;
    check_len("e", m, e.len())?;
    check_len("K", m, k.dim())?;
    let mut inv = RightInverse::new(m, jt.ncols());
    let info = inv.factor(jt, weights, damping)?;
    let mut ke = DVector::zeros(m);
    k.apply_into(e, &mut ke);
    let y = gt * (v_d + ke);
    let mut out = inv.solve(&y)?;
    if let Some(s) = sigma {
        let mut s = s.clone();
        inv.project_in_place(&mut s)?;
        out += s;
    }
    Ok((
        out,
        ClikStepInfo {
            inverse: info,
            error_norm: e.norm(),
        },
    ))
}

/// Eq. (4.12): `J̃ᵀ Gᵀ K e + N σ` (the projector still needs `J̃†`; without `sigma` no
/// inverse is computed).
pub fn transpose_clik(
    jt: &DMatrix<f64>,
    gt: &DMatrix<f64>,
    e: &DVector<f64>,
    k: &Gain,
    sigma: Option<&DVector<f64>>,
) -> Result<DVector<f64>, ClikError> {
    let m = jt.nrows();
    check_len("G^T rows", m, gt.nrows())?;
    check_len("e", m, e.len())?;
    check_len("K", m, k.dim())?;
    let mut ke = DVector::zeros(m);
    k.apply_into(e, &mut ke);
    // Gᵀ acts on the twist: (Gᵀ K e) is the contact-frame velocity demanded.
    let mut out = jt.transpose() * (gt * ke);
    if let Some(s) = sigma {
        let mut inv = RightInverse::new(m, jt.ncols());
        inv.factor(jt, None, &Damping::default())?;
        let mut s = s.clone();
        inv.project_in_place(&mut s)?;
        out += s;
    }
    if out.iter().any(|v| !v.is_finite()) {
        return Err(ClikError::NonFinite {
            what: "transpose CLIK output",
        });
    }
    Ok(out)
}

/// One extended finger as a block of a stacked problem: its `J̃_i`, `G_iᵀ`, and which
/// columns of the global variable vector its columns are.
#[derive(Debug, Clone)]
pub struct ExtendedFingerBlock {
    /// `J̃_i = [J_i  J_ηi]` (m_i × n_i), `base` frame rows `[linear; angular]`.
    pub jacobian: DMatrix<f64>,
    /// `G_iᵀ` (m_i × m_i) mapping the object twist to the contact-frame velocity.
    pub grasp_transpose: DMatrix<f64>,
    /// Global index of each of the `n_i` columns.
    pub columns: Vec<usize>,
}

/// Stacks blocks into `J̃` (Σm_i × n_total) and block-diagonal `Gᵀ` — the stacked
/// formulation for fingers sharing joints: the law (4.10) on the stack moves shared joints
/// once for all fingers.
pub fn stack_extended_fingers(
    blocks: &[ExtendedFingerBlock],
    n_total: usize,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ClikError> {
    let m: usize = blocks.iter().map(|b| b.jacobian.nrows()).sum();
    let mut j = DMatrix::zeros(m, n_total);
    let mut g = DMatrix::zeros(m, m);
    let mut r0 = 0;
    for b in blocks {
        let (mi, ni) = b.jacobian.shape();
        check_len("block columns", ni, b.columns.len())?;
        check_len("block G^T", mi, b.grasp_transpose.nrows())?;
        for (c, &gc) in b.columns.iter().enumerate() {
            if gc >= n_total {
                return Err(ClikError::DimensionMismatch {
                    what: "block column index",
                    expected: n_total,
                    got: gc,
                });
            }
            for r in 0..mi {
                j[(r0 + r, gc)] = b.jacobian[(r, c)];
            }
        }
        g.view_mut((r0, r0), (mi, mi)).copy_from(&b.grasp_transpose);
        r0 += mi;
    }
    Ok((j, g))
}

/// Fig. 4.2: `n_f` decentralised loops (eq. (4.10) per finger, on disjoint variables) plus
/// a centralised term `N_stack σ_c` projected onto the kernel of the stacked Jacobian so it
/// disturbs no loop. `inputs[i]` is finger `i`'s `v_d + K_i e_oi`. Overlapping columns are an
/// error (use [`stack_extended_fingers`] then).
pub fn decentralised_step(
    blocks: &[ExtendedFingerBlock],
    inputs: &[DVector<f64>],
    n_total: usize,
    damping: &Damping,
    centralised: Option<&DVector<f64>>,
) -> Result<DVector<f64>, ClikError> {
    check_len("inputs", blocks.len(), inputs.len())?;
    let mut used = vec![false; n_total];
    let mut out = DVector::zeros(n_total);
    for (b, y) in blocks.iter().zip(inputs) {
        for &c in &b.columns {
            if c >= n_total {
                return Err(ClikError::DimensionMismatch {
                    what: "block column index",
                    expected: n_total,
                    got: c,
                });
            }
            if used[c] {
                return Err(ClikError::InvalidParameter {
                    name: "decentralised blocks",
                    value: c as f64,
                    expected: "disjoint column sets (fingers sharing joints need the stacked law)",
                });
            }
            used[c] = true;
        }
        let mut inv = RightInverse::new(b.jacobian.nrows(), b.jacobian.ncols());
        inv.factor(&b.jacobian, None, damping)?;
        let local = inv.solve(&(&b.grasp_transpose * y))?;
        for (k, &c) in b.columns.iter().enumerate() {
            out[c] = local[k];
        }
    }
    if let Some(s) = centralised {
        check_len("centralised", n_total, s.len())?;
        let (j, _) = stack_extended_fingers(blocks, n_total)?;
        let mut inv = RightInverse::new(j.nrows(), n_total);
        inv.factor(&j, None, damping)?;
        let mut s = s.clone();
        inv.project_in_place(&mut s)?;
        out += s;
    }
    Ok(out)
}
