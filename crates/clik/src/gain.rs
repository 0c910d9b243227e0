//! Symmetric positive-definite gain matrices `K_i` of eqs. (4.10), (4.12), (4.13).

use nalgebra::{DMatrix, DVector};

use crate::error::ClikError;

/// A symmetric positive-definite gain (1/s for the velocity-level CLIK laws).
///
/// Checked at construction: finite entries, symmetric to `1e-12` relative, all eigenvalues
/// strictly positive. The thesis' case study uses `K = 100 I` (Sec. 4.5).
#[derive(Debug, Clone, PartialEq)]
pub struct Gain {
    matrix: DMatrix<f64>,
    /// Set when the gain is `k I`: lets the hot loops skip the matrix product.
    scalar: Option<f64>,
}

impl Gain {
    /// `k I` of size `n` (`k > 0`).
    ///
    /// ```
    /// let k = clik::Gain::scalar(100.0, 3)?;
    /// assert_eq!(k.matrix()[(1, 1)], 100.0);
    /// assert!(clik::Gain::scalar(-1.0, 3).is_err());
    /// # Ok::<(), clik::ClikError>(())
    /// ```
    pub fn scalar(k: f64, n: usize) -> Result<Self, ClikError> {
        if !(k.is_finite() && k > 0.0) {
            return Err(ClikError::GainNotPositiveDefinite {
                name: "K",
                reason: "scalar gain must be finite and > 0",
            });
        }
        Ok(Self {
            matrix: DMatrix::identity(n, n) * k,
            scalar: Some(k),
        })
    }

    /// A general gain; errors unless `matrix` is square, finite, symmetric and positive definite.
    pub fn new(matrix: DMatrix<f64>) -> Result<Self, ClikError> {
        if !matrix.is_square() {
            return Err(ClikError::GainNotPositiveDefinite {
                name: "K",
                reason: "not square",
            });
        }
        if matrix.iter().any(|v| !v.is_finite()) {
            return Err(ClikError::GainNotPositiveDefinite {
                name: "K",
                reason: "non-finite entry",
            });
        }
        let n = matrix.nrows();
        let scale = matrix
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()))
            .max(1e-300);
        for r in 0..n {
            for c in 0..r {
                if (matrix[(r, c)] - matrix[(c, r)]).abs() > 1e-12 * scale {
                    return Err(ClikError::GainNotPositiveDefinite {
                        name: "K",
                        reason: "not symmetric",
                    });
                }
            }
        }
        let eig = matrix.clone().symmetric_eigenvalues();
        if n > 0 && eig.min() <= 0.0 {
            return Err(ClikError::GainNotPositiveDefinite {
                name: "K",
                reason: "non-positive eigenvalue",
            });
        }
        Ok(Self {
            matrix,
            scalar: None,
        })
    }

    /// The matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// Its size.
    pub fn dim(&self) -> usize {
        self.matrix.nrows()
    }

    /// `k` if this is `k I`.
    pub fn as_scalar(&self) -> Option<f64> {
        self.scalar
    }

    /// `out = K e`.
    pub fn apply_into(&self, e: &DVector<f64>, out: &mut DVector<f64>) {
        match self.scalar {
            Some(k) => {
                out.copy_from(e);
                out.scale_mut(k);
            }
            None => out.gemv(1.0, &self.matrix, e, 0.0),
        }
    }
}
