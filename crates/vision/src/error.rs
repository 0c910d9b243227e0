//! The crate's error type.

use std::path::PathBuf;

/// Errors of `vision`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VisionError {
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
    /// An error from the shared vocabulary crate (e.g. a degenerate camera).
    #[error(transparent)]
    Core(#[from] grasp_core::CoreError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its contents are invalid.
    #[error("{path}: {message}")]
    Parse {
        /// The path (or `<string>`).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An image could not be decoded or encoded.
    #[error("{path}: {message}")]
    Image {
        /// The path.
        path: PathBuf,
        /// What the codec said.
        message: String,
    },
    /// An image's size differs from its camera's intrinsics.
    #[error(
        "view {view}: image is {found_width}×{found_height} but the camera is {width}×{height}"
    )]
    ImageSize {
        /// View index.
        view: usize,
        /// Camera width.
        width: u32,
        /// Camera height.
        height: u32,
        /// Image width.
        found_width: u32,
        /// Image height.
        found_height: u32,
    },
    /// The image has no pixels.
    #[error("view {view}: the image is empty")]
    EmptyImage {
        /// View index.
        view: usize,
    },
    /// The segmentation found no object (a uniform image, or nothing that stands out).
    #[error("view {view}: no object found (the image has no two distinct intensity classes)")]
    NoObject {
        /// View index.
        view: usize,
    },
    /// The object fills (nearly) the whole image: it cannot be told from the background.
    #[error(
        "view {view}: the foreground covers {fraction:.1}% of the image; the object cannot be separated from the background"
    )]
    AllForeground {
        /// View index.
        view: usize,
        /// Foreground share, in percent.
        fraction: f64,
    },
    /// The foreground reaches three or four image borders: the threshold split the
    /// background (e.g. a lighting gradient), not the object from it — the object is too
    /// small in the image to shape the histogram, or it is not in view.
    #[error(
        "view {view}: the foreground reaches {sides} of the 4 image borders, so the threshold split the background rather than finding an object (object too small in the image, or not in view)"
    )]
    BackgroundSplit {
        /// View index.
        view: usize,
        /// How many image borders the foreground touches (3 or 4).
        sides: u8,
    },
    /// The colour segmentation's "not the table" pixels reach three or four image borders:
    /// the table's colours, learned from `reference`, do not describe the background.
    #[error(
        "view {view}: the pixels unlike the table reach {sides} of the 4 image borders, so the table's colours (from {reference}) do not describe the background: the light changes across the table more than a shadow does, the object fills the view, or the border is not table; an empty-table photo from the same pose (`background` in the camera file) or the user's own masks (--mask-dir) avoid this"
    )]
    TableNotSeparated {
        /// View index.
        view: usize,
        /// How many image borders the object's pixels touch (3 or 4).
        sides: u8,
        /// What the table's colours were learned from.
        reference: &'static str,
    },
    /// The object is not in front of a camera (the camera looks away).
    #[error("view {view}: the object is not in front of the camera (it looks away)")]
    ObjectNotInView {
        /// View index.
        view: usize,
    },
    /// Too few views for the requested operation.
    #[error("{operation} needs at least {needed} views, got {found}")]
    TooFewViews {
        /// What was attempted.
        operation: &'static str,
        /// Minimum.
        needed: usize,
        /// Given.
        found: usize,
    },
    /// The rays are (near) parallel or the cameras coincide: the point is not determined.
    #[error(
        "triangulation is degenerate: the {count} rays are (near) parallel or the cameras coincide (condition {condition:.3e})"
    )]
    DegenerateRays {
        /// Number of rays.
        count: usize,
        /// Ratio of the smallest to the largest eigenvalue of the normal matrix.
        condition: f64,
    },
    /// A mesh could not be loaded or used.
    #[error(transparent)]
    Mesh(#[from] triangle_mesh::MeshError),
}
