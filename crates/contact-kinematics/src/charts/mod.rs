//! Surface charts of primitive objects and of reconstructed surfaces.

pub mod cylinder;
pub mod ellipsoid;
pub mod plane;
pub mod quadric_patch;
pub mod sphere;
