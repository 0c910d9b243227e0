//! The quintic (minimum-jerk) time law used to time every phase of a fingertip path.
//!
//! Along a path of length `L` (or any path parameter) the law is `u(t) = L · s(t / T)` with
//! `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `[0, 1]`: `s(0) = 0`, `s(1) = 1`, and velocity and
//! acceleration vanish at both ends (`s'(0) = s'(1) = s''(0) = s''(1) = 0`), so two phases
//! joined at rest are C² in time. The peak of `s'` is `15/8` at `τ = 1/2`, which fixes the
//! shortest duration for a speed limit: `T ≥ 15 L v_path / (8 v_max)`.

use crate::error::PlannerError;

/// Peak of the normalised velocity `s'(τ)` of the quintic law (at `τ = 1/2`).
pub const QUINTIC_PEAK_VELOCITY: f64 = 15.0 / 8.0;

/// A quintic rest-to-rest time law of duration `T` (s) over a unit range.
///
/// `position(t)` is dimensionless in `[0, 1]`, `velocity` in 1/s, `acceleration` in 1/s²;
/// outside `[0, T]` the law is held at its end values with zero derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuinticTimeLaw {
    duration: f64,
}

impl QuinticTimeLaw {
    /// A law of `duration` seconds; `0` is allowed (a step that is already complete).
    pub fn new(duration: f64) -> Result<Self, PlannerError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(PlannerError::InvalidParameter {
                name: "duration",
                value: duration,
                expected: "finite and >= 0 s",
            });
        }
        Ok(Self { duration })
    }

    /// The duration `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_values_and_peak() {
        let law = QuinticTimeLaw::new(2.0).unwrap();
        assert_eq!(law.position(0.0), 0.0);
        assert_eq!(law.position(2.0), 1.0);
        assert_eq!(law.velocity(0.0), 0.0);
        assert_eq!(law.velocity(2.0), 0.0);
        assert!((law.position(1.0) - 0.5).abs() < 1e-15);
        assert!((law.velocity(1.0) - QUINTIC_PEAK_VELOCITY / 2.0).abs() < 1e-15);
        assert!(law.acceleration(1.0).abs() < 1e-15);
        assert!(QuinticTimeLaw::new(-1.0).is_err());
        assert!(QuinticTimeLaw::new(f64::NAN).is_err());
        let zero = QuinticTimeLaw::new(0.0).unwrap();
        assert_eq!((zero.position(0.0), zero.velocity(0.0)), (1.0, 0.0));
    }
}
