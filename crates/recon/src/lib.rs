//! # recon
//!
//! Thesis Sec. 3.3: n_s points sampled on the preshaped ellipsoid, each a mass m with a
//! damper b and springs k to its four neighbours, pushed toward the estimated centroid by
//! f_ij = α_ij F_a n_ij with α reversing and shrinking (α(t) = −ε α(t − 1)) at every
//! crossing of the visual-hull boundary, until the surface balances on the hull.
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::ReconError;
