//! # grasp-bench
//!
//! The benchmark report of floatgrasp, behind `cargo xtask bench` (which runs the hidden
//! `grasp bench` subcommand in release mode and writes `docs/bench.md` and
//! `docs/bench/*.png`): the thesis' Table 3.1 (local versus global, Q1–Q3), App. A.3
//! (the discretised Mirtich–Canny rule), the timing of the parallel and serial approaches,
//! the Chapter 4 manipulation case study, batch grasp quality at dataset scale, the
//! throughput of `grasp batch` over a dataset with 1 and 2 workers, and the
//! unseen-objects benchmark (free-running
//! runs on objects nothing was tuned on, against the serial search). A report, not a
//! library to link: it reads `fixtures/` from the source tree.

mod batch_quality;
mod bench_report;
mod dataset_throughput;
mod faithful_table;
mod reconstruction_accuracy;
mod unseen_objects;

pub use batch_quality::{
    BATCH_SPHERE_RADIUS, BatchQualityRow, batch_quality_benchmark, random_grasp_lines,
};
pub use bench_report::{
    BenchOptions, INDEX_DRIVEN_RINGS, THESIS_TABLE_3_1, bench_report, egg_mesh, rounded_prism_mesh,
};
pub use dataset_throughput::{ThroughputRun, measure_throughput, write_dataset};
pub use faithful_table::{
    FAITHFUL_GRIP_TOLERANCE, FaithfulCell, FaithfulEntry, FaithfulRow, faithful_conventions,
    faithful_row, thesis_local_grasp, thesis_ratios, write_faithful_section,
};
pub use reconstruction_accuracy::{
    ACCURACY_SAMPLES, HULL_GRID, ReconAccuracy, ReconAccuracyRow, TABLE_TOLERANCE,
    reconstruction_accuracy_benchmark,
};
pub use unseen_objects::{
    UNSEEN_SIZE, UnseenObject, UnseenRun, unseen_object_set, unseen_objects_benchmark,
};
