//! # vision
//!
//! Thesis Sec. 3.2.1–3.2.2: the eye-in-hand camera's acquisition stations (one top view and
//! two circles, n_img = 13), images (synthetic renders of a mesh, or real photos with a
//! camera file), silhouettes by a self-tuned threshold (grey) or against the table's colours
//! (photos), dilation/erosion, bounding boxes,
//! the least-squares triangulation of the object's centre, and the visual-hull membership
//! oracle ([`SilhouetteHull`], a [`grasp_core::VisualHull`]) that drives the reconstruction.
//!
//! Frames: `world` is the object mesh's own frame (z up); cameras are optical frames
//! (z forward, x right, y down) with poses `T_world_camera`. Pixels: origin at the top-left
//! corner, pixel centres at `i + 0.5`.
//!
//! ```
//! use grasp_core::{Camera, Point3, VisualHull};
//! use triangle_mesh::TriangleMesh;
//! use vision::{acquisition_stations, extract_silhouette, render_views, CameraModel, SceneParams,
//!              SilhouetteHull, SilhouetteParams, StationParams};
//!
//! let ball = TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.05), 0.05, 24, 48);
//! let stations = acquisition_stations(&Point3::new(0.0, 0.0, 0.05), &StationParams::default()).unwrap();
//! let cameras: Vec<CameraModel> = stations
//!     .iter()
//!     .map(|s| CameraModel::pinhole(Camera::new(300.0, 300.0, 160.0, 120.0, 320, 240, s.camera_pose).unwrap()))
//!     .collect();
//! let views = render_views(&ball, &cameras, &SceneParams::default()).unwrap();
//! let silhouettes: Vec<_> = views
//!     .iter()
//!     .enumerate()
//!     .map(|(i, v)| extract_silhouette(&v.image, i, &SilhouetteParams::default()).unwrap())
//!     .collect();
//! let hull = SilhouetteHull::new(&cameras, &silhouettes).unwrap();
//! assert!(hull.contains(&Point3::new(0.0, 0.0, 0.05)));
//! assert!(!hull.contains(&Point3::new(0.0, 0.0, 0.12)));
//! ```

mod binary_morphology;
mod calibration_error;
mod camera_model;
mod colour_silhouette;
mod detection;
mod error;
mod gaussian_blur;
mod image_source;
mod photo_look;
mod renderer;
mod run_components;
mod silhouette;
mod silhouette_hull;
mod stations;
mod triangulation;
mod view_geometry;

pub use calibration_error::CalibrationError;
pub use camera_model::{CameraModel, Distortion};
pub use colour_silhouette::{ColourSegmentation, extract_colour_silhouette, view_silhouette};
pub use detection::{Detection, center_over, detect_object};
pub use error::VisionError;
/// The image types of the views (8-bit grey, and 8-bit sRGB colour), re-exported so a caller
/// builds views without naming the `image` crate.
pub use image::{GrayImage, RgbImage};
pub use image_source::{
    CameraFileView, LoadedView, MAX_CAMERA_FILE_BYTES, camera_file_toml, load_masks, load_views,
    load_views_from_str,
};
pub use photo_look::PhotoLook;
pub use renderer::{RenderedView, SceneLook, SceneParams, Shadow, render_mask, render_views};
pub use silhouette::{
    BoundingBox, Polarity, Silhouette, SilhouetteParams, extract_silhouette, mask_iou,
};
pub use silhouette_hull::SilhouetteHull;
pub use stations::{MAX_VIEWS, Station, StationKind, StationParams, acquisition_stations, look_at};
pub use triangulation::{Triangulation, optical_axes_meeting, triangulate_rays};
pub use view_geometry::{boundary_rays, bounding_box_rays, centroid_ray, pixel_corner_hull};
