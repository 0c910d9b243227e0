//! The crate's error type, [`ReconError`].

/// Errors of `recon`. Non-convergence is **not** an error: it is reported by
/// [`crate::ReconInfo::converged`] and [`crate::StopReason`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReconError {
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
    /// The requested number of reticulum points `n_s` is too small or absurdly large.
    #[error("n_s = {requested} points is out of range [{min}, {max}]")]
    PointCount {
        /// The requested `n_s`.
        requested: usize,
        /// Smallest admissible `n_s`.
        min: usize,
        /// Largest admissible `n_s`.
        max: usize,
    },
    /// A user-given time step exceeds the integrator's stability bound.
    #[error("time step dt = {dt} s exceeds the stability bound {bound} s")]
    UnstableTimeStep {
        /// The requested step (s).
        dt: f64,
        /// The bound `sqrt(m / (k λ̂))` (s), see [`crate::spring_stable_time_step`].
        bound: f64,
    },
    /// The estimated centroid (world frame, m) is not inside the visual hull, while the hull
    /// contains something: the attraction force would pull the surface out of the object.
    #[error(
        "centroid ({x}, {y}, {z}) m is outside the visual hull: the reticulum shrinks toward \
         the object's centre, so an object with a hole through its middle (a ring, a torus) \
         or made of separate pieces cannot be reconstructed as one closed surface"
    )]
    CentroidOutsideHull {
        /// World x (m).
        x: f64,
        /// World y (m).
        y: f64,
        /// World z (m).
        z: f64,
    },
    /// The hull oracle reported nothing inside: neither the centroid nor any of `probes`
    /// sample points inside the initial ellipsoid.
    #[error("the visual hull is empty: 0 of {probes} probes inside")]
    EmptyHull {
        /// How many points were probed.
        probes: usize,
    },
    /// Some initial reticulum points already lie inside the hull: the ellipsoid does not
    /// wrap the object (only with [`crate::ReconParams::reject_initially_inside`]).
    #[error(
        "the initial ellipsoid does not wrap the object: {inside} of {total} points start inside the hull"
    )]
    EllipsoidNotWrapping {
        /// Points inside the hull at the start.
        inside: usize,
        /// All points.
        total: usize,
    },
    /// Writing a mesh file failed.
    #[error("writing {format}: {source}")]
    Io {
        /// `"PLY"` or `"OBJ"`.
        format: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A surface file could not be read or does not hold a reticulum.
    #[error("reading the surface {}: {message}", path.display())]
    SurfaceFile {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A surface-accuracy or hull-carving computation could not run (empty or degenerate
    /// input, a non-positive voxel).
    #[error("surface accuracy: {message}")]
    Accuracy {
        /// What is wrong.
        message: String,
    },
    /// The implicit springs' system matrix could not be factored (it is symmetric positive
    /// definite for positive mass, so this means non-finite parameters slipped through).
    #[error("implicit springs: {message}")]
    SpringFactorisation {
        /// What failed.
        message: String,
    },
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), ReconError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ReconError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}
