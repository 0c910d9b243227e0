//! The crate's error type.

/// Errors of the pipeline facade.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A mesh could not be loaded or used.
    #[error(transparent)]
    Mesh(#[from] triangle_mesh::MeshError),
    /// The vision stage failed.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The reconstruction failed.
    #[error(transparent)]
    Recon(#[from] recon::ReconError),
    /// The preshape failed.
    #[error(transparent)]
    Preshape(#[from] preshape::PreshapeError),
    /// A hand could not be loaded or queried.
    #[error(transparent)]
    Hand(#[from] hand_model::HandError),
    /// Planning (local, global, trajectories) failed.
    #[error(transparent)]
    Planner(#[from] grasp_planner::PlannerError),
    /// A quality measure failed.
    #[error(transparent)]
    Quality(#[from] grasp_quality::QualityError),
    /// A CLIK scenario failed.
    #[error(transparent)]
    Clik(#[from] clik::ClikError),
    /// A manipulation scenario failed.
    #[error(transparent)]
    Scenario(#[from] clik_scenarios::ScenarioError),
    /// An invariant of the pipeline's own wiring broke (a stage ended without its output, a
    /// helper thread panicked): a bug to report, not a bad input.
    #[error("internal error (please report): {what}")]
    Internal {
        /// What went wrong.
        what: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: std::path::PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The command line asks for something impossible.
    #[error("{message}")]
    Usage {
        /// What is wrong.
        message: String,
    },
    /// A JSON input could not be parsed.
    #[error("{path}: invalid JSON: {message}")]
    Json {
        /// The path.
        path: std::path::PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A stage of a threaded run failed (the first failure of the run; see
    /// [`StageRunner`](crate::StageRunner)).
    #[error("{stage} stage: {source}")]
    Stage {
        /// The stage that failed.
        stage: crate::Stage,
        /// Its error.
        #[source]
        source: Box<PipelineError>,
    },
    /// A stage of a threaded run panicked.
    #[error("{stage} stage panicked: {message}")]
    StagePanicked {
        /// The stage that panicked.
        stage: crate::Stage,
        /// The panic message.
        message: String,
    },
    /// A stage's thread could not be started.
    #[error("{stage} stage: cannot spawn its thread: {source}")]
    StageSpawn {
        /// The stage.
        stage: crate::Stage,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The run was cancelled (by the user, or because another stage failed).
    #[error("the run was cancelled")]
    Cancelled,
    /// A neighbouring stage closed its end of a channel while this one still sent to it.
    #[error("a downstream stage hung up")]
    Disconnected,
    /// A set of stages that cannot run (none, or one stage twice).
    #[error("invalid pipeline: {message}")]
    InvalidPipeline {
        /// What is wrong.
        message: String,
    },
}
