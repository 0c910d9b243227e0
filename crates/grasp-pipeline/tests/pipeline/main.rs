//! The grasp-pipeline integration tests (one binary): the `grasp` CLI end to end, and the
//! visual preshape through the real vision path.

mod cli;
mod reconstruction;
mod visual_preshape;
