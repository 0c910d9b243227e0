//! Secondary tasks `σ = f(x)` of eq. (4.13) on the stacked variable vector `x = [q; η]`.

use nalgebra::{DMatrix, DVector};

use crate::activation::{ActivationState, Threshold};
use crate::error::ClikError;

/// A task's value, Jacobian, error and activation at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskOutput {
    /// `σ = f(x)` (task units), length `m`.
    pub value: DVector<f64>,
    /// `J_σ = ∂f/∂x` (m × n).
    pub jacobian: DMatrix<f64>,
    /// `e = σ_d − σ`, length `m`.
    pub error: DVector<f64>,
    /// Activation weight `h ∈ [0, 1]` (1 = fully active).
    pub activation: f64,
    /// Gain (1/s) applied to `e` (scalar: tasks here use `k I`).
    pub gain: f64,
}

impl TaskOutput {
    /// Zeros for an `m`-dimensional task on `n` variables.
    pub fn zeros(m: usize, n: usize) -> Self {
        Self {
            value: DVector::zeros(m),
            jacobian: DMatrix::zeros(m, n),
            error: DVector::zeros(m),
            activation: 0.0,
            gain: 0.0,
        }
    }
}

/// A prioritised secondary task (eq. (4.13)): value, Jacobian, desired value and activation.
pub trait SecondaryTask {
    /// A short name (CSV column prefix).
    fn name(&self) -> &str;
    /// Task dimension `m`.
    fn dim(&self) -> usize;
    /// Fills `out` (sized `m`, `m × n`) at configuration `x` (n).
    fn evaluate(&self, x: &DVector<f64>, out: &mut TaskOutput) -> Result<(), ClikError>;
}

/// Joint-limit task (Sec. 4.5 a): `σ = x[index]` kept on one side of a bound, active near it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitTask {
    /// Name.
    pub name: String,
    /// Index of the joint in `x`.
    pub index: usize,
    /// Bound, thresholds and gain (rad, 1/s).
    pub threshold: Threshold,
}

impl SecondaryTask for JointLimitTask {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &DVector<f64>, out: &mut TaskOutput) -> Result<(), ClikError> {
        if self.index >= x.len() {
            return Err(ClikError::DimensionMismatch {
                what: "joint-limit index",
                expected: x.len(),
                got: self.index,
            });
        }
        let s = x[self.index];
        out.value[0] = s;
        out.jacobian.fill(0.0);
        out.jacobian[(0, self.index)] = 1.0;
        let st: ActivationState = self.threshold.state(s);
        out.error[0] = st.error;
        out.activation = st.h;
        out.gain = st.gain;
        Ok(())
    }
}

/// Sliding-contact (grasp quality) task (Sec. 4.5 c): the contact coordinates `x[indices]`
/// (e.g. the chart coordinate `ξ` of the frictionless contacts, m) driven to `targets`,
/// always active, with gain `gain · min(1, ‖e‖/saturation)/(‖e‖/saturation)` — constant
/// near the target and bounded speed far from it (`saturation` in task units).
#[derive(Debug, Clone, PartialEq)]
pub struct SlidingContactTask {
    /// Name.
    pub name: String,
    /// Indices of the contact coordinates in `x`.
    pub indices: Vec<usize>,
    /// Targets (same units).
    pub targets: Vec<f64>,
    /// Gain (1/s).
    pub gain: f64,
    /// Error norm above which the speed saturates.
    pub saturation: f64,
}

impl SecondaryTask for SlidingContactTask {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        self.indices.len()
    }
    fn evaluate(&self, x: &DVector<f64>, out: &mut TaskOutput) -> Result<(), ClikError> {
        if self.targets.len() != self.indices.len() {
            return Err(ClikError::DimensionMismatch {
                what: "sliding-contact targets",
                expected: self.indices.len(),
                got: self.targets.len(),
            });
        }
        out.jacobian.fill(0.0);
        for (r, (&i, &t)) in self.indices.iter().zip(&self.targets).enumerate() {
            if i >= x.len() {
                return Err(ClikError::DimensionMismatch {
                    what: "sliding-contact index",
                    expected: x.len(),
                    got: i,
                });
            }
            out.value[r] = x[i];
            out.jacobian[(r, i)] = 1.0;
            out.error[r] = t - x[i];
        }
        let en = out.error.norm();
        out.activation = 1.0;
        out.gain = if en > self.saturation && self.saturation > 0.0 {
            self.gain * self.saturation / en
        } else {
            self.gain
        };
        Ok(())
    }
}

/// Manipulability task: maximise a scalar measure `w(x)` (e.g. `√det(J Jᵀ)` of a finger)
/// by gradient ascent: `σ = w`, Jacobian `∂w/∂x` by central finite differences with step
/// `fd_step`, error `e = w_target − w` (set `w_target` above the reachable maximum to just
/// climb), activation 1, gain `gain`.
pub struct ManipulabilityTask<F: Fn(&DVector<f64>) -> Result<f64, ClikError>> {
    /// Name.
    pub name: String,
    /// The measure.
    pub measure: F,
    /// Target value.
    pub target: f64,
    /// Gain (1/s).
    pub gain: f64,
    /// Central-difference step (variable units). Default choice: 1e-6.
    pub fd_step: f64,
}

impl<F: Fn(&DVector<f64>) -> Result<f64, ClikError>> SecondaryTask for ManipulabilityTask<F> {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &DVector<f64>, out: &mut TaskOutput) -> Result<(), ClikError> {
        crate::error::check_positive("fd_step", self.fd_step)?;
        let w = (self.measure)(x)?;
        let mut xp = x.clone();
        for c in 0..x.len() {
            xp[c] = x[c] + self.fd_step;
            let wp = (self.measure)(&xp)?;
            xp[c] = x[c] - self.fd_step;
            let wm = (self.measure)(&xp)?;
            xp[c] = x[c];
            out.jacobian[(0, c)] = (wp - wm) / (2.0 * self.fd_step);
        }
        out.value[0] = w;
        out.error[0] = self.target - w;
        out.activation = 1.0;
        out.gain = self.gain;
        if !w.is_finite() {
            return Err(ClikError::NonFinite {
                what: "manipulability",
            });
        }
        Ok(())
    }
}

/// Separation of two contacts sliding on a common straight chart coordinate (Sec. 4.5 b):
/// `σ = x[second] − x[first]` (m; e.g. `d₁₃ = ξ₃ − ξ₁`, the signed distance from tip 1 to tip
/// 3 along the bar while the chains are closed), kept above a bound by a threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSeparationTask {
    /// Name.
    pub name: String,
    /// Index of the first contact coordinate in `x`.
    pub first: usize,
    /// Index of the second contact coordinate in `x`.
    pub second: usize,
    /// Bound, thresholds and gain (m, 1/s).
    pub threshold: Threshold,
}

impl SecondaryTask for ContactSeparationTask {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &DVector<f64>, out: &mut TaskOutput) -> Result<(), ClikError> {
        let n = x.len();
        if self.first >= n || self.second >= n || self.first == self.second {
            return Err(ClikError::DimensionMismatch {
                what: "separation indices",
                expected: n,
                got: self.first.max(self.second),
            });
        }
        let s = x[self.second] - x[self.first];
        out.value[0] = s;
        out.jacobian.fill(0.0);
        out.jacobian[(0, self.second)] = 1.0;
        out.jacobian[(0, self.first)] = -1.0;
        let st = self.threshold.state(s);
        out.error[0] = st.error;
        out.activation = st.h;
        out.gain = st.gain;
        Ok(())
    }
}
