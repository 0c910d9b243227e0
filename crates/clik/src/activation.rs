//! Threshold activation with smooth transitions and distance-dependent gains for one-sided
//! (inequality) secondary tasks (Sec. 4.5; after Mansard & Chaumette 2007).
//!
//! A scalar task value `σ` must stay on one side of a `bound`. The task switches on when
//! `σ` crosses the `activate` threshold (e.g. `q₃ > π/2 − 0.15` for a bound `q₃ ≤ π/2`) and
//! its weight `h ∈ [0, 1]` rises smoothly to 1 at the `full` threshold:
//!
//! `h = smoothstep(r)`, `r = (σ − activate)/(full − activate)` clamped to `[0, 1]`,
//! `smoothstep(r) = r²(3 − 2r)` (C¹: `h` and `dh/dσ` are continuous, so `h(t)` is
//! continuous in time along any continuous motion).
//!
//! The desired value is the activation threshold (`e = activate − σ`), and the gain grows
//! hyperbolically as `σ` approaches the bound:
//!
//! `k(σ) = k₀ · |activate − bound| / max(|σ − bound|, 0.1 |activate − bound|)`
//!
//! (k₀ at the threshold, 10 k₀ at and beyond the bound) — the "gain depending on the
//! distance to the threshold" of Sec. 4.5. How `h` enters the prioritised law is described in
//! [`crate::priority`].

use crate::error::{ClikError, check_positive};

/// Which side of the bound is admissible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BoundSide {
    /// `σ ≤ bound`.
    Upper,
    /// `σ ≥ bound`.
    Lower,
}

/// A one-sided activation: thresholds (in the task value's units) and the base gain (1/s).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Threshold {
    /// Which side is admissible.
    pub side: BoundSide,
    /// The bound itself.
    pub bound: f64,
    /// Where the task starts to act (on the admissible side of `bound`).
    pub activate: f64,
    /// Where `h` reaches 1 (between `activate` and `bound`).
    pub full: f64,
    /// Gain `k₀` (1/s) at the activation threshold.
    pub gain: f64,
}

/// The activation state of a task at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ActivationState {
    /// Weight `h ∈ [0, 1]`.
    pub h: f64,
    /// Current gain `k(σ)` (1/s).
    pub gain: f64,
    /// Task error `σ_d − σ` (`σ_d = activate`).
    pub error: f64,
}

/// `r²(3 − 2r)` on `[0, 1]`, clamped outside.
pub fn smoothstep(r: f64) -> f64 {
    let r = r.clamp(0.0, 1.0);
    r * r * (3.0 - 2.0 * r)
}

impl Threshold {
    /// Checks ordering (`activate`, `full`, `bound` monotone towards the bound) and the gain.
    pub fn validate(&self) -> Result<(), ClikError> {
        check_positive("threshold gain", self.gain)?;
        for (name, v) in [
            ("bound", self.bound),
            ("activate", self.activate),
            ("full", self.full),
        ] {
            if !v.is_finite() {
                return Err(ClikError::InvalidParameter {
                    name,
                    value: v,
                    expected: "finite",
                });
            }
        }
        let ordered = match self.side {
            BoundSide::Upper => self.activate < self.full && self.full <= self.bound,
            BoundSide::Lower => self.activate > self.full && self.full >= self.bound,
        };
        if !ordered {
            return Err(ClikError::InvalidParameter {
                name: "threshold.full",
                value: self.full,
                expected: "activate < full <= bound (upper) or activate > full >= bound (lower)",
            });
        }
        Ok(())
    }

    /// The activation state at value `sigma`.
    ///
    /// ```
    /// use clik::{BoundSide, Threshold};
    /// let t = Threshold { side: BoundSide::Lower, bound: 0.3, activate: 0.4, full: 0.35, gain: 5.0 };
    /// assert_eq!(t.state(0.5).h, 0.0);
    /// assert_eq!(t.state(0.35).h, 1.0);
    /// assert!((t.state(0.375).h - 0.5).abs() < 1e-12);
    /// assert!((t.state(0.375).error - 0.025).abs() < 1e-12);
    /// ```
    pub fn state(&self, sigma: f64) -> ActivationState {
        let r = (sigma - self.activate) / (self.full - self.activate);
        let h = smoothstep(r);
        let span = (self.activate - self.bound).abs();
        let dist = (sigma - self.bound).abs();
        let beyond = match self.side {
            BoundSide::Upper => sigma >= self.bound,
            BoundSide::Lower => sigma <= self.bound,
        };
        let d = if beyond { 0.0 } else { dist };
        let gain = self.gain * span / d.max(0.1 * span);
        ActivationState {
            h,
            gain,
            error: self.activate - sigma,
        }
    }
}
