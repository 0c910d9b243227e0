//! # grasp-pipeline
//!
//! The thin facade of floatgrasp: it wires the stages (vision → preshape → recon ⇒ planner →
//! trajectories → CLIK) together and backs the `grasp` command-line tool. It is the only
//! crate that spawns long-lived stage threads or knows crossbeam channels, and the only one
//! whose binary prints to stdout (docs/architecture.md).
//!
//! The library composes the stages — [`visual_preshape`], [`visual_reconstruction`],
//! [`visual_grasp`] (parallel or serial, accepted or refused by [`accept_grasp`]) — over the
//! threaded machinery of the parallel approach (Sec. 3.1): a [`StageRunner`] puts each
//! [`Stage`] on its own thread over bounded channels, with a shared [`Cancellation`],
//! first-failure reporting by stage name and [`StageTimings`]; [`snapshot_link`] connects
//! recon and planner free-running or lock-step. The binary is the `grasp` tool: `run`,
//! `plan`, `views`, `reconstruct`, `quality`, `manipulate`, `hand` (the JSON contracts are
//! in docs/conventions.md).
//!
//! ```
//! use grasp_pipeline::{HandReport, hand_model::{Hand, HandOptions}};
//! let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
//! let report = HandReport::new(&hand, &hand.mid_configuration()).unwrap();
//! assert_eq!(report.fingers.len(), 5);
//! assert_eq!(report.fingers[1].jacobian.len(), 6); // six rows: linear then angular
//! ```

mod bench_report;
mod cancellation;
mod default_scene;
mod error;
mod grasp_acceptance;
mod grasp_picture;
mod hand_report;
mod hull_carving;
mod manipulation_report;
mod plots;
mod preshape_pictures;
mod reconstruction_pictures;
mod snapshot_feed;
mod stage;
mod stage_runner;
mod stage_timings;
mod surface_accuracy;
mod unseen_objects;
mod visual_grasp;
mod visual_preshape;
mod visual_reconstruction;

pub use bench_report::{
    BenchOptions, INDEX_DRIVEN_RINGS, bench_report, egg_mesh, rounded_prism_mesh,
};
pub use cancellation::Cancellation;
pub use default_scene::bottle_like_mesh;
pub use error::PipelineError;
pub use grasp_acceptance::{
    AcceptanceChecks, AcceptanceParams, GraspAcceptance, GraspStatus, ReasonCode, RejectReason,
    accept_grasp,
};
pub use grasp_picture::grasp_picture;
pub use hand_report::{FingerReport, HandReport};
pub use hull_carving::{CarvedHull, MAX_HULL_VOXELS, carve_hull, nearest_point_distances};
pub use manipulation_report::{
    ManipulationReport, ManipulationScenario, ManipulationSummary, run_manipulation,
    write_hand_scenario, write_planar_bimanual, write_planar_bimanual_plots,
};
pub use plots::{LinePlot, PlotSeries};
pub use preshape_pictures::{ellipsoid_overlay, silhouette_picture};
pub use reconstruction_pictures::reticulum_picture;
pub use snapshot_feed::{
    FeedMode, FeedPoll, FeedStats, SnapshotFeed, SnapshotPublisher, snapshot_link,
};
pub use stage::Stage;
pub use stage_runner::{Receiver, RunInfo, Sender, StageContext, StageRunner, stage_channel};
pub use stage_timings::{StageSpan, StageTimings};
pub use surface_accuracy::{
    SurfaceAccuracy, point_to_mesh_distances, sample_surface, surface_accuracy,
};
pub use unseen_objects::{
    UNSEEN_SIZE, UnseenObject, UnseenRun, procedural_shapes, unseen_object_set,
    unseen_objects_benchmark,
};
pub use visual_grasp::{
    GraspApproach, GraspIterations, IndexRefinement, PlannerRule, SecondClimb, VisualGrasp,
    VisualGraspParams, grasp_trajectory, visual_grasp,
};
pub use visual_preshape::{
    Acquisition, CameraIntrinsics, MIN_OBJECT_SIZE, PreshapeTimings, ViewSummary, VisualPreshape,
    VisualPreshapeParams, acquire_views, check_object_fits, fraction_inside,
    preshape_from_silhouettes, segment_views, visual_preshape,
};
pub use visual_reconstruction::{
    ReconstructionTimings, VisualReconstruction, VisualReconstructionParams, visual_reconstruction,
    wrapped_reconstruction,
};

/// The stage crates, re-exported by the facade (the only crate allowed to).
pub use {
    clik, contact_kinematics, grasp_core, grasp_planner, grasp_quality, hand_model, preshape,
    recon, vision,
};
