//! The crate's error type.

/// Errors of `grasp-quality`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum QualityError {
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
    /// A field of a quality request (or an argument built from one) is invalid; `field` is
    /// its JSON path, e.g. `contacts[2].normal`.
    #[error("invalid input `{field}`: {reason}")]
    InvalidInput {
        /// JSON path of the offending field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The geometry is too degenerate for the requested quantity (e.g. every contact at the
    /// centre, so the torque scale 1/ρ is undefined).
    #[error("degenerate grasp: {reason}")]
    Degenerate {
        /// Why.
        reason: String,
    },
    /// The grasp-force optimisation has no solution: no contact forces inside the friction
    /// cones balance the external wrench.
    #[error("infeasible grasp-force problem: {status}")]
    Infeasible {
        /// The solver's status.
        status: String,
    },
    /// The conic solver failed (setup error, iteration limit, numerical trouble).
    #[error("conic solver failed: {status}")]
    Solver {
        /// The solver's status or setup error.
        status: String,
    },
    /// Reading or writing a batch stream failed.
    #[error("batch i/o: {0}")]
    Io(#[from] std::io::Error),
    /// A request was not valid JSON for the contract of docs/conventions.md, File contracts.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    /// Mirtich–Canny index exactly 3).
    #[error("{found} contacts given, at least {min} needed: {why}")]
    TooFewContacts {
        /// How many were given.
        found: usize,
        /// How many are needed.
        min: usize,
        /// Why, in words.
        why: &'static str,
    },
    /// Two parallel input arrays (e.g. positions and normals) differ in length.
    #[error("{what}: expected {expected} entries, found {found}")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A computed measure came out NaN or infinite (an input at the edge of `f64`'s range):
    /// reported as an error, never as a JSON `null`.
    #[error(
        "the {measure} came out non-finite ({value}): the input is beyond the range the measures are computed in"
    )]
    NonFiniteResult {
        /// The measure (`q1_min_singular_value`, …).
        measure: &'static str,
        /// The value.
        value: f64,
    },
    /// A coordinate of an input point or vector was NaN or infinite.
    #[error("{what} {index} has a non-finite coordinate {value}")]
    NonFinite {
        /// Which input (e.g. `"contact position"`).
        what: &'static str,
        /// The index of the offending entry (0 for a single value such as the centre of mass).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// [`crate::GEOMETRY_TOLERANCE`]).
    #[error("contacts {first} and {second} coincide")]
    CoincidentContacts {
        /// The first contact's index.
        first: usize,
        /// The second contact's index.
        second: usize,
    },
    /// equilateral and area terms of eq. (3.2) are undefined.
    #[error("contact {finger} projects onto the projected centre of mass: direction undefined")]
    ContactAtCenterOfMass {
        /// The finger's index.
        finger: usize,
    },
    /// A [`crate::KinematicBarrier`] returned a NaN or negative magnitude.
    #[error(
        "barrier of finger {finger} at contour point {neighbour} is {value}: expected >= 0 or +inf"
    )]
    InvalidBarrier {
        /// The finger's index.
        finger: usize,
        /// The contour point's index.
        neighbour: usize,
        /// The offending magnitude.
        value: f64,
    },
    /// the plane (needed by the EEGI and the prism) has no direction.
    #[error("the normal of contact {contact} is perpendicular to the grip plane")]
    ProjectedNormalUndefined {
        /// The contact's index.
        contact: usize,
    },
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}
