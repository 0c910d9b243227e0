//! The recon ⇄ planner link of the parallel approach (thesis Sec. 3.1 and 3.4: "the
//! planner always works on the newest surface snapshot"): a [`SnapshotPublisher`] on the
//! reconstruction's thread and a [`SnapshotFeed`] on the planner's, in one of two
//! [`FeedMode`]s.
//!
//! - **Free-running** (the thesis): the feed holds only the newest unread snapshot; a
//!   publication replaces it (the replaced one is *skipped*), so the producer never blocks
//!   and the consumer, when it asks, gets the newest snapshot. Snapshots arrive in
//!   publication order, never out of order, and the last one is never skipped. What the
//!   planner sees depends on timing.
//! - **Lock-step** (reproducible): a bounded FIFO; the consumer sees every snapshot, in
//!   order, and the producer blocks while `capacity` snapshots wait unread. Identical
//!   inputs give identical outputs whatever the thread timing.
//!
//! In both modes dropping the publisher (or [`SnapshotPublisher::finish`]) signals the end
//! of the stream — the reconstruction's equilibrium: the feed delivers what is left, then
//! ends, so the planner finishes its last evaluation. Both ends wake on the run's
//! [`Cancellation`]. The snapshot type is generic; the pipeline sends
//! `Arc<grasp_core::SurfaceGrid>` (the `recon::SnapshotSlot` payload), so a publication
//! moves a pointer and never copies the grid.
//!
//! ```
//! use grasp_pipeline::{Cancellation, FeedMode, snapshot_link};
//! let token = Cancellation::new();
//! let (mut publisher, mut feed) = snapshot_link::<u32>(FeedMode::FreeRunning, &token);
//! for step in 1..=5 {
//!     publisher.publish(step).unwrap(); // never blocks: nobody reads yet
//! }
//! publisher.finish(); // equilibrium
//! assert_eq!(feed.next(), Some(5)); // the newest; 1..=4 were skipped
//! assert_eq!(feed.next(), None);
//! assert_eq!(feed.stats().skipped, 4);
//! ```

use std::sync::{Arc, Mutex, MutexGuard};

use crossbeam_channel::{Receiver, Sender, TryRecvError, TrySendError, select};
use serde::{Deserialize, Serialize};

use crate::{Cancellation, PipelineError};

/// How the recon ⇄ planner link hands over snapshots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeedMode {
    /// The newest snapshot replaces any unread one; the producer never blocks (the
    /// thesis' parallel approach). The default.
    #[default]
    FreeRunning,
    /// Every snapshot, in order, through a bounded FIFO of `capacity` snapshots (0: a
    /// rendezvous, each publication waits for the consumer to take it); the producer blocks
    /// while it is full. Deterministic.
    LockStep {
        /// Unread snapshots the producer may run ahead by.
        capacity: usize,
    },
}

/// A snapshot with its publication number (1 for the first).
type Numbered<T> = (u64, T);

/// The free-running buffer: the newest unread snapshot.
struct Newest<T> {
    value: Option<Numbered<T>>,
}

enum Link<T> {
    FreeRunning {
        newest: Arc<Mutex<Newest<T>>>,
        /// A wake-up token per publication (capacity 1: one pending token is enough); the
        /// producer's side disconnecting is the end of the stream.
        wake: Sender<()>,
    },
    LockStep {
        tx: Sender<Numbered<T>>,
    },
}

enum FeedLink<T> {
    FreeRunning {
        newest: Arc<Mutex<Newest<T>>>,
        wake: Receiver<()>,
    },
    LockStep {
        rx: Receiver<Numbered<T>>,
    },
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panicking thread cannot leave an `Option` half-written: ignore poisoning.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The producer's end (the reconstruction thread). Dropping it, or
/// [`finish`](Self::finish), ends the stream.
pub struct SnapshotPublisher<T> {
    link: Link<T>,
    published: u64,
    cancellation: Cancellation,
}

/// The consumer's end (the planner thread). [`next`](Iterator::next) (it is an
/// `Iterator`) blocks until a snapshot is available and returns `None` at the end of the
/// stream or on cancellation; [`recv`](Self::recv) tells those two apart;
/// [`try_recv`](Self::try_recv) never blocks.
pub struct SnapshotFeed<T> {
    link: FeedLink<T>,
    stats: FeedStats,
    cancellation: Cancellation,
}

/// What a feed has delivered so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FeedStats {
    /// Snapshots handed to the consumer.
    pub received: u64,
    /// Snapshots replaced before the consumer took them (free-running only; always 0 in
    /// lock-step).
    pub skipped: u64,
    /// Publication number of the last snapshot received (1 for the first; 0 before any).
    pub last_sequence: u64,
}

/// The answer of [`SnapshotFeed::try_recv`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FeedPoll<T> {
    /// A snapshot newer than the last one received.
    Ready(T),
    /// Nothing new yet; the producer is still running.
    Pending,
    /// The producer has finished and everything it published has been received.
    Finished,
}

/// A connected publisher and feed in `mode`, both waking on `cancellation` (pass the
/// run's token: [`StageRunner::cancellation`](crate::StageRunner::cancellation)).
pub fn snapshot_link<T: Send>(
    mode: FeedMode,
    cancellation: &Cancellation,
) -> (SnapshotPublisher<T>, SnapshotFeed<T>) {
    let (link, feed_link) = match mode {
        FeedMode::FreeRunning => {
            let newest = Arc::new(Mutex::new(Newest { value: None }));
            let (wake_tx, wake_rx) = crossbeam_channel::bounded(1);
            (
                Link::FreeRunning {
                    newest: Arc::clone(&newest),
                    wake: wake_tx,
                },
                FeedLink::FreeRunning {
                    newest,
                    wake: wake_rx,
                },
            )
        }
        FeedMode::LockStep { capacity } => {
            let (tx, rx) = crossbeam_channel::bounded(capacity);
            (Link::LockStep { tx }, FeedLink::LockStep { rx })
        }
    };
    (
        SnapshotPublisher {
            link,
            published: 0,
            cancellation: cancellation.clone(),
        },
        SnapshotFeed {
            link: feed_link,
            stats: FeedStats::default(),
            cancellation: cancellation.clone(),
        },
    )
}

impl<T> SnapshotPublisher<T> {
    /// Publishes `snapshot`. Free-running: replaces any unread snapshot and returns at
    /// once. Lock-step: waits while the FIFO is full. `Err(Cancelled)` if the run is
    /// cancelled, `Err(Disconnected)` if the feed has been dropped (the planner is gone).
    pub fn publish(&mut self, snapshot: T) -> Result<(), PipelineError> {
        self.cancellation.check()?;
        let number = self.published + 1;
        match &self.link {
            Link::FreeRunning { newest, wake } => {
                lock(newest).value = Some((number, snapshot));
                match wake.try_send(()) {
                    // Full: a wake-up is already pending for the consumer.
                    Ok(()) | Err(TrySendError::Full(())) => {}
                    Err(TrySendError::Disconnected(())) => {
                        return Err(PipelineError::Disconnected);
                    }
                }
            }
            Link::LockStep { tx } => {
                self.cancellation.send(tx, (number, snapshot))?;
            }
        }
        self.published = number;
        Ok(())
    }

    /// Snapshots published so far.
    pub fn published(&self) -> u64 {
        self.published
    }

    /// Ends the stream (the reconstruction reached equilibrium); the same as dropping.
    pub fn finish(self) {}
}

impl<T> SnapshotFeed<T> {
    /// The next snapshot: blocks until one is available; `Ok(None)` once the producer has
    /// finished and everything has been received; `Err(Cancelled)` when the run is
    /// cancelled (also when the producer's stage failed).
    pub fn recv(&mut self) -> Result<Option<T>, PipelineError> {
        loop {
            self.cancellation.check()?;
            match &self.link {
                FeedLink::FreeRunning { newest, wake } => {
                    if let Some(v) = lock(newest).value.take() {
                        return Ok(Some(deliver(&mut self.stats, v)));
                    }
                    select! {
                        recv(wake) -> msg => {
                            if msg.is_err() {
                                // The producer is gone: whatever it published last is in
                                // the buffer (it wrote before disconnecting).
                                let last = lock(newest).value.take();
                                self.cancellation.check()?;
                                return Ok(last.map(|v| deliver(&mut self.stats, v)));
                            }
                        }
                        recv(self.cancellation.wake()) -> _ => return Err(PipelineError::Cancelled),
                    }
                }
                FeedLink::LockStep { rx } => {
                    let next = self.cancellation.recv(rx)?;
                    return Ok(next.map(|v| deliver(&mut self.stats, v)));
                }
            }
        }
    }

    /// A snapshot newer than the last one received, if there is one now; never blocks.
    /// `Err(Cancelled)` when the run is cancelled.
    pub fn try_recv(&mut self) -> Result<FeedPoll<T>, PipelineError> {
        self.cancellation.check()?;
        let polled = match &self.link {
            FeedLink::FreeRunning { newest, wake } => {
                // Read the disconnection before the buffer: a producer writes before it
                // disconnects, so "gone and empty" then really means finished.
                let gone = matches!(wake.try_recv(), Err(TryRecvError::Disconnected));
                match lock(newest).value.take() {
                    Some(v) => Some(v),
                    None if gone => return self.finished_unless_cancelled(),
                    None => return Ok(FeedPoll::Pending),
                }
            }
            FeedLink::LockStep { rx } => match rx.try_recv() {
                Ok(v) => Some(v),
                Err(TryRecvError::Empty) => return Ok(FeedPoll::Pending),
                Err(TryRecvError::Disconnected) => return self.finished_unless_cancelled(),
            },
        };
        Ok(match polled {
            Some(v) => FeedPoll::Ready(deliver(&mut self.stats, v)),
            None => FeedPoll::Pending,
        })
    }

    /// What the feed has delivered so far.
    pub fn stats(&self) -> FeedStats {
        self.stats
    }

    fn finished_unless_cancelled(&self) -> Result<FeedPoll<T>, PipelineError> {
        self.cancellation.check().map(|()| FeedPoll::Finished)
    }
}

/// Counts a delivered snapshot (and the ones it replaced) and unwraps it.
fn deliver<T>(stats: &mut FeedStats, (number, snapshot): Numbered<T>) -> T {
    stats.skipped += number - stats.last_sequence - 1;
    stats.received += 1;
    stats.last_sequence = number;
    snapshot
}

impl<T> Iterator for SnapshotFeed<T> {
    type Item = T;

    /// [`recv`](SnapshotFeed::recv) with the end of the stream and a cancellation both
    /// as `None` (check the run's token after the loop).
    fn next(&mut self) -> Option<T> {
        self.recv().ok().flatten()
    }
}
