//! Distances from joint limits.
//!
//! The normalised distance of joint value `q` in `[l, u]` is
//! `d = min(q − l, u − q) / ((u − l) / 2)`: 1 at mid-range, 0 on a limit, negative outside.
//! Unbounded (continuous) joints are always at distance 1; a joint whose range is a single
//! value is at 0 on it and −1 off it. The grasp planner's joint-limit barrier (thesis
//! Sec. 3.4.2, f_ji) grows as `d → 0`.

use crate::error::HandError;
use crate::hand::Hand;
use crate::joint::JointLimits;

/// The normalised distance of `q` from `limits` (see the module docs).
pub fn normalized_limit_distance(q: f64, limits: &JointLimits) -> f64 {
    if !limits.is_bounded() {
        return 1.0;
    }
    let half = 0.5 * (limits.upper - limits.lower);
    if half <= 0.0 {
        return if q == limits.lower { 0.0 } else { -1.0 };
    }
    (q - limits.lower).min(limits.upper - q) / half
}

impl Hand {
    /// The smallest normalised limit distance over the joints of finger `f` at `q`.
    ///
    /// ```
    /// use hand_model::{Hand, HandOptions};
    /// let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    /// let q = hand.mid_configuration();
    /// assert!((hand.finger_limit_distance(0, &q).unwrap() - 1.0).abs() < 1e-12);
    /// ```
    pub fn finger_limit_distance(&self, f: usize, q: &[f64]) -> Result<f64, HandError> {
        self.check_configuration(q)?;
        let finger = self.finger(f)?;
        Ok(finger
            .joints
            .iter()
            .map(|&j| {
                let joint = &self.joints()[j];
                normalized_limit_distance(q[joint.dof.expect("movable")], &joint.limits)
            })
            .fold(f64::INFINITY, f64::min))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_values() {
        let l = JointLimits {
            lower: -1.0,
            upper: 3.0,
        };
        assert_eq!(normalized_limit_distance(1.0, &l), 1.0);
        assert_eq!(normalized_limit_distance(-1.0, &l), 0.0);
        assert_eq!(normalized_limit_distance(2.0, &l), 0.5);
        assert_eq!(normalized_limit_distance(4.0, &l), -0.5);
        let c = JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        };
        assert_eq!(normalized_limit_distance(100.0, &c), 1.0);
    }
}
