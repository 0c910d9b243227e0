//! The crate's error type.

/// Errors of `contact-kinematics`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContactKinematicsError {
    /// A parameter was NaN, infinite or out of its admissible range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// The chart is singular (or undefined) at these coordinates: `∂c/∂u × ∂c/∂v` vanishes
    /// (e.g. a pole of the sphere chart) or ξ is outside the chart's domain.
    #[error("chart `{chart}` is singular or undefined at xi = ({u}, {v}): {reason}")]
    ChartSingular {
        /// The chart's name.
        chart: &'static str,
        /// First chart coordinate.
        u: f64,
        /// Second chart coordinate (0 for a planar curve).
        v: f64,
        /// Why, in words.
        reason: &'static str,
    },
    /// The XYZ Euler angles θ are at (or too close to) their singularity θ₂ = ±π/2, where
    /// `T(θ)` of eq. (4.6) loses rank.
    #[error("XYZ Euler singularity: |cos theta_2| = {cos_theta2} is below {tolerance}")]
    EulerSingular {
        /// `|cos θ₂|` at the offending configuration.
        cos_theta2: f64,
        /// The tolerance it fell below.
        tolerance: f64,
    },
    /// The fingertip is farther from the chart's surface than the closure tolerance.
    #[error("fingertip is {distance} m from the surface, beyond the tolerance {tolerance} m")]
    OffSurface {
        /// Distance from the tip to its foot point on the surface (m).
        distance: f64,
        /// The tolerance (m).
        tolerance: f64,
    },
    /// An iterative solver (the foot-point Newton iteration of the closure) did not converge.
    #[error("{what} did not converge in {iterations} iterations (residual {residual})")]
    NotConverged {
        /// Which solver.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
        /// Final residual.
        residual: f64,
    },
    /// Matrix or slice dimensions do not agree.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which quantity.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        found: usize,
    },
    /// The input geometry is degenerate (e.g. too few or collinear points for a quadric fit).
    #[error("degenerate input: {what}")]
    Degenerate {
        /// What is degenerate, in words.
        what: &'static str,
    },
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, ContactKinematicsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ContactKinematicsError::InvalidParameter {
            name,
            value,
            expected: "a finite number",
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, ContactKinematicsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ContactKinematicsError::InvalidParameter {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

/// Checks that every entry of a slice-like iterator is finite.
pub(crate) fn all_finite<'a>(
    name: &'static str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<(), ContactKinematicsError> {
    for v in values {
        finite(name, *v)?;
    }
    Ok(())
}
