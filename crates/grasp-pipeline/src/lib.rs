//! # grasp-pipeline
//!
//! The thin composition layer of floatgrasp: it wires the stages (vision → preshape → recon
//! ⇒ planner → trajectories) together. It is the only crate that spawns long-lived stage
//! threads or knows crossbeam channels (docs/architecture.md). The `grasp` command-line tool
//! lives in `grasp-cli`, the reports and pictures in `grasp-reports`, the benchmark report in
//! `grasp-bench`.
//!
//! The library composes the stages — [`visual_preshape`], [`visual_reconstruction`],
//! [`visual_grasp`] (parallel or serial, accepted or refused by [`accept_grasp`]) — over the
//! threaded machinery of the parallel approach (Sec. 3.1): a [`StageRunner`] puts each
//! [`Stage`] on its own thread over bounded channels, with a shared [`Cancellation`],
//! first-failure reporting by stage name and [`StageTimings`]; [`snapshot_link`] connects
//! recon and planner free-running or lock-step.
//!
//! ```
//! use grasp_pipeline::hand_model::{Hand, HandOptions};
//! use grasp_pipeline::{VisualGraspParams, vision, visual_grasp};
//! let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
//! let mesh = triangle_mesh::bottle_like_mesh(48, 48).unwrap(); // standing on the table z = 0
//! let grasp = visual_grasp(&mesh, 0.0, &hand, &VisualGraspParams::default()).unwrap();
//! assert!(grasp.acceptance.is_ok(), "{}", grasp.acceptance.summary());
//! assert_eq!(grasp.contacts.len(), 3);
//! ```

mod cancellation;
mod error;
mod grasp_acceptance;
mod progress;
mod snapshot_feed;
mod stage;
mod stage_runner;
mod stage_timings;
mod visual_grasp;
mod visual_preshape;
mod visual_reconstruction;

pub use cancellation::Cancellation;
pub use error::PipelineError;
pub use grasp_acceptance::{
    AcceptanceChecks, AcceptanceParams, GraspAcceptance, GraspStatus, ReasonCode, RejectReason,
    accept_grasp,
};
/// The trajectories of a planned grasp (the planner's: re-exported where it always was).
pub use grasp_planner::grasp_trajectory;
pub use progress::{PROGRESS_TARGET, report_progress};
pub use snapshot_feed::{
    FeedMode, FeedPoll, FeedStats, SnapshotFeed, SnapshotPublisher, snapshot_link,
};
pub use stage::Stage;
pub use stage_runner::{Receiver, RunInfo, Sender, StageContext, StageRunner, stage_channel};
pub use stage_timings::{StageSpan, StageTimings};
pub use visual_grasp::{
    FailureFallback, FallbackUse, GraspApproach, GraspIterations, IndexRefinement, PlannerRule,
    SecondClimb, VisualGrasp, VisualGraspParams, visual_grasp, visual_grasp_from_acquisition,
};
pub use visual_preshape::{
    Acquisition, CameraIntrinsics, MIN_OBJECT_SIZE, PreshapeTimings, ViewSegmentation,
    VisualPreshape, VisualPreshapeParams, acquire_views, acquisition_from_views, check_object_fits,
    preshape_from_acquisition, preshape_from_silhouettes, segment_views, visual_preshape,
};
pub use visual_reconstruction::{
    ReconstructionTimings, VisualReconstruction, VisualReconstructionParams,
    reconstruction_from_preshape, visual_reconstruction, wrapped_reconstruction,
};

/// The stage crates, re-exported by the facade (the only crate allowed to).
pub use {
    clik, clik_scenarios, contact_kinematics, grasp_core, grasp_planner, grasp_quality, hand_model,
    preshape, recon, triangle_mesh, vision,
};
