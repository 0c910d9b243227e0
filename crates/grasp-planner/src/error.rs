//! The crate's error type.

/// Errors of `grasp-planner`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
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
    /// More fingers were requested than the hand (or the planner) has.
    #[error("{requested} fingers requested but only {available} are available")]
    FingerCount {
        /// Fingers requested.
        requested: usize,
        /// Fingers available.
        available: usize,
    },
    /// A finger was listed twice.
    #[error("finger {finger} is listed twice")]
    RepeatedFinger {
        /// Hand finger index.
        finger: usize,
    },
    /// Two lists that must match in length do not.
    #[error("{what}: expected {expected}, found {found}")]
    LengthMismatch {
        /// What was compared.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A non-finite number where a finite one is required.
    #[error("non-finite {what}")]
    NonFinite {
        /// What was non-finite.
        what: &'static str,
    },
    /// The surface has too few points, or its size changed between snapshots (targets are
    /// carried over by reticulum index).
    #[error("surface snapshot unusable: {reason}")]
    Surface {
        /// Why.
        reason: String,
    },
    /// No configuration of the hand reaches a grasp on this object (too big or too small for
    /// the hand, or out of reach of every palm placement tried).
    #[error(
        "no reachable configuration: {reason} (best fingertip residual {best_residual_m:.4} m)"
    )]
    Unreachable {
        /// Why, in words.
        reason: String,
        /// The smallest worst-finger residual found (m).
        best_residual_m: f64,
    },
    /// The global search found no admissible candidate for an index.
    #[error("no admissible candidate for {index}: {reason}")]
    NoCandidate {
        /// Which index.
        index: String,
        /// Why.
        reason: String,
    },
    /// An exhaustive search's candidate set is larger than its limit.
    #[error(
        "the search has more than {limit} candidates (at least {tuples}); raise the limit or constrain the set"
    )]
    SearchTooLarge {
        /// Candidates counted when the limit was passed.
        tuples: usize,
        /// The limit.
        limit: usize,
    },
    /// An error of the hand model.
    #[error(transparent)]
    Hand(#[from] hand_model::HandError),
    /// An error of the quality measures.
    #[error(transparent)]
    Quality(#[from] grasp_quality::QualityError),
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
    /// A finger was given no intermediate targets.
    #[error("finger `{finger}` has no targets (the last target is the final contact)")]
    EmptyTargets {
        /// The finger's name.
        finger: String,
    },
    /// Two target sequences name the same finger.
    #[error("finger `{finger}` has two target sequences")]
    DuplicateFinger {
        /// The finger's name.
        finger: String,
    },
    /// A target point or normal is non-finite, or the normal has (near) zero length.
    #[error("finger `{finger}`, target {index}: {reason}")]
    InvalidTarget {
        /// The finger's name.
        finger: String,
        /// Index of the target in the finger's sequence.
        index: usize,
        /// What is wrong, in words.
        reason: &'static str,
    },
    /// The fingertip IK could not track the fingertip path.
    #[error(
        "fingertip IK failed for finger `{finger}` at t = {time:.4} s: residual {residual:.3e} m > {tolerance:.1e} m (target unreachable from the palm pose)"
    )]
    IkFailed {
        /// The finger's name.
        finger: String,
        /// Time from the start of the trajectory (s).
        time: f64,
        /// Distance (m) between the path point and the best fingertip position found.
        residual: f64,
        /// The accepted residual (m).
        tolerance: f64,
    },
    /// A finger comes closer than the admitted clearance to another finger or the palm.
    #[error(
        "finger `{finger}` collides with {other} at t = {time:.4} s (distance {distance:.3e} m ≤ clearance {clearance:.1e} m)"
    )]
    Collision {
        /// The finger's name.
        finger: String,
        /// `"palm"` or `"finger \`name\`"`.
        other: String,
        /// Time from the start of the trajectory (s).
        time: f64,
        /// The distance found (m).
        distance: f64,
        /// The admitted clearance (m).
        clearance: f64,
    },
    /// Writing an export failed.
    #[error("cannot write the trajectory: {source}")]
    Io {
        /// The I/O error.
        #[from]
        source: std::io::Error,
    },
    /// Serialising or parsing trajectory JSON failed.
    #[error("trajectory JSON: {source}")]
    Json {
        /// The serde_json error.
        #[from]
        source: serde_json::Error,
    },
}
