//! The grasp-pipeline integration tests (one binary): the `grasp` CLI end to end, and the
//! visual preshape through the real vision path, and the threaded stage machinery.

mod acceptance;
mod bad_input;
mod bench_report;
mod cli;
mod reconstruction;
mod stages;
mod visual_grasp;
mod visual_preshape;
