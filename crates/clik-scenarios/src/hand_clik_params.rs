//! The tuning of the CLIK of a hand holding an object, shared by the closed-form scenarios
//! ([`crate::hand_object::HandScenarioParams`]) and a held grasp ([`crate::held_grasp`]).

use clik::Damping;

use crate::error::{ScenarioError, check_non_negative, check_positive};

/// Gains, step and tolerances of the hand-object CLIK (module docs of
/// [`crate::hand_object`]; no thesis values exist for the hand, the defaults are ours).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandClikParams {
    /// Integration step (s). Default 1 ms.
    pub dt: f64,
    /// Primary gain `K = k I` (1/s). Default 100.
    pub gain: f64,
    /// Joint-limit tasks act within this distance of a bound (rad). Default 0.15.
    pub joint_limit_activation: f64,
    /// … and are fully active within this distance (rad, < activation). Default 0.05.
    pub joint_limit_full: f64,
    /// Joint-limit task gain at the activation threshold (1/s). Default 20.
    pub joint_limit_gain: f64,
    /// Manipulability task gain (1/s); 0 disables the task. Default 0.5.
    pub manipulability_gain: f64,
    /// Target of the normalised manipulability (1 = initial value). Default 1.5.
    pub manipulability_target: f64,
    /// The manipulability gradient (central differences over every variable, the costly part
    /// of a step) is re-evaluated every this many steps and held in between (≥ 1).
    /// Default 10 (10 ms at 1 kHz).
    pub manipulability_period: usize,
    /// Damping of the primary inverse. Default `ε = 1e-3`, `λ_max = 0.05`.
    pub damping: Damping,
    /// Newton tolerance of the re-closure (m, rad). Default 1e-12.
    pub closure_tolerance: f64,
    /// Gain of the sliding-contact task of each sliding contact (1/s), the lowest priority.
    /// Default 5.
    #[serde(default = "default_sliding_gain")]
    pub sliding_gain: f64,
    /// Distance from its target (chart units: m on a quadric patch, rad on the sphere's and
    /// the ellipsoid's longitude–latitude charts) above which a sliding contact's commanded
    /// speed saturates at `sliding_gain × sliding_saturation`. Default 0.005 (5 mm on a
    /// patch).
    #[serde(default = "default_sliding_saturation")]
    pub sliding_saturation: f64,
    /// How far (m) a sliding contact may slide for the cost of turning a joint by 1 rad: the
    /// weight `(‖∂c/∂ξ_k‖ / sliding_length)²` of each chart coordinate in the weighted right
    /// inverses (`∂c/∂ξ_k` at the grasp's contact, constant over the run: 1 on a patch's
    /// in-plane coordinates), so that the object task moves the fingers rather than sliding
    /// the contacts. Default 2 mm.
    #[serde(default = "default_sliding_length")]
    pub sliding_length: f64,
}

fn default_sliding_length() -> f64 {
    0.002
}

fn default_sliding_gain() -> f64 {
    5.0
}

fn default_sliding_saturation() -> f64 {
    0.005
}

impl Default for HandClikParams {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            gain: 100.0,
            joint_limit_activation: 0.15,
            joint_limit_full: 0.05,
            joint_limit_gain: 20.0,
            manipulability_gain: 0.5,
            manipulability_target: 1.5,
            manipulability_period: 10,
            damping: Damping {
                epsilon: 1e-3,
                lambda_max: 0.05,
            },
            closure_tolerance: 1e-12,
            sliding_gain: default_sliding_gain(),
            sliding_saturation: default_sliding_saturation(),
            sliding_length: default_sliding_length(),
        }
    }
}

impl HandClikParams {
    /// Checks every parameter: positive step, gains and tolerances, and a joint-limit band
    /// with `joint_limit_full < joint_limit_activation`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        check_positive("dt", self.dt)?;
        check_positive("gain", self.gain)?;
        check_positive("joint_limit_activation", self.joint_limit_activation)?;
        check_positive("joint_limit_full", self.joint_limit_full)?;
        check_positive("joint_limit_gain", self.joint_limit_gain)?;
        check_non_negative("manipulability_gain", self.manipulability_gain)?;
        check_positive("manipulability_target", self.manipulability_target)?;
        check_positive("closure_tolerance", self.closure_tolerance)?;
        check_positive("manipulability_period", self.manipulability_period as f64)?;
        check_positive("sliding_gain", self.sliding_gain)?;
        check_positive("sliding_saturation", self.sliding_saturation)?;
        check_positive("sliding_length", self.sliding_length)?;
        self.damping.validate()?;
        if self.joint_limit_full >= self.joint_limit_activation {
            return Err(ScenarioError::InvalidParameter {
                name: "joint_limit_full",
                value: self.joint_limit_full,
                expected: "< joint_limit_activation",
            });
        }
        Ok(())
    }
}
