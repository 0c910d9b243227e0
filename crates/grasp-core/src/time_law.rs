//! The quintic (minimum-jerk) time law `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T`: every phase of
//! a fingertip path (grasp-planner's trajectories) and every segment of a CLIK path (thesis
//! Sec. 4.5: each segment is a quintic of 10 s with zero first and second derivatives at
//! both ends).
//!
//! `s(0) = 0`, `s(1) = 1`, and velocity and acceleration vanish at both ends, so two phases
//! joined at rest are C² in time. The peak of `s'` is `15/8` at `τ = 1/2`, which fixes the
//! shortest duration for a speed limit: `T ≥ 15 L v_path / (8 v_max)` over a path of length
//! `L`.

use crate::error::CoreError;

/// Peak of the normalised velocity `s'(τ)` of the quintic law (at `τ = 1/2`).
pub const QUINTIC_PEAK_VELOCITY: f64 = 15.0 / 8.0;

/// A quintic rest-to-rest time law of duration `T` (s) over a unit range.
///
/// `position(t)` is dimensionless in `[0, 1]`, `velocity` in 1/s, `acceleration` in 1/s²;
/// before `0` and after `T` the law is held at its end values with zero derivatives. `T = 0`
/// is a step that is already complete.
///
/// ```
/// let law = grasp_core::QuinticTimeLaw::new(10.0)?;
/// assert_eq!(law.sample(0.0), (0.0, 0.0, 0.0));
/// let (s, sd, _) = law.sample(5.0);
/// assert!((s - 0.5).abs() < 1e-15 && (sd - 0.1875).abs() < 1e-15);
/// # Ok::<(), grasp_core::CoreError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuinticTimeLaw {
    duration: f64,
}

impl QuinticTimeLaw {
    /// A law of `duration` seconds (finite, ≥ 0).
    pub fn new(duration: f64) -> Result<Self, CoreError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(CoreError::OutOfRange {
                what: "time-law duration (s)",
                value: duration,
                expected: "finite and >= 0",
            });
        }
        Ok(Self { duration })
    }

    /// The duration `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// `τ = t/T` inside the motion, `None` once it is over (or for `T = 0`).
    fn tau(&self, t: f64) -> Option<f64> {
        if self.duration <= 0.0 || t >= self.duration {
            None
        } else if t <= 0.0 {
            Some(0.0)
        } else {
            Some(t / self.duration)
        }
    }

    /// `s(t / T)`, in `[0, 1]`.
    pub fn position(&self, t: f64) -> f64 {
        match self.tau(t) {
            None => 1.0,
            Some(x) => x * x * x * (10.0 + x * (-15.0 + 6.0 * x)),
        }
    }

    /// `d/dt s(t / T) = s'(τ) / T` (1/s).
    pub fn velocity(&self, t: f64) -> f64 {
        match self.tau(t) {
            None => 0.0,
            Some(x) => 30.0 * x * x * (1.0 - x) * (1.0 - x) / self.duration,
        }
    }

    /// `d²/dt² s(t / T) = s''(τ) / T²` (1/s²).
    pub fn acceleration(&self, t: f64) -> f64 {
        match self.tau(t) {
            None => 0.0,
            Some(x) => 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (self.duration * self.duration),
        }
    }

    /// `(s, ṡ, s̈)` at time `t`.
    pub fn sample(&self, t: f64) -> (f64, f64, f64) {
        (self.position(t), self.velocity(t), self.acceleration(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_values_peak_and_derivatives() {
        let law = QuinticTimeLaw::new(2.0).unwrap();
        assert_eq!(law.sample(0.0), (0.0, 0.0, 0.0));
        assert_eq!(law.sample(2.0), (1.0, 0.0, 0.0));
        assert_eq!(law.sample(-1.0), (0.0, 0.0, 0.0));
        assert_eq!(law.sample(3.0), (1.0, 0.0, 0.0));
        assert!((law.position(1.0) - 0.5).abs() < 1e-15);
        assert!((law.velocity(1.0) - QUINTIC_PEAK_VELOCITY / 2.0).abs() < 1e-15);
        assert!(law.acceleration(1.0).abs() < 1e-15);
        // Central differences of position and velocity.
        let h = 1e-6;
        for t in [0.3, 0.7, 1.4, 1.9] {
            let dv = (law.position(t + h) - law.position(t - h)) / (2.0 * h);
            let da = (law.velocity(t + h) - law.velocity(t - h)) / (2.0 * h);
            assert!((dv - law.velocity(t)).abs() < 1e-8, "t = {t}");
            assert!((da - law.acceleration(t)).abs() < 1e-6, "t = {t}");
        }
        assert!(QuinticTimeLaw::new(-1.0).is_err());
        assert!(QuinticTimeLaw::new(f64::NAN).is_err());
        let zero = QuinticTimeLaw::new(0.0).unwrap();
        assert_eq!(zero.sample(0.0), (1.0, 0.0, 0.0));
    }
}
