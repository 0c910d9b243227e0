//! Quintic time law: `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T` (Sec. 4.5: each path segment is a
//! quintic of 10 s with zero first and second derivatives at both ends).

use crate::error::{ClikError, check_positive};

/// A quintic time law over a duration `T` (s): the path parameter `s ∈ [0, 1]` and its
/// derivatives (1/s, 1/s²), with `s(0) = 0`, `s(T) = 1` and `ṡ = s̈ = 0` at both ends.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuinticTimeLaw {
    /// Duration `T` (s), > 0.
    pub duration: f64,
}

impl QuinticTimeLaw {
    /// A law over `duration` seconds.
    pub fn new(duration: f64) -> Result<Self, ClikError> {
        check_positive("duration", duration)?;
        Ok(Self { duration })
    }

    /// `(s, ṡ, s̈)` at time `t` (clamped to `[0, T]`).
    ///
    /// ```
    /// let law = clik::QuinticTimeLaw::new(10.0)?;
    /// assert_eq!(law.sample(0.0), (0.0, 0.0, 0.0));
    /// let (s, sd, _) = law.sample(5.0);
    /// assert!((s - 0.5).abs() < 1e-15 && (sd - 0.1875).abs() < 1e-15);
    /// # Ok::<(), clik::ClikError>(())
    /// ```
    pub fn sample(&self, t: f64) -> (f64, f64, f64) {
        let big_t = self.duration;
        let tau = (t / big_t).clamp(0.0, 1.0);
        let t2 = tau * tau;
        let t3 = t2 * tau;
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / big_t;
        let dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (big_t * big_t);
        (s, ds, dds)
    }
}
