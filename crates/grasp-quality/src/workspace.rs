//! The caller-provided scratch space of the quality measures (allocation-free hot loops).

use crate::convex_hull::{ConvexHull, MAX_DIM};

/// Reusable buffers for [`crate::li_sastry_measures`], [`crate::ferrari_canny`] and friends:
/// keep one per thread and pass it to every call; after warm-up no call allocates.
#[derive(Debug, Clone, Default)]
pub struct QualityWorkspace {
    /// Grasp-matrix columns or primitive wrenches of the last call.
    pub(crate) wrenches: Vec<[f64; MAX_DIM]>,
    /// Minkowski-sum points of the L∞ grasp wrench space.
    pub(crate) minkowski: Vec<[f64; MAX_DIM]>,
    /// The Quickhull workspace (and the last hull).
    pub(crate) hull: ConvexHull,
}

impl QualityWorkspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// The hull computed by the last Q3 / GWS call (for inspection and tests): after
    /// [`crate::ferrari_canny`] the hull of the wrenches its pruned search added
    /// ([`ConvexHull::is_complete`] false), after [`crate::ferrari_canny_full_hull`] and
    /// [`crate::gws_volume`] the hull of all of them.
    pub fn hull(&self) -> &ConvexHull {
        &self.hull
    }

    /// The wrenches (primitive wrenches or grasp-matrix columns, first `dim` entries) of
    /// the last call.
    pub fn wrenches(&self) -> &[[f64; MAX_DIM]] {
        &self.wrenches
    }
}
