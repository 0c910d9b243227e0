//! # grasp-planner
//!
//! Thesis Sec. 3.4–3.5: the local planner whose fingertips float at δ_f above the shrinking
//! surface, pushed by the force field of eq. (3.2) until its tangential part falls below
//! σ_f; the global serial search it is compared with; and the trajectories (via points,
//! spatial low-pass filter, final approach along the normal).
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::PlannerError;
