//! Progress of long work, as `tracing` events a front end can draw: target
//! [`PROGRESS_TARGET`], level INFO, fields `task` (what is being done, a fixed string),
//! `done` and `total` (counts of that task's units; `total == 0` while the total is not
//! known; `done == total` ends the task). `grasp` draws
//! them as progress bars on a terminal and plain lines otherwise; a program that installs no
//! subscriber for the target pays one callsite check per event.

/// The `tracing` target of progress events.
pub const PROGRESS_TARGET: &str = "floatgrasp::progress";

/// Reports that `done` of `total` units of `task` are finished.
pub fn report_progress(task: &'static str, done: usize, total: usize) {
    tracing::info!(target: PROGRESS_TARGET, task, done, total);
}
