//! # grasp-planner
//!
//! Thesis Sec. 3.4–3.6: the **local planner** whose fingertips float at δ_f above the
//! shrinking surface, pushed by the force field of eq. (3.2) (or driven by any
//! [`GraspQualityIndex`](grasp_core::GraspQualityIndex)) until a local optimum, snapshot after
//! snapshot; the **kinematic barriers** and reachability from the hand model; the **global
//! serial planner** it is compared with (Table 3.1); and the **trajectories** (via points,
//! spatial low-pass filter, δ_f offset, final approach along the normal).
//!
//! The palm pose is not planned by the thesis (an arm carries the hand): floatgrasp places it
//! by a rigid least-squares fit of the fingertips to their targets alternated with
//! fingertip IK ([`place_palm`]).
//!
//! ```
//! use grasp_planner::rigid_fit;
//! use grasp_core::{Isometry3, Point3, Vector3};
//! let truth = Isometry3::new(Vector3::new(0.1, 0.0, 0.2), Vector3::new(0.0, 0.0, 0.5));
//! let src = [Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
//! let dst: Vec<Point3> = src.iter().map(|p| truth * p).collect();
//! let fit = rigid_fit(&src, &dst, &[1.0; 3]).unwrap();
//! assert!((fit.translation.vector - truth.translation.vector).norm() < 1e-12);
//! ```

mod contour;
mod error;
mod executable_grasp_index;
mod fixed_palm_search;
mod global_planner;
mod grip_centred_index;
mod hand_reach;
mod idle_finger_posture;
mod local_planner;
mod palm_placement;
mod sub_grid_refinement;
mod table_quality;
pub mod trajectory;

pub use contour::{contour_of, rings_of};
pub use error::PlannerError;
pub use executable_grasp_index::ExecutableGraspIndex;
pub use fixed_palm_search::{
    FixedPalmOptimum, FixedPalmSearch, FixedPalmSearchParams, fixed_palm_search,
};
pub use global_planner::{
    CandidateCheck, GlobalGrasp, GlobalPlannerParams, GlobalSearchInfo, PlaneFamily, global_search,
    hemisphere_directions, planar_candidates,
};
pub use grip_centred_index::GripCentredIndex;
pub use hand_reach::{HandReach, HandReachParams, ReachCandidate, tip_radius, touching_point};
pub use idle_finger_posture::{IdleFingerParams, IdleFingerPosture, hold_idle_fingers};
pub use local_planner::{
    FinalPass, IndexMoves, IteratedSearchInfo, IteratedSearchParams, LevelClimb, LocalGrasp,
    LocalPlanner, LocalPlannerParams, LocalRule, PairMoves, PalmFollowing, SnapshotInfo,
    SnapshotStop, TargetVisit, best_fingers_near, better_climb, climb_level_starts, plane_basis,
};
pub use palm_placement::{
    PalmPlacement, PalmPlacementParams, TABLE_CLEARANCE, place_palm, plane_normal_toward,
    polygon_order, rigid_fit,
};
pub use sub_grid_refinement::{
    SubGridGrasp, SubGridInfo, SubGridParams, SubGridStop, refine_force_field,
};
pub use table_quality::{
    ConventionIndex, TABLE_FRICTION, TableConvention, TableIndex, TableQuality, table_quality,
    table_quality_under,
};
pub use trajectory::{
    FingerTargets, HandTrajectory, SurfaceTarget, TrajectoryInfo, TrajectoryParams,
    grasp_trajectory, plan_trajectory, with_final_contacts,
};
