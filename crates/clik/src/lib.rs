//! # clik
//!
//! Thesis Ch. 4, eqs. (4.10)–(4.13): the CLIK of each extended finger (pseudo-inverse,
//! weighted/damped, transpose variants), null-space projectors, the augmented projection
//! method for prioritised secondary tasks, task activation with smooth transitions, time
//! laws and paths.
//!
//! The worked scenarios (the thesis' planar bimanual case study of Sec. 4.5, and a hand of
//! `hand-model` manipulating an object) are the `clik-scenarios` crate: this one holds the
//! laws, tasks and priorities, over `nalgebra` alone.
//!
//! ```
//! use nalgebra::{DMatrix, DVector};
//! use clik::{augmented_projection, Damping, JointLimitTask, PriorityWorkspace, SecondaryTask,
//!     TaskOutput, Threshold, BoundSide};
//!
//! // A 1-row primary task on 3 variables and a joint limit x[0] <= 0.5, active from 0.3.
//! let j = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]);
//! let rhs = DVector::from_element(1, 0.2);
//! let limit = JointLimitTask {
//!     name: "q0".into(),
//!     index: 0,
//!     threshold: Threshold { side: BoundSide::Upper, bound: 0.5, activate: 0.3, full: 0.45, gain: 10.0 },
//! };
//! let x = DVector::from_vec(vec![0.45, 0.0, 0.0]);
//! let mut t = TaskOutput::zeros(1, 3);
//! limit.evaluate(&x, &mut t)?;
//! let mut ws = PriorityWorkspace::new();
//! let mut xdot = DVector::zeros(3);
//! augmented_projection(&j, &rhs, &[&t], None, &Damping::none(), &mut ws, &mut xdot)?;
//! assert!(((&j * &xdot)[0] - 0.2).abs() < 1e-12); // the primary task is untouched
//! assert!(xdot[0] < 0.0); // the limit pushes x[0] back
//! # Ok::<(), clik::ClikError>(())
//! ```

pub mod activation;
pub mod clik_law;
mod error;
mod gain;
pub mod path;
mod pose_error;
pub mod priority;
mod pseudo_inverse;
pub mod task;

pub use activation::{ActivationState, BoundSide, Threshold, smoothstep};
pub use clik_law::{
    ClikStepInfo, ExtendedFingerBlock, decentralised_step, pseudo_inverse_clik,
    stack_extended_fingers, transpose_clik,
};
pub use error::ClikError;
pub use gain::Gain;
pub use path::{PathSample, Segment, SequencedPath};
pub use pose_error::{planar_pose_error, pose_error, wrap_angle};
pub use priority::{PriorityInfo, PriorityWorkspace, augmented_projection};
pub use pseudo_inverse::{Damping, PseudoInverseInfo, RightInverse, SINGULAR_TOL, pseudo_inverse};
pub use task::{
    ContactSeparationTask, JointLimitTask, ManipulabilityTask, SecondaryTask, SlidingContactTask,
    TaskOutput,
};
