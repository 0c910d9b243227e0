//! Parameters of the trajectory generator (thesis Sec. 3.5).

use hand_model::IkParams;

use super::spatial_filter::SpatialFilter;
use crate::error::PlannerError;

/// Parameters of [`plan_trajectory`](super::plan_trajectory); `Default` gives the documented
/// values. Lengths in m, times in s, speeds in m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryParams {
    /// Stand-off δ_f of the fingertip from the surface along the outward normal while it
    /// travels (thesis: δ_f = 2 cm, the same as the local planner's; default 0.02).
    pub delta_f: f64,
    /// Extra offset along the normal added to every fingertip-frame target, including the
    /// final contact (default 0: the fingertip *frame* ends on the surface; set it to the
    /// fingertip radius — 8.5 mm on the DEXMART-like index — to put the fingertip's skin
    /// there instead of its centre).
    pub tip_radius: f64,
    /// The spatial low-pass filter of the target sequence (default half-width 2, curvature
    /// compensated).
    pub filter: SpatialFilter,
    /// Arc-length spacing of the via points along the filtered sequence (default 0.01).
    pub via_spacing: f64,
    /// Peak fingertip speed allowed on any path (default 0.1): sets the transfer duration,
    /// common to all fingers, and lengthens the approach if needed.
    pub max_tip_speed: f64,
    /// Shortest transfer phase (default 0.2), so that a finger that barely moves still has
    /// a smooth start.
    pub min_transfer_duration: f64,
    /// Duration of the final approach from δ_f to the surface along −normal (default 0.5;
    /// lengthened if `max_tip_speed` requires it).
    pub approach_duration: f64,
    /// Sampling period of the joint trajectory (default 0.01, i.e. 100 Hz); both phase
    /// durations are rounded up to whole periods.
    pub sample_period: f64,
    /// Fingertip IK parameters (hand-model's defaults: 200 iterations, 1e-7 m tolerance).
    pub ik: IkParams,
    /// Largest accepted IK residual at a sample (default 1e-5); beyond it the target is
    /// unreachable and [`PlannerError::IkFailed`] names the finger and the time.
    pub max_ik_residual: f64,
    /// Check finger–finger and finger–palm distances at every sample (default `true`).
    pub check_collisions: bool,
    /// A distance at or below this clearance is a collision (default 0: touching counts).
    pub min_clearance: f64,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        Self {
            delta_f: 0.02,
            tip_radius: 0.0,
            filter: SpatialFilter::default(),
            via_spacing: 0.01,
            max_tip_speed: 0.1,
            min_transfer_duration: 0.2,
            approach_duration: 0.5,
            sample_period: 0.01,
            ik: IkParams::default(),
            max_ik_residual: 1e-5,
            check_collisions: true,
            min_clearance: 0.0,
        }
    }
}

impl TrajectoryParams {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), PlannerError> {
        let checks: [(&'static str, f64, bool, &'static str); 9] = [
            ("delta_f", self.delta_f, self.delta_f >= 0.0, ">= 0 m"),
            (
                "tip_radius",
                self.tip_radius,
                self.tip_radius >= 0.0,
                ">= 0 m",
            ),
            (
                "via_spacing",
                self.via_spacing,
                self.via_spacing > 0.0,
                "> 0 m",
            ),
            (
                "max_tip_speed",
                self.max_tip_speed,
                self.max_tip_speed > 0.0,
                "> 0 m/s",
            ),
            (
                "min_transfer_duration",
                self.min_transfer_duration,
                self.min_transfer_duration >= 0.0,
                ">= 0 s",
            ),
            (
                "approach_duration",
                self.approach_duration,
                self.approach_duration >= 0.0,
                ">= 0 s",
            ),
            (
                "sample_period",
                self.sample_period,
                self.sample_period > 0.0,
                "> 0 s",
            ),
            (
                "max_ik_residual",
                self.max_ik_residual,
                self.max_ik_residual > 0.0,
                "> 0 m",
            ),
            (
                "min_clearance",
                self.min_clearance,
                self.min_clearance >= 0.0,
                ">= 0 m",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !(value.is_finite() && ok) {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}
