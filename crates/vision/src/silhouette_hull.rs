//! The visual hull of the silhouettes, as a [`grasp_core::VisualHull`] oracle.
//!
//! A point is **inside** iff, in every view, it is in front of the camera and projects onto
//! a silhouette pixel. A point that projects **outside an image counts as outside** the hull:
//! every view is assumed to see the whole object (a silhouette touching the border is warned
//! about at extraction), so leaving the field of view means leaving the object.
//!
//! The signed distance (optional, [`SilhouetteHull::with_signed_distance`]) is, per view, the
//! Euclidean distance transform of the silhouette (imageproc), negative inside, converted to
//! metres at the point's depth (`d_px · z / f`); the hull's is the maximum over the views
//! (the intersection of the view cones).

use grasp_core::{Point3, VisualHull};
use image::{GrayImage, Luma};

use crate::camera_model::CameraModel;
use crate::error::VisionError;
use crate::silhouette::Silhouette;

#[derive(Debug, Clone)]
struct HullView {
    camera: CameraModel,
    world_to_camera: grasp_core::Pose,
    inside: Vec<bool>,
    signed_px: Option<Vec<f32>>,
}

/// The visual hull of a set of calibrated silhouettes (`world` frame).
#[derive(Debug, Clone)]
pub struct SilhouetteHull {
    views: Vec<HullView>,
}

impl SilhouetteHull {
    /// A hull from cameras and their silhouettes (same order). Errors when the counts or the
    /// mask sizes disagree with the cameras, or on fewer than one view.
    pub fn new(cameras: &[CameraModel], silhouettes: &[Silhouette]) -> Result<Self, VisionError> {
        Self::build(cameras, silhouettes, false)
    }

    /// Like [`SilhouetteHull::new`], also computing the signed distance fields.
    pub fn with_signed_distance(
        cameras: &[CameraModel],
        silhouettes: &[Silhouette],
    ) -> Result<Self, VisionError> {
        Self::build(cameras, silhouettes, true)
    }

    fn build(
        cameras: &[CameraModel],
        silhouettes: &[Silhouette],
        sdf: bool,
    ) -> Result<Self, VisionError> {
        if cameras.is_empty() || cameras.len() != silhouettes.len() {
            return Err(VisionError::TooFewViews {
                operation: "visual hull (one silhouette per camera)",
                needed: cameras.len().max(1),
                found: silhouettes.len(),
            });
        }
        let mut views = Vec::with_capacity(cameras.len());
        for (view, (camera, s)) in cameras.iter().zip(silhouettes).enumerate() {
            let (w, h) = s.mask.dimensions();
            if (w, h) != (camera.pinhole.width, camera.pinhole.height) {
                return Err(VisionError::ImageSize {
                    view,
                    width: camera.pinhole.width,
                    height: camera.pinhole.height,
                    found_width: w,
                    found_height: h,
                });
            }
            let inside: Vec<bool> = s.mask.as_raw().iter().map(|&p| p != 0).collect();
            let signed_px = sdf.then(|| signed_distance_px(&s.mask));
            views.push(HullView {
                camera: *camera,
                world_to_camera: camera.pinhole.pose.inverse(),
                inside,
                signed_px,
            });
        }
        Ok(Self { views })
    }

    /// Number of views.
    pub fn len(&self) -> usize {
        self.views.len()
    }

    /// Whether there are no views (never true for a constructed hull).
    pub fn is_empty(&self) -> bool {
        self.views.is_empty()
    }

    #[inline]
    fn pixel(view: &HullView, p: &Point3) -> Option<(usize, f64)> {
        let pc = view.world_to_camera * p;
        let (u, v) = view.camera.project_camera_frame(&pc)?;
        let (w, h) = (
            view.camera.pinhole.width as f64,
            view.camera.pinhole.height as f64,
        );
        if !(u >= 0.0 && v >= 0.0 && u < w && v < h) {
            return None;
        }
        Some((
            v as usize * view.camera.pinhole.width as usize + u as usize,
            pc.z,
        ))
    }
}

/// Signed Euclidean distance (pixels) to the silhouette boundary: negative inside.
fn signed_distance_px(mask: &GrayImage) -> Vec<f32> {
    let outside_dist = imageproc::distance_transform::euclidean_squared_distance_transform(mask);
    let inverted = GrayImage::from_fn(mask.width(), mask.height(), |x, y| {
        Luma([if mask.get_pixel(x, y)[0] == 0 { 255 } else { 0 }])
    });
    let inside_dist =
        imageproc::distance_transform::euclidean_squared_distance_transform(&inverted);
    outside_dist
        .as_raw()
        .iter()
        .zip(inside_dist.as_raw())
        .zip(mask.as_raw())
        .map(|((o, i), m)| {
            if *m != 0 {
                -(i.sqrt() as f32) + 0.5
            } else {
                o.sqrt() as f32 - 0.5
            }
        })
        .collect()
}

impl VisualHull for SilhouetteHull {
    fn contains(&self, point: &Point3) -> bool {
        self.views
            .iter()
            .all(|v| Self::pixel(v, point).is_some_and(|(i, _)| v.inside[i]))
    }

    fn contains_batch(&self, points: &[Point3], inside: &mut [bool]) {
        for out in inside.iter_mut().take(points.len()) {
            *out = true;
        }
        for v in &self.views {
            for (p, out) in points.iter().zip(inside.iter_mut()) {
                if *out {
                    *out = Self::pixel(v, p).is_some_and(|(i, _)| v.inside[i]);
                }
            }
        }
    }

    fn signed_distance(&self, point: &Point3) -> Option<f64> {
        let mut best = f64::NEG_INFINITY;
        for v in &self.views {
            let sdf = v.signed_px.as_ref()?;
            let d = match Self::pixel(v, point) {
                Some((i, z)) => f64::from(sdf[i]) * z / v.camera.pinhole.fx,
                None => return Some(f64::INFINITY),
            };
            best = best.max(d);
        }
        Some(best)
    }
}
