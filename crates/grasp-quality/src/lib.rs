//! # grasp-quality
//!
//! The grasp matrix and the classic indices the thesis compares against (Sec. 3.6): Q1 the
//! minimum singular value and Q2 the wrench-ellipsoid volume (Li & Sastry), Q3 the
//! Ferrari–Canny epsilon; force closure; the force-field index of Sec. 3.4.2 and the
//! discretised Mirtich–Canny index of App. A (CEI, EEGI, circumscribing prism).
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::QualityError;
