//! Pictures of the stages, drawn over a camera view of the object (RGB images; the caller
//! saves them as PNG).

mod grasp_picture;
mod preshape_pictures;
mod reconstruction_pictures;

pub use grasp_picture::{GraspAnnotations, SCALE_BAR_M, annotate_grasp_picture, grasp_picture};
pub use preshape_pictures::{ellipsoid_overlay, silhouette_picture};
pub use reconstruction_pictures::{caption_picture, reticulum_picture};
