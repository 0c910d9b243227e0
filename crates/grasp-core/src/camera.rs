//! The pinhole camera model (no distortion; `vision` adds distortion and file loading).

use crate::error::{CoreError, finite};
use crate::math::{Point3, Unit, Vector3};
use crate::pose::Pose;

/// An ideal pinhole camera: intrinsics in pixels and its pose in the `world` frame.
///
/// The `camera` frame is the optical frame of ROS/OpenCV: origin at the centre of
/// projection, +z along the optical axis (out of the lens), +x to the image right, +y to the
/// image bottom. `pose` is `T_world_camera` (the camera frame expressed in `world`). Pixel
/// coordinates `(u, v)` have their origin at the top-left corner of the top-left pixel;
/// `u` grows to the right, `v` downwards; a pixel's centre is at `(i + 0.5, j + 0.5)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point, x (pixels).
    pub cx: f64,
    /// Principal point, y (pixels).
    pub cy: f64,
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// `T_world_camera`.
    pub pose: Pose,
}

impl Camera {
    /// Most pixels of an image (width × height): 100 million (a 12 000 × 8 000 photo;
    /// each gray image of that size takes 100 MB, and the pipeline holds ~13).
    pub const MAX_PIXELS: u64 = 100_000_000;

    /// A camera; errors on non-finite or non-positive focal lengths, a non-finite principal
    /// point or pose, or an empty image or one over [`MAX_PIXELS`](Self::MAX_PIXELS).
    pub fn new(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        width: u32,
        height: u32,
        pose: Pose,
    ) -> Result<Self, CoreError> {
        for (what, v) in [("fx", fx), ("fy", fy)] {
            finite(what, v)?;
            if v <= 0.0 {
                return Err(CoreError::OutOfRange {
                    what,
                    value: v,
                    expected: "> 0",
                });
            }
        }
        finite("cx", cx)?;
        finite("cy", cy)?;
        if width == 0 || height == 0 {
            return Err(CoreError::OutOfRange {
                what: "image size",
                value: f64::from(width.min(height)),
                expected: "width and height > 0",
            });
        }
        let pixels = u64::from(width) * u64::from(height);
        if pixels > Self::MAX_PIXELS {
            return Err(CoreError::OutOfRange {
                what: "image pixels (width × height)",
                value: pixels as f64,
                expected: "at most Camera::MAX_PIXELS = 100 000 000",
            });
        }
        for v in pose
            .translation
            .vector
            .iter()
            .chain(pose.rotation.coords.iter())
        {
            finite("camera pose", *v)?;
        }
        Ok(Self {
            fx,
            fy,
            cx,
            cy,
            width,
            height,
            pose,
        })
    }

    /// Projects a `world` point to pixel coordinates; `None` if the point is not strictly in
    /// front of the camera (z ≤ 0 in the camera frame). The result may lie outside the image.
    ///
    /// ```
    /// use grasp_core::{Camera, Point3, Pose};
    /// let cam = Camera::new(500.0, 500.0, 320.0, 240.0, 640, 480, Pose::identity()).unwrap();
    /// let (u, v) = cam.project(&Point3::new(0.1, 0.0, 1.0)).unwrap();
    /// assert!((u - 370.0).abs() < 1e-12 && (v - 240.0).abs() < 1e-12);
    /// ```
    pub fn project(&self, point_world: &Point3) -> Option<(f64, f64)> {
        let p = self.pose.inverse_transform_point(point_world);
        if p.z <= 0.0 {
            return None;
        }
        Some((self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }

    /// Whether pixel coordinates fall inside the image rectangle `[0, width) × [0, height)`.
    pub fn contains_pixel(&self, u: f64, v: f64) -> bool {
        u >= 0.0 && v >= 0.0 && u < f64::from(self.width) && v < f64::from(self.height)
    }

    /// The viewing ray through pixel `(u, v)`: origin = camera centre and unit direction,
    /// both in `world`.
    pub fn ray(&self, u: f64, v: f64) -> (Point3, Unit<Vector3>) {
        let d = Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0);
        let origin = Point3::from(self.pose.translation.vector);
        (origin, Unit::new_normalize(self.pose.rotation * d))
    }

    /// The optical axis (+z of the camera frame) in `world`.
    pub fn optical_axis(&self) -> Unit<Vector3> {
        Unit::new_normalize(self.pose.rotation * Vector3::z())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose_from_xyz_rpy;

    #[test]
    fn ray_and_projection_are_inverse() {
        let pose = pose_from_xyz_rpy([0.2, -0.1, 0.5], [2.9, 0.3, -0.7]);
        let cam = Camera::new(610.0, 605.0, 321.5, 238.0, 640, 480, pose).unwrap();
        for (u, v) in [(0.0, 0.0), (100.5, 400.25), (639.0, 10.0)] {
            let (o, d) = cam.ray(u, v);
            let p = o + d.into_inner() * 0.73;
            let (u2, v2) = cam.project(&p).unwrap();
            assert!((u - u2).abs() < 1e-9 && (v - v2).abs() < 1e-9);
        }
        let behind = Point3::from(pose.translation.vector) - cam.optical_axis().into_inner();
        assert!(cam.project(&behind).is_none());
    }

    #[test]
    fn degenerate_intrinsics_are_rejected() {
        assert!(matches!(
            Camera::new(0.0, 1.0, 0.0, 0.0, 1, 1, Pose::identity()),
            Err(CoreError::OutOfRange { what: "fx", .. })
        ));
        assert!(matches!(
            Camera::new(1.0, 1.0, f64::NAN, 0.0, 1, 1, Pose::identity()),
            Err(CoreError::NonFinite { what: "cx", .. })
        ));
        assert!(Camera::new(1.0, 1.0, 0.0, 0.0, 0, 1, Pose::identity()).is_err());
    }
}
