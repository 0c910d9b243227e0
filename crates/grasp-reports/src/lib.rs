//! # grasp-reports
//!
//! floatgrasp's results as files, for the `grasp` command-line tool (`grasp-cli`) and the
//! benchmark report (`grasp-bench`): the only library crate that draws (image, imageproc,
//! plotters; docs/architecture.md).
//!
//! - [`pictures`]: the stages drawn over a camera view — silhouettes with their bounding
//!   boxes and the preshaped ellipsoid (Fig. 3.4), the reticulum while it shrinks
//!   (Fig. 3.10), a planned grasp with the floating points the fingertips visited
//!   (Fig. 3.11);
//! - [`LinePlot`]: time-series PNG plots (Figs. 4.5–4.7);
//! - [`scene_glb`]: a planned grasp as a glTF 2.0 binary scene (`scene.glb`: surface,
//!   floating points, paths, contacts, the hand at its final configuration);
//! - [`HandReport`]: the `grasp hand` JSON report (docs/conventions.md, File contracts);
//! - [`run_manipulation`]: a Chapter 4 manipulation scenario run and written as
//!   `history.csv`, `summary.json` and plots;
//! - [`manipulate_planned_grasp`]: the hand of a planned grasp ([`PlannedGraspFolder`], a
//!   `grasp plan` output) moving the reconstructed object (`grasp manipulate --grasp`),
//!   written by [`write_held_manipulation`];
//! - [`plan_object`]: one object's grasp planned and written as its folder (`grasp.json`
//!   with its `status`, trajectories, `surface.ply`, `grasp.png`, `scene.glb`;
//!   [`write_grasp`]), from an [`ObjectGraspRequest`] — a `grasp plan --object` call or one
//!   line of a dataset manifest — after the checks that fail fast ([`check_fingers`],
//!   [`check_points`], [`check_writable`]).
//!
//! ```
//! use grasp_reports::HandReport;
//! use hand_model::{Hand, HandOptions};
//! let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
//! let report = HandReport::new(&hand, &hand.mid_configuration()).unwrap();
//! assert_eq!(report.fingers.len(), 5);
//! assert_eq!(report.fingers[1].jacobian.len(), 6); // six rows: linear then angular
//! ```

mod grasp_scene;
mod hand_report;
mod held_manipulation;
mod held_manipulation_files;
mod manipulation_report;
mod manipulation_task;
mod object_grasp_request;
mod oblique_camera;
pub mod pictures;
mod plan_checks;
mod planned_grasp_files;
mod planned_grasp_folder;
mod planned_hold;
mod plots;
mod reconstruction_files;
mod report_files;

pub use grasp_scene::{
    CONTACT_NORMAL_LENGTH, GraspScene, ROOT_NODE, SceneError, SceneFinger, SceneMotion, scene_glb,
    write_scene_glb,
};
pub use hand_report::{FingerReport, HandReport};
pub use held_manipulation::{
    ContactPatchEntry, HeldManipulation, HeldManipulationFile, HeldManipulationParams,
    HeldManipulationSummary, ManipulationLimits, ManipulationReason, ManipulationSample,
    ManipulationScene, manipulate_planned_grasp,
};
pub use held_manipulation_files::{manipulation_joint_trajectory, write_held_manipulation};
pub use manipulation_report::{
    ManipulationReport, ManipulationScenario, ManipulationSummary, run_manipulation,
    write_hand_scenario, write_planar_bimanual, write_planar_bimanual_plots,
};
pub use manipulation_task::ManipulationTask;
pub use object_grasp_request::{
    ApproachKind, FeedKind, ObjectGraspRequest, grasp_approach, grip_tolerance, plan_object,
};
pub use oblique_camera::{oblique_photo, oblique_view, oblique_view_framing};
pub use pictures::{
    GraspAnnotations, SCALE_BAR_M, annotate_grasp_picture, caption_picture, ellipsoid_overlay,
    grasp_picture, reticulum_picture, silhouette_picture,
};
pub use plan_checks::{
    check_fingers, check_kcm, check_points, check_writable, load_hand, load_object,
};
pub use planned_grasp_files::{
    ContactEntry, GraspFile, GraspSource, PlannedEntry, QualityEntry, ReasonEntry, write_grasp,
};
pub use planned_grasp_folder::PlannedGraspFolder;
pub use planned_hold::{HoldContacts, PlannedHold, PlannedHoldError};
pub use plots::{LineDash, LinePlot, PlotSeries};
pub use reconstruction_files::{
    ReconstructionFile, ReconstructionRequest, check_hull_voxel, check_view_count, hull_box_side,
    write_reconstruction, write_reconstruction_files,
};
pub use report_files::{compact_json, create_file, io_err, pretty_json, save_png, write_text};
