//! # grasp-pipeline
//!
//! The thin facade of floatgrasp: it wires the stages (vision → preshape → recon ⇒ planner →
//! trajectories → CLIK) together and backs the `grasp` command-line tool. It is the only
//! crate that spawns long-lived stage threads or knows crossbeam channels, and the only one
//! whose binary prints to stdout (design.md §2).
//!
//! Today it serves `grasp hand` (the JSON report of a hand's fingers, joints, limits,
//! fingertip poses and Jacobians, design.md §4) and `grasp views` (the visual preshape of
//! Sec. 3.2 on a rendered mesh: [`visual_preshape`]). The threaded pipeline arrives with its
//! issue.
//!
//! ```
//! use grasp_pipeline::{HandReport, hand_model::{Hand, HandOptions}};
//! let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
//! let report = HandReport::new(&hand, &hand.mid_configuration()).unwrap();
//! assert_eq!(report.fingers.len(), 5);
//! assert_eq!(report.fingers[1].jacobian.len(), 6); // six rows: linear then angular
//! ```

mod error;
mod hand_report;
mod hull_carving;
mod preshape_pictures;
mod reconstruction_pictures;
mod surface_accuracy;
mod visual_preshape;
mod visual_reconstruction;

pub use error::PipelineError;
pub use hand_report::{FingerReport, HandReport};
pub use hull_carving::{CarvedHull, carve_hull, nearest_point_distances};
pub use preshape_pictures::{ellipsoid_overlay, silhouette_picture};
pub use reconstruction_pictures::reticulum_picture;
pub use surface_accuracy::{
    SurfaceAccuracy, point_to_mesh_distances, sample_surface, surface_accuracy,
};
pub use visual_preshape::{
    CameraIntrinsics, PreshapeTimings, ViewSummary, VisualPreshape, VisualPreshapeParams,
    fraction_inside, preshape_from_silhouettes, visual_preshape,
};
pub use visual_reconstruction::{
    ReconstructionTimings, VisualReconstruction, VisualReconstructionParams, visual_reconstruction,
    wrapped_reconstruction,
};

/// The stage crates, re-exported by the facade (the only crate allowed to).
pub use {grasp_core, hand_model, preshape, recon, vision};
