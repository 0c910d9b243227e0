//! The grasp-pipeline integration tests (one binary): the visual preshape, reconstruction
//! and grasp through the real vision path, their acceptance, and the threaded stage
//! machinery.

mod acceptance;
mod reconstruction;
mod stages;
mod visual_grasp;
mod visual_preshape;
