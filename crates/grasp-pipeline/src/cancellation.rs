//! The cancellation token of a threaded run: an `Arc<AtomicBool>` that any thread (a stage,
//! the runner after a failure, or the user) can set, plus a wake-up channel so that stages
//! blocked on a channel see the cancellation at once instead of hanging.

use std::convert::Infallible;
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender, TryRecvError, TrySendError, select};

use crate::PipelineError;

/// A shared, one-way cancellation flag (cheap to clone; every clone is the same token).
///
/// Once [`cancel`](Self::cancel)led it stays cancelled. Stages poll it in their long loops
/// with [`is_cancelled`](Self::is_cancelled) (one atomic load) or
/// [`check`](Self::check); the runner's blocking helpers
/// ([`StageContext::recv`](crate::StageContext::recv),
/// [`StageContext::send`](crate::StageContext::send), the
/// [`SnapshotFeed`](crate::SnapshotFeed)) wait on it alongside their channel, so a
/// cancellation wakes them immediately. The [`StageRunner`](crate::StageRunner) cancels
/// its token when any stage fails or panics; use a fresh token for every run.
///
/// ```
/// use grasp_pipeline::Cancellation;
/// let token = Cancellation::new();
/// let seen_by_a_stage = token.clone();
/// assert!(!seen_by_a_stage.is_cancelled());
/// token.cancel();
/// assert!(seen_by_a_stage.is_cancelled());
/// assert!(seen_by_a_stage.check().is_err());
/// ```
#[derive(Clone)]
pub struct Cancellation {
    inner: Arc<Inner>,
}

struct Inner {
    flag: AtomicBool,
    /// Dropped on cancellation, which disconnects `wake`: every `select!` waiting on it
    /// returns.
    wake_sender: Mutex<Option<Sender<Infallible>>>,
    wake: Receiver<Infallible>,
}

impl Default for Cancellation {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for Cancellation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Cancellation")
            .field("cancelled", &self.is_cancelled())
            .finish()
    }
}

impl Cancellation {
    /// A token that is not cancelled.
    pub fn new() -> Self {
        let (tx, rx) = crossbeam_channel::bounded(0);
        Self {
            inner: Arc::new(Inner {
                flag: AtomicBool::new(false),
                wake_sender: Mutex::new(Some(tx)),
                wake: rx,
            }),
        }
    }

    /// Cancels the run: sets the flag and wakes every stage blocked in a cancellable wait.
    /// Idempotent.
    pub fn cancel(&self) {
        self.inner.flag.store(true, Ordering::SeqCst);
        // A panic elsewhere cannot leave an `Option` half-written: ignore poisoning.
        let sender = self
            .inner
            .wake_sender
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        drop(sender);
    }

    /// Whether the run has been cancelled (one atomic load: cheap enough for hot loops).
    pub fn is_cancelled(&self) -> bool {
        self.inner.flag.load(Ordering::SeqCst)
    }

    /// `Err(PipelineError::Cancelled)` once cancelled, for `?` in a stage's loop.
    pub fn check(&self) -> Result<(), PipelineError> {
        if self.is_cancelled() {
            Err(PipelineError::Cancelled)
        } else {
            Ok(())
        }
    }

    /// Sleeps for `duration` or until cancelled, whichever comes first; returns whether the
    /// token is cancelled.
    pub fn wait_timeout(&self, duration: Duration) -> bool {
        if self.is_cancelled() {
            return true;
        }
        select! {
            recv(self.inner.wake) -> _ => true,
            default(duration) => self.is_cancelled(),
        }
    }

    /// The receiver that disconnects on cancellation (for `select!` in this crate).
    pub(crate) fn wake(&self) -> &Receiver<Infallible> {
        &self.inner.wake
    }

    /// Receives from `rx`, waking on cancellation: `Ok(Some(v))`, `Ok(None)` when the sender
    /// side is gone (the end of the stream) and the run is not cancelled, `Err(Cancelled)`
    /// when it is.
    pub(crate) fn recv<T>(&self, rx: &Receiver<T>) -> Result<Option<T>, PipelineError> {
        self.check()?;
        // Fast path: an item is waiting (no waiter registration, no wake-up channel).
        match rx.try_recv() {
            Ok(v) => return Ok(Some(v)),
            Err(TryRecvError::Disconnected) => return self.check().map(|()| None),
            Err(TryRecvError::Empty) => {}
        }
        select! {
            recv(rx) -> msg => match msg {
                Ok(v) => Ok(Some(v)),
                // An upstream stage that failed cancels before its channel ends drop, so a
                // disconnection of a cancelled run is a consequence, not an end of stream.
                Err(_) => self.check().map(|()| None),
            },
            recv(self.inner.wake) -> _ => Err(PipelineError::Cancelled),
        }
    }

    /// Sends `value` on `tx`, blocking while the channel is full, waking on cancellation:
    /// `Err(Cancelled)` when cancelled, `Err(Disconnected)` when the receiving side is gone.
    pub(crate) fn send<T>(&self, tx: &Sender<T>, value: T) -> Result<(), PipelineError> {
        self.check()?;
        // Fast path: there is room.
        let value = match tx.try_send(value) {
            Ok(()) => return Ok(()),
            Err(TrySendError::Disconnected(_)) => {
                return self.check().and(Err(PipelineError::Disconnected));
            }
            Err(TrySendError::Full(v)) => v,
        };
        select! {
            send(tx, value) -> res => match res {
                Ok(()) => Ok(()),
                Err(_) => self.check().and(Err(PipelineError::Disconnected)),
            },
            recv(self.inner.wake) -> _ => Err(PipelineError::Cancelled),
        }
    }
}
