//! The kinematic barriers `f_b = f_j + f_s + f_c` of the force field (thesis Sec. 3.4.2):
//! joint limits, singularities and collisions, supplied by the user through
//! [`KinematicBarrier`] (the planner implements it with `hand-model`).

use grasp_core::{Point3, Unit, Vector3};

use crate::error::QualityError;

/// The three barrier magnitudes at one candidate contact point (N, like the other terms of
/// eq. (3.2) with unit gains). Each is non-negative, zero far from its limit and grows
/// hyperbolically near it (see [`hyperbolic_barrier`]); `f64::INFINITY` marks a point the
/// finger cannot reach (past a joint limit, in collision, no IK solution).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BarrierMagnitudes {
    /// `‖f_j‖`: closeness to the finger's joint limits.
    pub joint_limit: f64,
    /// `‖f_s‖`: closeness to a kinematic singularity of the finger.
    pub singularity: f64,
    /// `‖f_c‖`: closeness to a collision (other fingers, the palm, the environment such as
    /// the ground plane).
    pub collision: f64,
}

impl BarrierMagnitudes {
    /// No barrier: all three zero.
    pub const ZERO: Self = Self {
        joint_limit: 0.0,
        singularity: 0.0,
        collision: 0.0,
    };

    /// The total magnitude `‖f_j‖ + ‖f_s‖ + ‖f_c‖` (N). Errors (reporting `finger` and
    /// `neighbour`) if any magnitude is NaN or negative; `+∞` passes through.
    pub fn total(&self, finger: usize, neighbour: usize) -> Result<f64, QualityError> {
        let mut sum = 0.0;
        for value in [self.joint_limit, self.singularity, self.collision] {
            // `!(value >= 0.0)` would trip clippy on floats; spell out NaN and negatives.
            if value.is_nan() || value < 0.0 {
                return Err(QualityError::InvalidBarrier {
                    finger,
                    neighbour,
                    value,
                });
            }
            sum += value;
        }
        Ok(sum)
    }
}

/// The user-supplied kinematic barriers of eq. (3.2): for finger `finger` placed at the
/// candidate contact `point` with outward surface normal `normal` (object/world frame, the
/// frame of the force-field input), the magnitudes of the joint-limit, singularity and
/// collision barriers.
///
/// The force field evaluates it at every point of each finger's contour (the neighbours of
/// its current target, Fig. 3.9) and turns the magnitudes into forces directed **from the
/// contour point toward the finger's current point** (eq. (3.2), `f_b`), so a finger is
/// pushed away from neighbours that are hard or impossible to reach.
///
/// Implementations must be pure (the same answer for the same arguments) and cheap: the
/// planner calls this in its inner loop.
///
/// ```
/// use grasp_core::{Point3, Unit, Vector3};
/// use grasp_quality::{hyperbolic_barrier, BarrierMagnitudes, KinematicBarrier};
///
/// /// A table at z = 0: collision barrier active within 1 cm of it.
/// struct Table;
/// impl KinematicBarrier for Table {
///     fn barrier(&self, _finger: usize, p: &Point3, _n: &Unit<Vector3>) -> BarrierMagnitudes {
///         BarrierMagnitudes { collision: hyperbolic_barrier(p.z, 0.01, 1e-3), ..BarrierMagnitudes::ZERO }
///     }
/// }
/// let b = Table.barrier(0, &Point3::new(0.0, 0.0, 0.005), &Vector3::z_axis());
/// assert!((b.collision - 1e-3 * (1.0 / 0.005 - 1.0 / 0.01)).abs() < 1e-15);
/// ```
pub trait KinematicBarrier: Send + Sync {
    /// The barrier magnitudes for finger `finger` at `point` with outward normal `normal`.
    fn barrier(&self, finger: usize, point: &Point3, normal: &Unit<Vector3>) -> BarrierMagnitudes;
}

/// No kinematic barrier: every magnitude is zero (a free-floating fingertip).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoBarrier;

impl KinematicBarrier for NoBarrier {
    fn barrier(&self, _: usize, _: &Point3, _: &Unit<Vector3>) -> BarrierMagnitudes {
        BarrierMagnitudes::ZERO
    }
}

/// The hyperbolic barrier profile of Sec. 3.4.2 ("zero far from the limit and growing
/// hyperbolically near it"):
///
/// ```text
/// b(d) = gain · (1/d − 1/d₀)   for 0 < d < d₀,
///        0                      for d ≥ d₀,
///        +∞                     for d ≤ 0 (at or past the limit) or d = NaN.
/// ```
///
/// `distance` `d` is the distance to the limit in any unit (m to a collision, rad to a joint
/// limit, a manipulability margin, …), `activation` `d₀ > 0` the distance below which the
/// barrier acts, in the same unit, and `gain` ≥ 0 the scale (N·unit). The profile is
/// continuous at `d₀` (value 0) and monotonically decreasing in `d`. A NaN distance is
/// treated as unreachable (`+∞`), the conservative choice. This function does not validate
/// `activation` and `gain`; [`HyperbolicBarrier::new`] does.
///
/// ```
/// use grasp_quality::hyperbolic_barrier;
/// assert_eq!(hyperbolic_barrier(0.02, 0.01, 2.0), 0.0);
/// assert!((hyperbolic_barrier(0.005, 0.01, 2.0) - 200.0).abs() < 1e-12);
/// assert_eq!(hyperbolic_barrier(0.0, 0.01, 2.0), f64::INFINITY);
/// ```
pub fn hyperbolic_barrier(distance: f64, activation: f64, gain: f64) -> f64 {
    if distance.is_nan() || distance <= 0.0 {
        f64::INFINITY
    } else if distance >= activation {
        0.0
    } else {
        gain * (1.0 / distance - 1.0 / activation)
    }
}

/// A validated [`hyperbolic_barrier`] profile: activation distance `d₀` and gain.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HyperbolicBarrier {
    /// Activation distance `d₀ > 0` (the unit of the distances it is evaluated at).
    pub activation: f64,
    /// Gain ≥ 0 (N · unit of distance).
    pub gain: f64,
}

impl HyperbolicBarrier {
    /// A profile; errors unless `activation` is finite and `> 0` and `gain` finite and `≥ 0`.
    pub fn new(activation: f64, gain: f64) -> Result<Self, QualityError> {
        if !activation.is_finite() || activation <= 0.0 {
            return Err(QualityError::InvalidParameter {
                name: "activation",
                value: activation,
                expected: "finite and > 0",
            });
        }
        if !gain.is_finite() || gain < 0.0 {
            return Err(QualityError::InvalidParameter {
                name: "gain",
                value: gain,
                expected: "finite and >= 0",
            });
        }
        Ok(Self { activation, gain })
    }

    /// The barrier value at `distance` (see [`hyperbolic_barrier`]).
    pub fn value(&self, distance: f64) -> f64 {
        hyperbolic_barrier(distance, self.activation, self.gain)
    }
}
