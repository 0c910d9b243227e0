//! The reconstruction's parameters, [`ReconParams`], with the thesis' defaults (Sec. 3.3).

use std::time::Duration;

use crate::error::{ReconError, positive};
use crate::implicit_springs::SpringIntegration;
use crate::reticulum::Reticulum;

/// Parameters of the elastic reticulum (thesis Sec. 3.3). SI units.
///
/// The physical defaults are the thesis' experiment values: `n_s = 1500`, `m = 1e-3 kg`,
/// `k = 0.3e-3 N/m`, `b = 0.09e-3 N s/m`, `F_a = 5 N`. The numerical ones (time step,
/// displacement cap, tolerances, caps) are this crate's; the thesis does not give them.
#[derive(Debug, Clone, PartialEq)]
pub struct ReconParams {
    /// Requested number of points `n_s` (default 1500). The reticulum has
    /// `n = round(√(n_s − 2))` parallels and meridians plus two poles, i.e. `n² + 2` points
    /// (1523 for 1500); the real count is reported in [`crate::ReconInfo::points`].
    /// Admissible: `10 ..= 10_000_000`.
    pub n_points: usize,
    /// Point mass `m` (kg, default 1e-3).
    pub mass: f64,
    /// Spring stiffness `k` (N/m, default 0.3e-3).
    pub stiffness: f64,
    /// Spatial damper `b` (N s/m, default 0.09e-3).
    pub damping: f64,
    /// Attraction force magnitude `F_a` (N, default 5).
    pub attraction: f64,
    /// Reversal factor `ε ∈ (0, 1)` of the α sequence `α ← −ε α` (default 0.5: every
    /// crossing halves and reverses the force, a bisection in force).
    pub epsilon: f64,
    /// Fraction `r ∈ [0, 1)` of its velocity a point keeps when it crosses the hull
    /// boundary (default 0: the velocity is reset). Not in the thesis; see
    /// [`crate::AlphaSequence`] for why it is needed and why `r² < ε` is required.
    pub crossing_restitution: f64,
    /// Time step (s). `None` (default) chooses
    /// `dt = min(spring bound, sqrt(max_step · m / F_a))`, see [`crate::Integrator`].
    /// A given step must satisfy the spring stability bound.
    pub dt: Option<f64>,
    /// Per-step displacement cap as a fraction of the mean initial spring length
    /// (default 0.25, ≈ 2 mm for n_s = 1500 on a 7 cm sphere), so that no point can jump
    /// across a thin part of the hull in one step: a part thinner than this along a
    /// point's path may be missed.
    pub max_step_fraction: f64,
    /// Floor of `|α|` and equilibrium threshold (default 1e-3): `|α|` stops shrinking at
    /// `alpha_tol` (see [`crate::AlphaSequence`]) and equilibrium needs every
    /// `|α_i| ≤ alpha_tol` (≥ 10 crossings for ε = 0.5). The residual force
    /// `alpha_tol · F_a` must exceed the springs' inward pull `≈ k h² · 2/R` for the surface
    /// to stay on the hull (5 mN against 0.8 µN for the thesis' values).
    pub alpha_tol: f64,
    /// Equilibrium: every speed `≤ speed_tol_fraction · v_max`, with `v_max` the speed cap
    /// (default 0.01).
    pub speed_tol_fraction: f64,
    /// Iteration cap (default 20 000); reaching it ends the run with
    /// [`crate::StopReason::IterationCap`].
    pub max_iterations: usize,
    /// Wall-time cap (default 10 s; `None` = none); reaching it ends the run with
    /// [`crate::StopReason::TimeCap`].
    pub max_time: Option<Duration>,
    /// Publish a snapshot every this many steps (default 10; 0 = only at the end).
    pub snapshot_every: usize,
    /// How the springs and the damper are integrated (default
    /// [`SpringIntegration::Explicit`]; [`SpringIntegration::Implicit`] factors the
    /// implicit system once with faer's sparse Cholesky and measures slower, see
    /// [`crate::ImplicitSprings`] for why).
    pub spring_integration: SpringIntegration,
    /// Whether initial points already inside the hull are an error
    /// ([`ReconError::EllipsoidNotWrapping`], default `true`). If `false` they are counted
    /// in [`crate::ReconInfo::initially_inside`], a warning is logged, and they start with
    /// `α = −1` (pushed outward) so that they too converge onto the boundary.
    pub reject_initially_inside: bool,
}

impl Default for ReconParams {
    fn default() -> Self {
        Self {
            n_points: 1500,
            mass: 1e-3,
            stiffness: 0.3e-3,
            damping: 0.09e-3,
            attraction: 5.0,
            epsilon: 0.5,
            crossing_restitution: 0.0,
            dt: None,
            max_step_fraction: 0.25,
            alpha_tol: 1e-3,
            speed_tol_fraction: 0.01,
            max_iterations: 20_000,
            max_time: Some(Duration::from_secs(10)),
            snapshot_every: 10,
            spring_integration: SpringIntegration::Explicit,
            reject_initially_inside: true,
        }
    }
}

impl ReconParams {
    /// Checks every field's range (the point count and time-step bound are checked when
    /// the reticulum is built, as they depend on it).
    pub fn validate(&self) -> Result<(), ReconError> {
        if !(Reticulum::MIN_POINTS..=Reticulum::MAX_POINTS).contains(&self.n_points) {
            return Err(ReconError::PointCount {
                requested: self.n_points,
                min: Reticulum::MIN_POINTS,
                max: Reticulum::MAX_POINTS,
            });
        }
        positive("mass", self.mass)?;
        positive("stiffness", self.stiffness)?;
        positive("damping", self.damping)?;
        positive("attraction", self.attraction)?;
        positive("max_step_fraction", self.max_step_fraction)?;
        positive("alpha_tol", self.alpha_tol)?;
        positive("speed_tol_fraction", self.speed_tol_fraction)?;
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        if !(self.epsilon > 0.0 && self.epsilon < 1.0) {
            return Err(ReconError::InvalidParameter {
                name: "epsilon",
                value: self.epsilon,
                expected: "in (0, 1)",
            });
        }
        let r = self.crossing_restitution;
        if !(0.0..1.0).contains(&r) || r * r >= self.epsilon {
            return Err(ReconError::InvalidParameter {
                name: "crossing_restitution",
                value: r,
                expected: "in [0, 1) with r² < epsilon",
            });
        }
        Ok(())
    }
}
