//! The threaded stage runner (thesis Sec. 3.1, the parallel approach): every [`Stage`] on its
//! own named thread (`std::thread::scope`), the stages connected by bounded crossbeam
//! channels that their closures own, one [`Cancellation`] for the run.
//!
//! Failure semantics, which no wiring can break:
//! - a stage that returns an error or panics cancels the run; every other stage sees the
//!   cancellation at its next channel operation or [`StageContext::check`], or a closed
//!   channel, and returns — no deadlock, no hang;
//! - the **first** failure wins and is reported with the stage's name
//!   ([`PipelineError::Stage`], [`PipelineError::StagePanicked`] with the panic message);
//!   the consequences in the other stages ([`PipelineError::Cancelled`],
//!   [`PipelineError::Disconnected`]) are reported only when nothing else failed;
//! - a user's [`Cancellation::cancel`] ends the run with [`PipelineError::Cancelled`].
//!
//! Give a stage its channel ends as *ports* ([`StageRunner::stage_with`]): the runner then
//! records the stage's outcome and cancels the run *before* the ports close, so a neighbour
//! that sees its channel close always finds the run already cancelled and cannot report its
//! own "input ended early" ahead of the real cause. (Ends moved into the closure of
//! [`StageRunner::stage`] close as the closure returns, a moment before that.)
//!
//! ```
//! use grasp_pipeline::{Stage, StageRunner, stage_channel};
//! let (tx, rx) = stage_channel::<u32>(4);
//! let mut sum = 0;
//! let sum_ref = &mut sum;
//! let info = StageRunner::new()
//!     .stage_with(Stage::Vision, tx, |ctx, tx| {
//!         for i in 1..=10 {
//!             ctx.send(tx, i)?;
//!         }
//!         Ok(())
//!     })
//!     .stage_with(Stage::Preshape, rx, move |ctx, rx| {
//!         while let Some(i) = ctx.recv(rx)? {
//!             *sum_ref += i;
//!         }
//!         Ok(())
//!     })
//!     .run()
//!     .unwrap();
//! assert_eq!(sum, 55);
//! assert!(info.timings.total >= info.timings.max_stage());
//! ```

use std::any::Any;
use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard};
use std::thread;
use std::time::{Duration, Instant};

pub use crossbeam_channel::{Receiver, Sender};

use serde::Serialize;

use crate::{Cancellation, PipelineError, Stage, StageSpan, StageTimings};

/// A bounded channel between two stages (`capacity` 0: a rendezvous). Pass each end to its
/// stage as a port ([`StageRunner::stage_with`]).
pub fn stage_channel<T>(capacity: usize) -> (Sender<T>, Receiver<T>) {
    crossbeam_channel::bounded(capacity)
}

/// What a stage's closure gets from the runner: its name and the run's cancellation, with
/// cancellable channel operations, and the mark of when its own work starts (for
/// [`StageTimings`]).
#[derive(Debug)]
pub struct StageContext {
    stage: Stage,
    cancellation: Cancellation,
    work_start: Cell<Option<Instant>>,
}

impl StageContext {
    /// The stage this closure runs as.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// The run's cancellation token (e.g. for a [`snapshot_link`](crate::snapshot_link)).
    pub fn cancellation(&self) -> &Cancellation {
        &self.cancellation
    }

    /// Whether the run has been cancelled (one atomic load).
    pub fn is_cancelled(&self) -> bool {
        self.cancellation.is_cancelled()
    }

    /// `Err(PipelineError::Cancelled)` once the run is cancelled, for `?` in long loops.
    pub fn check(&self) -> Result<(), PipelineError> {
        self.cancellation.check()
    }

    /// Marks the start of the stage's own work, once: later calls do nothing. The stage's
    /// time in [`StageTimings`] runs from this mark to its return, so the wait for its first
    /// input is not counted (later waits are). [`recv`](Self::recv) marks on its first item;
    /// a stage fed by a [`SnapshotFeed`](crate::SnapshotFeed) calls it after its first
    /// snapshot. A stage that never marks is timed from the start of its thread.
    pub fn start_work(&self) {
        if self.work_start.get().is_none() {
            self.work_start.set(Some(Instant::now()));
        }
    }

    /// The next item from an upstream stage: blocks until one arrives; `Ok(None)` when the
    /// upstream stage has finished and the channel is drained; `Err(Cancelled)` as soon as
    /// the run is cancelled (also when the upstream stage failed). The first item marks
    /// [`start_work`](Self::start_work).
    pub fn recv<T>(&self, rx: &Receiver<T>) -> Result<Option<T>, PipelineError> {
        let item = self.cancellation.recv(rx)?;
        if item.is_some() {
            self.start_work();
        }
        Ok(item)
    }

    /// Sends an item downstream, blocking while the channel is full; `Err(Cancelled)` as
    /// soon as the run is cancelled, `Err(Disconnected)` if the downstream stage is gone.
    pub fn send<T>(&self, tx: &Sender<T>, value: T) -> Result<(), PipelineError> {
        self.cancellation.send(tx, value)
    }

    /// Sleeps for `duration`, or returns `Err(Cancelled)` as soon as the run is cancelled.
    pub fn sleep(&self, duration: Duration) -> Result<(), PipelineError> {
        if self.cancellation.wait_timeout(duration) {
            Err(PipelineError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// What a successful run reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunInfo {
    /// Wall-clock ms per stage and in total.
    pub timings: StageTimings,
    /// When each stage ran, in the order the stages were added.
    pub spans: Vec<StageSpan>,
}

type Body<'env> = Box<dyn FnOnce(StageContext, &RunState) + Send + 'env>;

struct Entry<'env> {
    stage: Stage,
    body: Body<'env>,
}

/// A set of stages to run on their own threads; built with [`stage`](Self::stage) /
/// [`stage_with`](Self::stage_with), consumed by [`run`](Self::run).
///
/// Closures may borrow from the caller (`'env`): the threads are scoped and all joined
/// before `run` returns. A stage hands its result out through a captured `&mut` or a
/// channel.
pub struct StageRunner<'env> {
    entries: Vec<Entry<'env>>,
    cancellation: Cancellation,
}

impl Default for StageRunner<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'env> StageRunner<'env> {
    /// No stages, a fresh cancellation token.
    pub fn new() -> Self {
        Self::with_cancellation(Cancellation::new())
    }

    /// No stages, cancelled through `cancellation` (keep a clone to cancel from outside).
    /// The runner cancels it too when a stage fails.
    pub fn with_cancellation(cancellation: Cancellation) -> Self {
        Self {
            entries: Vec::new(),
            cancellation,
        }
    }

    /// The run's cancellation token.
    pub fn cancellation(&self) -> &Cancellation {
        &self.cancellation
    }

    /// Adds `stage`, running `body` on its own thread. Channel ends `body` captures close
    /// when it returns; prefer [`stage_with`](Self::stage_with) for them.
    pub fn stage<F>(self, stage: Stage, body: F) -> Self
    where
        F: FnOnce(&StageContext) -> Result<(), PipelineError> + Send + 'env,
    {
        self.stage_with(stage, (), move |ctx, ()| body(ctx))
    }

    /// Adds `stage`, running `body(ctx, &mut ports)` on its own thread; `ports` (channel
    /// ends, a [`SnapshotPublisher`](crate::SnapshotPublisher) or
    /// [`SnapshotFeed`](crate::SnapshotFeed), any state) are dropped only after the stage's
    /// outcome is recorded and, on failure, the run cancelled.
    pub fn stage_with<P, F>(mut self, stage: Stage, ports: P, body: F) -> Self
    where
        P: Send + 'env,
        F: FnOnce(&StageContext, &mut P) -> Result<(), PipelineError> + Send + 'env,
    {
        self.entries.push(Entry {
            stage,
            body: Box::new(move |ctx: StageContext, run: &RunState| {
                let mut ports = ports;
                let started = Instant::now();
                let outcome = panic::catch_unwind(AssertUnwindSafe(|| body(&ctx, &mut ports)));
                let work_start = ctx.work_start.get().unwrap_or(started);
                run.record(ctx.stage, started, work_start, outcome);
                drop(ports);
            }),
        });
        self
    }

    /// Runs every stage on its own thread (named `grasp-<stage>`, each in a `tracing` span
    /// `stage{stage=<name>}` under a `pipeline` span) and waits for all of them.
    ///
    /// # Errors
    /// [`PipelineError::InvalidPipeline`] for no stages or a stage added twice; else the
    /// first failure (see the module doc): [`PipelineError::Stage`],
    /// [`PipelineError::StagePanicked`], [`PipelineError::StageSpawn`], or
    /// [`PipelineError::Cancelled`].
    pub fn run(self) -> Result<RunInfo, PipelineError> {
        if self.entries.is_empty() {
            return Err(PipelineError::InvalidPipeline {
                message: "no stages to run".into(),
            });
        }
        for (i, e) in self.entries.iter().enumerate() {
            if self.entries[..i].iter().any(|o| o.stage == e.stage) {
                return Err(PipelineError::InvalidPipeline {
                    message: format!("stage `{}` added twice", e.stage),
                });
            }
        }
        let order: Vec<Stage> = self.entries.iter().map(|e| e.stage).collect();
        let run = RunState {
            start: Instant::now(),
            cancellation: self.cancellation.clone(),
            primary: Mutex::new(None),
            secondary: Mutex::new(None),
            spans: Mutex::new(Vec::with_capacity(order.len())),
        };
        let pipeline_span = tracing::info_span!("pipeline", stages = order.len());
        thread::scope(|scope| {
            let mut handles = Vec::with_capacity(order.len());
            let mut entries = self.entries.into_iter();
            for Entry { stage, body } in entries.by_ref() {
                let ctx = StageContext {
                    stage,
                    cancellation: self.cancellation.clone(),
                    work_start: Cell::new(None),
                };
                let parent = pipeline_span.clone();
                let run = &run;
                let spawned = thread::Builder::new()
                    .name(format!("grasp-{stage}"))
                    .spawn_scoped(scope, move || {
                        let span = tracing::info_span!(parent: &parent, "stage", stage = %stage);
                        let _entered = span.enter();
                        tracing::info!(%stage, "stage started");
                        body(ctx, run);
                    });
                match spawned {
                    Ok(h) => handles.push((stage, h)),
                    Err(source) => {
                        run.fail(PipelineError::StageSpawn { stage, source });
                        break;
                    }
                }
            }
            // Stages never spawned drop here, closing their ports.
            drop(entries);
            for (stage, h) in handles {
                if let Err(payload) = h.join() {
                    // Only the recording itself can panic outside `catch_unwind`.
                    run.fail(PipelineError::StagePanicked {
                        stage,
                        message: panic_message(&*payload),
                    });
                }
            }
        });
        let total = run.start.elapsed().as_secs_f64() * 1e3;
        if let Some(e) = lock(&run.primary).take() {
            return Err(e);
        }
        if let Some(e) = lock(&run.secondary).take() {
            return Err(e);
        }
        let mut spans = std::mem::take(&mut *lock(&run.spans));
        spans.sort_by_key(|s| order.iter().position(|&o| o == s.stage));
        let mut timings = StageTimings {
            total,
            ..StageTimings::default()
        };
        for s in &spans {
            timings.set(s.stage, s.work_ms());
        }
        Ok(RunInfo { timings, spans })
    }
}

/// Shared by the stage threads of one run.
struct RunState {
    start: Instant,
    cancellation: Cancellation,
    /// The first real failure.
    primary: Mutex<Option<PipelineError>>,
    /// The first consequence of a failure or cancellation (cancelled, disconnected).
    secondary: Mutex<Option<PipelineError>>,
    spans: Mutex<Vec<StageSpan>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // The guarded values are written whole: ignore poisoning.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(a panic payload that is not a string)".to_owned()
    }
}

impl RunState {
    /// Records a stage's outcome; on failure stores the error (first wins) and cancels.
    fn record(
        &self,
        stage: Stage,
        started: Instant,
        work_start: Instant,
        outcome: thread::Result<Result<(), PipelineError>>,
    ) {
        let end = Instant::now();
        let ms = |t: Instant| t.duration_since(self.start).as_secs_f64() * 1e3;
        lock(&self.spans).push(StageSpan {
            stage,
            start_ms: ms(started),
            work_start_ms: ms(work_start),
            end_ms: ms(end),
        });
        match outcome {
            Ok(Ok(())) => {
                tracing::info!(%stage, ms = ms(end) - ms(started), "stage finished");
            }
            Ok(Err(PipelineError::Cancelled)) => {
                tracing::debug!(%stage, "stage cancelled");
                self.consequence(PipelineError::Cancelled);
            }
            Ok(Err(PipelineError::Disconnected)) => {
                tracing::debug!(%stage, "a neighbouring stage hung up");
                self.consequence(PipelineError::Stage {
                    stage,
                    source: Box::new(PipelineError::Disconnected),
                });
            }
            Ok(Err(source)) => {
                // The error is returned to the caller, which reports it; a debug trace only.
                tracing::debug!(%stage, error = %source, "stage failed");
                self.fail(PipelineError::Stage {
                    stage,
                    source: Box::new(source),
                });
            }
            Err(payload) => {
                let message = panic_message(&*payload);
                tracing::warn!(%stage, %message, "stage panicked");
                self.fail(PipelineError::StagePanicked { stage, message });
            }
        }
    }

    fn fail(&self, error: PipelineError) {
        lock(&self.primary).get_or_insert(error);
        self.cancellation.cancel();
    }

    fn consequence(&self, error: PipelineError) {
        lock(&self.secondary).get_or_insert(error);
        self.cancellation.cancel();
    }
}
