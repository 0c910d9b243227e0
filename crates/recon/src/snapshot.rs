//! Publishing surface snapshots while the reticulum evolves (thesis Sec. 3.4: "the current
//! surface sits in a buffer updated while it evolves"): a [`SnapshotSlot`] holding the
//! newest `Arc<SurfaceGrid>`, and the [`Observers`] a run reports to.

use std::sync::{Arc, Mutex, MutexGuard};

use grasp_core::SurfaceGrid;

/// A one-element buffer with the newest surface snapshot, shareable between threads
/// (`&SnapshotSlot` is `Sync`). Publishing swaps an `Arc` under a mutex, so readers never
/// copy the grid and never block the writer for longer than the pointer swap.
#[derive(Debug)]
pub struct SnapshotSlot {
    inner: Mutex<Published>,
}

#[derive(Debug)]
struct Published {
    version: u64,
    step: usize,
    grid: Arc<SurfaceGrid>,
}

impl Default for SnapshotSlot {
    fn default() -> Self {
        Self::new(Arc::new(SurfaceGrid {
            points: Vec::new(),
            normals: Vec::new(),
            neighbours: Arc::new(Vec::new()),
        }))
    }
}

impl SnapshotSlot {
    /// A slot holding `initial` (version 0, step 0).
    pub fn new(initial: Arc<SurfaceGrid>) -> Self {
        Self {
            inner: Mutex::new(Published {
                version: 0,
                step: 0,
                grid: initial,
            }),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Published> {
        // A panic elsewhere cannot leave the pointer half-written: ignore poisoning.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Replaces the snapshot with `grid`, taken at integration step `step`.
    pub fn publish(&self, grid: Arc<SurfaceGrid>, step: usize) {
        let mut g = self.lock();
        g.version += 1;
        g.step = step;
        g.grid = grid;
    }

    /// The newest snapshot.
    pub fn latest(&self) -> Arc<SurfaceGrid> {
        Arc::clone(&self.lock().grid)
    }

    /// The newest snapshot with its version (number of publications) and step.
    pub fn latest_versioned(&self) -> (u64, usize, Arc<SurfaceGrid>) {
        let g = self.lock();
        (g.version, g.step, Arc::clone(&g.grid))
    }

    /// Number of publications so far.
    pub fn version(&self) -> u64 {
        self.lock().version
    }
}

/// A snapshot callback: receives each published grid (shared: keeping it is an `Arc` clone)
/// and its integration step.
pub type SnapshotCallback<'a> = &'a mut dyn FnMut(&Arc<SurfaceGrid>, usize);

/// Where a run reports its snapshots (every [`crate::ReconParams::snapshot_every`] steps
/// and once at the end). Both are optional; with neither, no snapshot is built.
#[derive(Default)]
pub struct Observers<'a> {
    /// A slot to swap each snapshot into.
    pub slot: Option<&'a SnapshotSlot>,
    /// A callback receiving each snapshot and its step number.
    pub callback: Option<SnapshotCallback<'a>>,
}

impl Observers<'_> {
    /// Whether anything listens.
    pub fn is_active(&self) -> bool {
        self.slot.is_some() || self.callback.is_some()
    }
}
