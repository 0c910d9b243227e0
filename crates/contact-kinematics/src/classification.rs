//! Grasp classification (thesis Sec. 4.3): redundant and indeterminate grasps.
//!
//! - **Redundant**: some extended finger `J̃_i = [J_i  J_ηi]` has a non-null kernel — the
//!   finger's joints and contact variables can move without moving the contact frame, so the
//!   CLIK (eq. (4.10)) has a null space `N_oi` for secondary tasks.
//! - **Indeterminate**: the object can move with all actuated joints still, i.e. some
//!   `v_o ≠ 0` and η̇_i satisfy `J_ηi η̇_i = G_iᵀ v_o` for every finger — the kernels of
//!   `[−J_ηi  G_iᵀ]` (in the shared `v_o`) intersect non-trivially. This is the kernel of the
//!   stacked matrix with block rows `[0 … −J_ηi … 0 | G_iᵀ]`; its dimension minus that of
//!   the passive-only kernel (`Σ dim ker J_ηi`, motions with `v_o = 0`) is the dimension of
//!   the object's free motions, reported with an orthonormal basis. E.g. a box held by two
//!   opposite hard fingers can spin about the line through the contacts: one free motion.
//!
//! Ranks are numerical: a singular value σ counts as zero when `σ ≤ τ σ_max`, τ the
//! relative rank tolerance. Mixed units (m and rad columns) make τ scale-dependent; the
//! default 1e-9 is far above round-off (~1e-15) and far below the smallest singular values
//! of the well-conditioned grasps of the tests (≥ 1e-3 for objects of centimetres).

use nalgebra::{DMatrix, Dim, Dyn, Matrix, RawStorage};

use crate::contact_jacobians::ContactJacobians;
use crate::error::{ContactKinematicsError, positive};
use crate::extended_finger::{ExtendedFingerJacobian, PlanarExtendedFingerJacobian};
use crate::planar::jacobians::PlanarContactJacobians;

/// Parameters of the classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassificationParams {
    /// Relative rank tolerance τ: σ ≤ τ σ_max counts as zero. Default 1e-9.
    pub relative_rank_tolerance: f64,
}

impl Default for ClassificationParams {
    fn default() -> Self {
        Self {
            relative_rank_tolerance: 1e-9,
        }
    }
}

/// One finger of a 3-D grasp: its extended-finger Jacobian and its contact Jacobians
/// (evaluated at the same configuration).
#[derive(Debug, Clone, Copy)]
pub struct GraspFinger<'a> {
    /// `J̃_i` (its contact model selects the passive columns).
    pub extended: &'a ExtendedFingerJacobian,
    /// `G_i`, `J_ηi`.
    pub contact: &'a ContactJacobians,
}

/// One finger of a planar grasp.
#[derive(Debug, Clone, Copy)]
pub struct PlanarGraspFinger<'a> {
    /// The planar `J̃_i`.
    pub extended: &'a PlanarExtendedFingerJacobian,
    /// The planar `G_i`, `J_ηi`.
    pub contact: &'a PlanarContactJacobians,
}

impl GraspFinger<'_> {
    fn block(&self) -> Block {
        Block::new(
            self.extended.matrix(),
            &self.contact.j_eta,
            self.extended.passive_variables(),
            &self.contact.grasp_matrix,
        )
    }
}

impl PlanarGraspFinger<'_> {
    fn block(&self) -> Block {
        Block::new(
            self.extended.matrix(),
            &self.contact.j_eta,
            self.extended.passive_variables(),
            &self.contact.grasp_matrix,
        )
    }
}

/// The result of [`classify_grasp`] / [`classify_planar_grasp`].
#[derive(Debug, Clone, PartialEq)]
pub struct GraspClassification {
    /// `dim ker J̃_i` for each finger (its redundancy degree).
    pub finger_null_dims: Vec<usize>,
    /// Some `J̃_i` has a non-null kernel.
    pub redundant: bool,
    /// `dim ker` of the stacked `[−J_η | Gᵀ]`.
    pub stacked_null_dim: usize,
    /// `Σ dim ker J_ηi`: contact-variable motions that leave the object still.
    pub passive_null_dim: usize,
    /// Dimension of the object motions possible with the joints still
    /// (`stacked_null_dim − passive_null_dim`).
    pub object_motion_dim: usize,
    /// `object_motion_dim > 0`.
    pub indeterminate: bool,
    /// An orthonormal basis (columns, `[linear; angular]`, base frame; 6 or 3 rows) of those
    /// object twists.
    pub object_motions: DMatrix<f64>,
    /// The smallest singular value that counted as non-zero in the stacked matrix, relative
    /// to the largest (a margin for the tolerance).
    pub stacked_min_relative_singular_value: f64,
}

/// Classifies a 3-D grasp. Errors on no fingers or an invalid tolerance.
pub fn classify_grasp(
    fingers: &[GraspFinger<'_>],
    params: &ClassificationParams,
) -> Result<GraspClassification, ContactKinematicsError> {
    let blocks: Vec<Block> = fingers.iter().map(GraspFinger::block).collect();
    classify(6, &blocks, params)
}

/// Classifies a planar grasp (3 components). Errors on no fingers or an invalid tolerance.
pub fn classify_planar_grasp(
    fingers: &[PlanarGraspFinger<'_>],
    params: &ClassificationParams,
) -> Result<GraspClassification, ContactKinematicsError> {
    let blocks: Vec<Block> = fingers.iter().map(PlanarGraspFinger::block).collect();
    classify(3, &blocks, params)
}

struct Block {
    extended: DMatrix<f64>,
    j_eta: DMatrix<f64>,
    g_t: DMatrix<f64>,
}

impl Block {
    /// One finger's block, in 3-D (`R` = 6 rows) or in the plane (`R` = 3): its extended
    /// Jacobian `J̃_i`, the passive columns `vars` of its contact Jacobian `J_η`, and `G_iᵀ`
    /// from its grasp matrix.
    fn new<R, C, SE, SJ, SG>(
        extended: &Matrix<f64, R, Dyn, SE>,
        j_eta: &Matrix<f64, R, C, SJ>,
        vars: &[usize],
        grasp_matrix: &Matrix<f64, R, R, SG>,
    ) -> Self
    where
        R: Dim,
        C: Dim,
        SE: RawStorage<f64, R, Dyn>,
        SJ: RawStorage<f64, R, C>,
        SG: RawStorage<f64, R, R>,
    {
        let rows = extended.nrows();
        Self {
            extended: DMatrix::from_fn(rows, extended.ncols(), |r, c| extended[(r, c)]),
            j_eta: DMatrix::from_fn(rows, vars.len(), |r, k| j_eta[(r, vars[k])]),
            g_t: DMatrix::from_fn(rows, rows, |r, c| grasp_matrix[(c, r)]),
        }
    }
}

fn classify(
    dim: usize,
    blocks: &[Block],
    params: &ClassificationParams,
) -> Result<GraspClassification, ContactKinematicsError> {
    let tol = positive("relative_rank_tolerance", params.relative_rank_tolerance)?;
    if blocks.is_empty() {
        return Err(ContactKinematicsError::Degenerate {
            what: "a grasp needs at least one finger",
        });
    }
    for b in blocks {
        for v in b.extended.iter().chain(b.j_eta.iter()).chain(b.g_t.iter()) {
            crate::error::finite("grasp Jacobian entry", *v)?;
        }
    }
    let finger_null_dims: Vec<usize> = blocks
        .iter()
        .map(|b| b.extended.ncols() - rank(&b.extended, tol).0)
        .collect();
    let passive_null_dim: usize = blocks
        .iter()
        .map(|b| b.j_eta.ncols() - rank(&b.j_eta, tol).0)
        .sum();
    let n_eta: usize = blocks.iter().map(|b| b.j_eta.ncols()).sum();
    let rows = dim * blocks.len();
    let cols = n_eta + dim;
    // Pad with zero rows to a square (or tall) matrix so the SVD returns a full V.
    let mut a = DMatrix::<f64>::zeros(rows.max(cols), cols);
    let mut col = 0;
    for (i, b) in blocks.iter().enumerate() {
        let n = b.j_eta.ncols();
        a.view_mut((dim * i, col), (dim, n)).copy_from(&(-&b.j_eta));
        a.view_mut((dim * i, n_eta), (dim, dim)).copy_from(&b.g_t);
        col += n;
    }
    let svd = a.svd(false, true);
    let v_t = svd.v_t.as_ref().expect("SVD computed with V");
    let smax = svd.singular_values.max();
    let mut rank_a = 0;
    let mut smin_rel = f64::INFINITY;
    for &s in svd.singular_values.iter() {
        if s > tol * smax {
            rank_a += 1;
            smin_rel = smin_rel.min(s / smax);
        }
    }
    let stacked_null_dim = cols - rank_a;
    // Null basis: the rows of Vᵀ whose singular value is (numerically) zero.
    let mut null_vo = DMatrix::<f64>::zeros(dim, stacked_null_dim);
    let mut k = 0;
    for (j, &s) in svd.singular_values.iter().enumerate() {
        if s <= tol * smax {
            for r in 0..dim {
                null_vo[(r, k)] = v_t[(j, n_eta + r)];
            }
            k += 1;
        }
    }
    let object_motion_dim = stacked_null_dim.saturating_sub(passive_null_dim);
    let object_motions = if object_motion_dim == 0 {
        DMatrix::zeros(dim, 0)
    } else {
        let s = null_vo.clone().svd(true, false);
        let u = s.u.expect("SVD computed with U");
        let mut idx: Vec<usize> = (0..s.singular_values.len()).collect();
        idx.sort_by(|&a, &b| s.singular_values[b].total_cmp(&s.singular_values[a]));
        let take = object_motion_dim.min(idx.len());
        let mut basis = DMatrix::zeros(dim, take);
        for (c, &j) in idx.iter().take(take).enumerate() {
            basis.set_column(c, &u.column(j));
        }
        basis
    };
    Ok(GraspClassification {
        redundant: finger_null_dims.iter().any(|&d| d > 0),
        finger_null_dims,
        stacked_null_dim,
        passive_null_dim,
        object_motion_dim,
        indeterminate: object_motion_dim > 0,
        object_motions,
        stacked_min_relative_singular_value: if smin_rel.is_finite() { smin_rel } else { 0.0 },
    })
}

/// Numerical rank with a relative tolerance, and σ_max.
fn rank(m: &DMatrix<f64>, tol: f64) -> (usize, f64) {
    if m.ncols() == 0 || m.nrows() == 0 {
        return (0, 0.0);
    }
    let s = m.singular_values();
    let smax = s.max();
    (s.iter().filter(|&&x| x > tol * smax).count(), smax)
}
