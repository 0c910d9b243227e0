//! # clik
//!
//! Thesis Ch. 4, eqs. (4.10)–(4.13): the CLIK of each extended finger (pseudo-inverse,
//! weighted/damped, transpose variants), null-space projectors, the augmented projection
//! method for prioritised secondary tasks, task activation with smooth transitions, time
//! laws and paths.
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::ClikError;
