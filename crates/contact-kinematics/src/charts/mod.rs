//! Surface charts of primitive objects and of reconstructed surfaces.

pub mod cylinder;
pub mod ellipsoid;
mod longitude_latitude;
pub mod plane;
pub mod quadric_patch;
pub mod sphere;
