//! Singularity measures of a fingertip Jacobian.
//!
//! From the position part `J_P` (first three rows) of a geometric Jacobian:
//! Yoshikawa's manipulability `w = √det(J_P J_Pᵀ)` and the smallest singular value
//! `σ_min(J_P) = √λ_min(J_P J_Pᵀ)`. Both are 0 at a position singularity; the grasp
//! planner's singularity barrier grows as they approach 0 (thesis Sec. 3.4.2, f_si).
//! Computed through the 3×3 symmetric eigenproblem: no allocation.

use grasp_core::Matrix3;
use nalgebra::Matrix6xX;

/// Singularity measures of one fingertip Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityMeasures {
    /// `√det(J_P J_Pᵀ)` (m³ for revolute chains).
    pub manipulability: f64,
    /// Smallest singular value of `J_P` (m/rad); 0 when the chain has fewer than 3 joints.
    pub min_singular_value: f64,
    /// Largest singular value of `J_P`.
    pub max_singular_value: f64,
}

/// The measures of the position rows of `jacobian` (6 × n).
///
/// ```
/// use hand_model::singularity_measures;
/// use nalgebra::Matrix6xX;
/// // Three orthogonal unit prismatic axes: J_P = I.
/// let mut j = Matrix6xX::zeros(3);
/// for k in 0..3 { j[(k, k)] = 1.0; }
/// let m = singularity_measures(&j);
/// assert!((m.manipulability - 1.0).abs() < 1e-12 && (m.min_singular_value - 1.0).abs() < 1e-12);
/// ```
pub fn singularity_measures(jacobian: &Matrix6xX<f64>) -> SingularityMeasures {
    let mut m = Matrix3::zeros();
    for c in 0..jacobian.ncols() {
        for r in 0..3 {
            for s in 0..3 {
                m[(r, s)] += jacobian[(r, c)] * jacobian[(s, c)];
            }
        }
    }
    let eig = m.symmetric_eigenvalues();
    let lmin = eig.min().max(0.0);
    let lmax = eig.max().max(0.0);
    SingularityMeasures {
        manipulability: m.determinant().max(0.0).sqrt(),
        min_singular_value: lmin.sqrt(),
        max_singular_value: lmax.sqrt(),
    }
}
