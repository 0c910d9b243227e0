//! The progress of long work on stderr: the library's progress events
//! (`grasp_pipeline::report_progress`, target [`PROGRESS_TARGET`]) drawn as `indicatif`
//! progress bars on a terminal, and as plain lines otherwise (a pipe, a file, CI): one per
//! tenth of a task with a known total, one a second for a task without one, and one when it
//! ends. Work that ends within [`SHOW_AFTER`] shows nothing.

use std::collections::HashMap;
use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use grasp_pipeline::PROGRESS_TARGET;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use tracing::field::{Field, Visit};
use tracing::{Event, Subscriber};
use tracing_subscriber::layer::{Context, Layer};

/// Tasks shorter than this show no progress.
pub const SHOW_AFTER: Duration = Duration::from_millis(500);

/// Where progress is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressStyleKind {
    /// Redrawn bars (stderr is a terminal).
    Bars,
    /// Plain lines.
    Lines,
}

/// The `tracing` layer drawing progress events (only those of [`PROGRESS_TARGET`]).
pub struct ProgressDisplay {
    kind: ProgressStyleKind,
    bars: MultiProgress,
    tasks: Mutex<HashMap<String, Task>>,
}

/// One task in progress.
struct Task {
    started: Instant,
    bar: Option<ProgressBar>,
    /// Plain lines: the last tenth printed, or the last time a line was printed.
    last_tenth: Option<usize>,
    last_line: Option<Instant>,
}

impl ProgressDisplay {
    /// A display of `kind`; its bars draw to stderr.
    pub fn new(kind: ProgressStyleKind) -> Self {
        Self {
            kind,
            bars: MultiProgress::with_draw_target(ProgressDrawTarget::stderr()),
            tasks: Mutex::new(HashMap::new()),
        }
    }

    /// A writer to stderr that hides the bars while a log line is written.
    pub fn log_writer(&self) -> impl Fn() -> SuspendingStderr + use<> {
        let bars = self.bars.clone();
        move || SuspendingStderr(bars.clone())
    }

    /// Records that `done` of `total` of task `name` are finished at `now`; returns the plain
    /// line to print, if any (bars are drawn here).
    fn update(&self, name: &str, done: usize, total: usize, now: Instant) -> Option<String> {
        let Ok(mut tasks) = self.tasks.lock() else {
            return None;
        };
        let task = tasks.entry(name.to_owned()).or_insert_with(|| Task {
            started: now,
            bar: None,
            last_tenth: None,
            last_line: None,
        });
        let finished = total > 0 && done >= total;
        let shown = task.bar.is_some() || task.last_line.is_some();
        if !shown && now.duration_since(task.started) < SHOW_AFTER {
            if finished {
                tasks.remove(name);
            }
            return None;
        }
        let line = match self.kind {
            ProgressStyleKind::Bars => {
                self.draw_bar(task, name, done, total, finished);
                None
            }
            ProgressStyleKind::Lines => plain_line(task, name, done, total, finished, now),
        };
        if finished {
            tasks.remove(name);
        }
        line
    }

    fn draw_bar(&self, task: &mut Task, name: &str, done: usize, total: usize, finished: bool) {
        let bar = task.bar.get_or_insert_with(|| {
            let bar = if total > 0 {
                ProgressBar::new(total as u64).with_style(
                    ProgressStyle::with_template(
                        "{msg:28} [{bar:32}] {pos}/{len} ({elapsed}, about {eta} left)",
                    )
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
                )
            } else {
                ProgressBar::new_spinner().with_style(
                    ProgressStyle::with_template("{msg:28} {spinner} {pos} ({elapsed})")
                        .unwrap_or_else(|_| ProgressStyle::default_spinner()),
                )
            };
            bar.set_message(name.to_owned());
            self.bars.add(bar)
        });
        if total > 0 {
            bar.set_length(total as u64);
        }
        bar.set_position(done as u64);
        if finished {
            bar.finish_and_clear();
        }
    }
}

/// The plain line of a progress event, if one is due (module docs).
fn plain_line(
    task: &mut Task,
    name: &str,
    done: usize,
    total: usize,
    finished: bool,
    now: Instant,
) -> Option<String> {
    let line = if finished {
        Some(format!("progress: {name}: {done} done"))
    } else if let Some(tenth) = (10 * done).checked_div(total) {
        (task.last_tenth != Some(tenth))
            .then(|| format!("progress: {name}: {done}/{total} ({}%)", 100 * done / total))
            .inspect(|_| task.last_tenth = Some(tenth))
    } else {
        task.last_line
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
            .then(|| format!("progress: {name}: {done}"))
    };
    if line.is_some() {
        task.last_line = Some(now);
    }
    line
}

impl<S: Subscriber> Layer<S> for ProgressDisplay {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        if event.metadata().target() != PROGRESS_TARGET {
            return;
        }
        let mut fields = ProgressFields::default();
        event.record(&mut fields);
        if let (Some(task), Some(done), Some(total)) = (fields.task, fields.done, fields.total) {
            if let Some(line) = self.update(&task, done as usize, total as usize, Instant::now()) {
                let _ = writeln!(std::io::stderr(), "{line}");
            }
        }
    }
}

/// The fields of a progress event.
#[derive(Default)]
struct ProgressFields {
    task: Option<String>,
    done: Option<u64>,
    total: Option<u64>,
}

impl Visit for ProgressFields {
    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "task" {
            self.task = Some(value.to_owned());
        }
    }

    fn record_u64(&mut self, field: &Field, value: u64) {
        match field.name() {
            "done" => self.done = Some(value),
            "total" => self.total = Some(value),
            _ => {}
        }
    }

    fn record_i64(&mut self, field: &Field, value: i64) {
        if let Ok(v) = u64::try_from(value) {
            self.record_u64(field, v);
        }
    }

    fn record_debug(&mut self, _field: &Field, _value: &dyn std::fmt::Debug) {}
}

/// Stderr, written with the progress bars hidden (so a log line does not tear them).
pub struct SuspendingStderr(MultiProgress);

impl Write for SuspendingStderr {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.suspend(|| std::io::stderr().write(buf))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stderr().flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plain lines: nothing for work that ends within SHOW_AFTER; then one line a tenth,
    /// one a second without a total, and one at the end.
    #[test]
    fn plain_lines_follow_the_task() {
        let display = ProgressDisplay::new(ProgressStyleKind::Lines);
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        // A short task: silent, also when it ends.
        assert_eq!(display.update("short", 0, 4, at(0)), None);
        assert_eq!(display.update("short", 4, 4, at(100)), None);
        // A long one with a total.
        assert_eq!(display.update("long", 0, 100, at(0)), None);
        assert_eq!(display.update("long", 3, 100, at(200)), None);
        assert_eq!(
            display.update("long", 5, 100, at(600)).as_deref(),
            Some("progress: long: 5/100 (5%)")
        );
        assert_eq!(display.update("long", 9, 100, at(700)), None, "same tenth");
        assert_eq!(
            display.update("long", 10, 100, at(800)).as_deref(),
            Some("progress: long: 10/100 (10%)")
        );
        assert_eq!(
            display.update("long", 100, 100, at(900)).as_deref(),
            Some("progress: long: 100 done")
        );
        // Ended: a new task of the same name starts its own clock.
        assert_eq!(display.update("long", 1, 100, at(1000)), None);
        // Without a total: a line a second at most.
        assert_eq!(display.update("steps", 10, 0, at(0)), None);
        assert_eq!(
            display.update("steps", 60, 0, at(600)).as_deref(),
            Some("progress: steps: 60")
        );
        assert_eq!(display.update("steps", 70, 0, at(1200)), None);
        assert_eq!(
            display.update("steps", 80, 0, at(1700)).as_deref(),
            Some("progress: steps: 80")
        );
        assert_eq!(
            display.update("steps", 84, 84, at(1800)).as_deref(),
            Some("progress: steps: 84 done")
        );
    }
}
