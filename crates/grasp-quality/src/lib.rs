//! # grasp-quality
//!
//! The grasp matrix and the classic grasp-quality indices the thesis compares its planner
//! against (Sec. 3.6, Table 3.1), plus force closure and grasp-force optimisation:
//!
//! * [`grasp_matrix`] / [`basis_columns`]: G in 3-D (6 × k) or planar (3 × k), frictionless,
//!   hard-finger and soft-finger contacts, torques scaled by 1/ρ (docs/conventions.md, File contracts).
//! * Q1 = σ_min(G) and Q2 = √det(G Gᵀ) (Li & Sastry 1988): [`li_sastry_measures`].
//! * Q3 = Ferrari–Canny epsilon (1992), the exact distance from the origin to the nearest
//!   facet of the grasp wrench space, L1 and L∞: [`ferrari_canny`] by a best-first pruned
//!   Quickhull that refines only facets nearer than the best support value found
//!   ([`ConvexHull::nearest_facet`]); [`ferrari_canny_full_hull`] (every facet, the
//!   reference) and [`gws_volume`] build the whole hull, the crate's own Quickhull in
//!   ℝ³/ℝ⁶ ([`ConvexHull`]).
//! * Force closure, decided exactly: by counting (k ≤ dim primitive wrenches never
//!   positively span) and rank first, then the origin strictly inside the hull of the
//!   primitive wrenches ([`ConvexHull::contains_origin_strictly`], the pruned search stopped
//!   as soon as it is decided): [`force_closure`], the same verdict as the report's
//!   `force_closure` (Q3 > 0), so the two always agree. The independent clarabel LP
//!   [`force_closure_lp`] (retried once; the hull decides if it still does not converge)
//!   cross-checks it: its margin and the hull's ε are tied by proven bounds
//!   ([`closure_agreement`]).
//! * Grasp-force optimisation, minimum-norm forces in the exact friction cones (SOCP):
//!   [`optimal_grasp_forces`].
//! * The swappable [`grasp_core::GraspQualityIndex`] implementations [`MinSingularValue`],
//!   [`EllipsoidVolume`], [`FerrariCannyEpsilon`].
//! * The JSON contract of `grasp quality` ([`QualityRequest`] → [`QualityReport`]) and the
//!   batch evaluators: JSON Lines [`evaluate_batch`], a slice of requests
//!   [`evaluate_requests`]; each also for a selection of measures ([`QualityMeasures`] →
//!   [`MeasuredQuality`]: [`evaluate_batch_measures`], [`evaluate_requests_measures`]), so
//!   a dataset that needs Q1–Q3 and force closure skips the GWS volume's whole hull.
//!
//! Conventions: contacts, normals and the centre are in one frame (usually `object`);
//! normals point **out of** the object and fingers push along −normal; wrench rows are
//! `[f; s·τ]` in newtons per unit contact force, `s` the torque scale (1/m).
//!
//! ```
//! use grasp_core::{Contact, ContactModel, Point3, Vector3};
//! use grasp_quality::{
//!     GraspGeometry, PlanarFrame, QualityWorkspace, WrenchSpace, ferrari_canny,
//!     force_closure, li_sastry_measures,
//! };
//!
//! // Three hard fingers (μ = 0.5) 120° apart on the unit circle, normals radial, planar.
//! let model = ContactModel::HardFinger { friction: 0.5 };
//! let contacts: Vec<Contact> = (0..3)
//!     .map(|i| {
//!         let a = std::f64::consts::TAU * i as f64 / 3.0;
//!         let p = Vector3::new(a.cos(), a.sin(), 0.0);
//!         Contact::new(Point3::from(p), p, model).unwrap()
//!     })
//!     .collect();
//! let plane = PlanarFrame::new(Vector3::z()).unwrap();
//! let g = GraspGeometry::new(&contacts, Point3::origin(), None, None, Some(plane)).unwrap();
//! let mut ws = QualityWorkspace::new();
//!
//! // The default wrench space: each contact's own model, 8 cone edges, the L1 norm.
//! let q3 = ferrari_canny(&contacts, &g, &WrenchSpace::default(), &mut ws).unwrap();
//! assert!((q3.epsilon - 0.5).abs() < 1e-10);
//! assert!(force_closure(&contacts, &g, None, 8, &mut ws).unwrap().force_closure);
//! let q12 = li_sastry_measures(&contacts, &g, None, &mut ws).unwrap();
//! assert!((q12.q1_min_singular_value - 3f64.sqrt()).abs() < 1e-9);
//! ```
//!
//! The thesis' force-field index (Sec. 3.4.2) and the discretised Mirtich–Canny index
//! (App. A.2) are merged into this crate separately (`force_field`, `kinematic_barrier`,
//! `mirtich_canny` modules); [`mirtich_canny_hook`] fills the report's
//! `cei_deg` / `eegi_deg`.

mod batch;
mod conic;
mod convex_hull;
mod error;
mod ferrari_canny;
mod force_closure;
mod force_field;
mod grasp_force;
mod grasp_matrix;
mod grasp_plane;
mod indices;
mod kinematic_barrier;
mod li_sastry;
mod mirtich_canny;
mod quality_measures;
mod request;
mod workspace;

pub use batch::{
    BATCH_CHUNK_LINES, BatchError, BatchSummary, MAX_BATCH_LINE_BYTES, evaluate_batch,
    evaluate_batch_measures, evaluate_requests, evaluate_requests_measures,
};
pub use convex_hull::{ConvexHull, HullFacet, HullStatus, MAX_DIM, MAX_HULL_POINTS, NearestFacet};
pub use error::QualityError;
pub use ferrari_canny::{
    EpsilonQuality, MAX_MINKOWSKI_POINTS, WrenchSpace, WrenchSpaceNorm, epsilon_l1, ferrari_canny,
    ferrari_canny_full_hull, gws_volume,
};
pub use force_closure::{
    CLOSURE_AGREEMENT_SLACK, ClosureAgreement, ClosureDecision, FORCE_CLOSURE_MARGIN, ForceClosure,
    closure_agreement, force_closure, force_closure_lp, force_closure_lp_of_wrenches,
    force_closure_of_wrenches, hard_finger_force_closure, ray_exit_distance,
};
pub use force_field::{
    ContourPoint, ForceComponents, ForceFieldIndex, ForceFieldInfo, ForceFieldInput,
    ForceFieldOutput, ForceFieldParams, evaluate_force_field,
};
pub use grasp_force::{GraspForceInfo, GraspForces, optimal_grasp_forces};
pub use grasp_matrix::{
    DEFAULT_CONE_EDGES, GraspGeometry, PlanarFrame, basis_columns, grasp_matrix, primitive_wrenches,
};
pub use grasp_plane::{GEOMETRY_TOLERANCE, GraspPlane};
pub use indices::{EllipsoidVolume, FerrariCannyEpsilon, MinSingularValue, QualityConfig};
pub use kinematic_barrier::{
    BarrierMagnitudes, HyperbolicBarrier, KinematicBarrier, NoBarrier, hyperbolic_barrier,
};
pub use li_sastry::{
    RANK_THRESHOLD, SingularValueMeasures, li_sastry_measures, measures_from_columns,
};
pub use mirtich_canny::{
    MirtichCannyEvaluation, MirtichCannyIndex, MirtichCannyParams, evaluate_mirtich_canny,
};
pub use quality_measures::{MeasuredQuality, QualityMeasure, QualityMeasures};
pub use request::{
    ContactSpec, DUPLICATE_DISTANCE, MAX_CONE_EDGES, MAX_CONTACTS, MAX_FRICTION,
    MAX_PRIMITIVE_WRENCHES, QualityReport, QualityRequest, ValidatedRequest, mirtich_canny_hook,
};
pub use workspace::QualityWorkspace;
