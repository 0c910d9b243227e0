//! The crate's error type: one enum for every fallible function of `preshape`.

/// Errors of `preshape`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PreshapeError {
    /// A parameter was NaN, infinite or out of its admissible range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// An input coordinate was NaN or infinite.
    #[error("{what} #{index} is not finite (NaN or infinite coordinate)")]
    NonFinite {
        /// Which input (e.g. "camera centre", "boundary ray direction").
        what: &'static str,
        /// Index of the offending item in its list.
        index: usize,
    },
    /// A direction (corner ray, boundary ray, plane normal) had zero length.
    #[error("{what} #{index} has zero length")]
    ZeroDirection {
        /// Which input.
        what: &'static str,
        /// Index of the offending item in its list.
        index: usize,
    },
    /// A list that must not be empty was empty.
    #[error("no {what} given: at least one is needed")]
    EmptyInput {
        /// Which list.
        what: &'static str,
    },
    /// Two lists that must have the same length do not.
    #[error("{what}: {left} vs {right} entries")]
    LengthMismatch {
        /// Which lists.
        what: &'static str,
        /// Length of the first list.
        left: usize,
        /// Length of the second list.
        right: usize,
    },
    /// A view's four corner rays do not span a proper convex cone.
    #[error("view {view}: degenerate bounding-box cone: {reason}")]
    DegenerateView {
        /// Index of the view.
        view: usize,
        /// What is wrong, in words.
        reason: &'static str,
    },
    /// The halfspaces `A x ≤ d` bound no finite polyhedron (eq. (3.1)).
    #[error(
        "the bounding planes of {views} view(s) do not bound a finite polyhedron: at least 2 \
         views from different directions are needed ({})",
        more_views_hint(*needed_more)
    )]
    UnboundedPolyhedron {
        /// Number of views the system came from (rows / 4).
        views: usize,
        /// How many more views are needed at least (0 when there are enough views but they
        /// all look from one direction / share one centre).
        needed_more: usize,
    },
    /// The halfspaces `A x ≤ d` have an empty (or flat) intersection.
    #[error(
        "the bounding planes have no common interior (Chebyshev radius {inscribed_radius:e} m): \
         the views' bounding boxes are inconsistent (more than one object in view, or an \
         object whose silhouette falls apart into pieces: each view keeps its largest blob)"
    )]
    EmptyPolyhedron {
        /// The best (signed) inscribed-ball radius the LP found (m); ≤ 0 means empty.
        inscribed_radius: f64,
    },
    /// The interior-point LP (clarabel) did not converge.
    #[error("interior-point LP failed: {status}")]
    LinearProgram {
        /// Solver status, in words.
        status: String,
    },
    /// The dual convex hull could not be computed.
    #[error("dual convex hull failed: {reason}")]
    ConvexHull {
        /// Why, in words.
        reason: String,
    },
    /// A computed vertex violates `A x ≤ d` by more than the tolerance (a numerical failure).
    #[error(
        "polyhedron vertex {vertex} violates plane {plane} by {violation:e} m (tolerance {tolerance:e} m)"
    )]
    VertexOutside {
        /// Vertex index.
        vertex: usize,
        /// Plane (row) index.
        plane: usize,
        /// `a·x − d` (m).
        violation: f64,
        /// The admissible violation (m).
        tolerance: f64,
    },
    /// Too few points for moments (an ellipsoid needs 4 non-coplanar vertices).
    #[error("moments need at least {needed} points, got {found}")]
    TooFewPoints {
        /// Minimum count.
        needed: usize,
        /// Actual count.
        found: usize,
    },
    /// The pseudo-inertia tensor is (near) singular: the vertices are (near) coplanar.
    #[error(
        "degenerate pseudo-inertia tensor (eigenvalues {eigenvalues:?} m²): the points are \
         (near) coplanar or collinear"
    )]
    DegenerateMoments {
        /// Eigenvalues of `I` (m²), descending.
        eigenvalues: [f64; 3],
    },
    /// The initial grasp needs 2 to 5 fingers.
    #[error("initial grasp needs 2 ≤ n_fingers ≤ 5, got {n_fingers}")]
    FingerCount {
        /// The requested number of fingers.
        n_fingers: usize,
    },
    /// An error from the shared vocabulary crate.
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
}

/// The tail of the [`PreshapeError::UnboundedPolyhedron`] message.
fn more_views_hint(needed_more: usize) -> String {
    if needed_more > 0 {
        format!("add {needed_more} more view(s)")
    } else {
        "the views all share one camera centre or one viewing direction; add a view from \
         a different direction"
            .to_owned()
    }
}

impl PreshapeError {
    /// The unbounded-polyhedron error for a system of `rows` halfspaces (4 per view).
    pub(crate) fn unbounded(rows: usize) -> Self {
        let views = rows.div_ceil(4);
        Self::UnboundedPolyhedron {
            views,
            needed_more: 2usize.saturating_sub(views),
        }
    }
}

/// Checks that every coordinate of `v` is finite.
pub(crate) fn check_finite<'a>(
    what: &'static str,
    index: usize,
    v: impl IntoIterator<Item = &'a f64>,
) -> Result<(), PreshapeError> {
    if v.into_iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(PreshapeError::NonFinite { what, index })
    }
}
