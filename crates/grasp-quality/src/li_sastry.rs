//! Q1, the minimum singular value of the grasp matrix, and Q2, the wrench-ellipsoid volume
//! measure (Li & Sastry 1988; thesis Sec. 3.6 "serial comparison").

use grasp_core::{Contact, ContactModel};
use nalgebra::{Matrix3, Matrix6};

use crate::error::QualityError;
use crate::grasp_matrix::{GraspGeometry, basis_columns};
use crate::workspace::QualityWorkspace;

/// Relative threshold below which the smallest eigenvalue of `G Gᵀ` counts as zero:
/// `λ_min ≤ 1e-13 · trace(G Gᵀ)` (σ_min ≲ 3e-7 · ‖G‖_F) means G does not span the wrench
/// space and Q1 = Q2 = 0. `G Gᵀ` is formed explicitly for speed, so σ_min carries an
/// absolute error of about `1e-8 · ‖G‖`.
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
        let mut m = Matrix6::<f64>::zeros();
        for g in columns {
            let v = nalgebra::Vector6::from_column_slice(g);
            m.ger(1.0, &v, &v, 1.0);
        }
        let trace = m.trace();
        let ev = m.symmetric_eigenvalues();
        let sd = m.cholesky().map(|c| c.l_dirty().diagonal().product());
        (ev.min(), trace, sd)
    } else {
        let mut m = Matrix3::<f64>::zeros();
        for g in columns {
            let v = nalgebra::Vector3::new(g[0], g[1], g[2]);
            m.ger(1.0, &v, &v, 1.0);
        }
        let trace = m.trace();
        let ev = m.symmetric_eigenvalues();
        let sd = m.cholesky().map(|c| c.l_dirty().diagonal().product());
        (ev.min(), trace, sd)
    };
    if lmin.is_nan() || lmin <= RANK_THRESHOLD * trace {
        return zero;
    }
    SingularValueMeasures {
        q1_min_singular_value: lmin.sqrt(),
        q2_ellipsoid_volume: sqrt_det.unwrap_or(0.0),
    }
}
