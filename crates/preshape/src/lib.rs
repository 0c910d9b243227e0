//! # preshape
//!
//! Thesis Sec. 3.2.3: per view the four planes through the camera centre and two adjacent
//! bounding-box corners (eq. (3.1), `A x ≤ d`), the vertices of the polyhedron they bound,
//! the central moments μ_ijk of the vertices and the pseudo-inertia tensor whose
//! eigen-decomposition gives the enlarged ellipsoid that starts the reconstruction.
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::PreshapeError;
