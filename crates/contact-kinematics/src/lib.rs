//! # contact-kinematics
//!
//! Thesis Ch. 4, eqs. (4.2)–(4.9): surface charts c(ξ) and their Gauss frames, the curvature
//! term C(ξ), the grasp matrices G_i, the contact Jacobians J_ξ and J_θ, the contact models
//! (which contact variables are passive joints) and the extended-finger Jacobians; grasp
//! classification (redundant, indeterminate).
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::ContactKinematicsError;
