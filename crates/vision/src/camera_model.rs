//! The camera model of the eye-in-hand camera: pinhole intrinsics plus optional
//! radial–tangential ("plumb bob") distortion, loadable from a ROS `camera_info` YAML.
//!
//! Distortion (Brown–Conrady, as OpenCV and ROS): for normalised coordinates
//! `(x, y) = (X/Z, Y/Z)` in the `camera` frame and `r² = x² + y²`,
//! `x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2x²)`,
//! `y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2y²) + 2 p2 x y`,
//! then `u = fx x_d + cx`, `v = fy y_d + cy`. Back-projection inverts the distortion by
//! Newton iterations.

use std::path::Path;

use grasp_core::{Camera, Point3, Pose, Unit, Vector3};
use serde::Deserialize;

use crate::error::VisionError;

/// Lens distortion.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Distortion {
    /// An ideal pinhole.
    #[default]
    None,
    /// Radial–tangential (ROS `plumb_bob`) coefficients `k1, k2, p1, p2, k3`.
    RadialTangential {
        /// Radial r².
        k1: f64,
        /// Radial r⁴.
        k2: f64,
        /// Tangential 1.
        p1: f64,
        /// Tangential 2.
        p2: f64,
        /// Radial r⁶.
        k3: f64,
    },
}

impl Distortion {
    /// Distorts normalised coordinates.
    pub fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        match *self {
            Distortion::None => (x, y),
            Distortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                let r2 = x * x + y * y;
                let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
                (
                    x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                    y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
                )
            }
        }
    }

    /// Inverts [`Distortion::apply`] by Newton's method (numerical 2×2 Jacobian); returns
    /// the undistorted coordinates.
    pub fn remove(&self, xd: f64, yd: f64) -> (f64, f64) {
        if matches!(self, Distortion::None) {
            return (xd, yd);
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..30 {
            let (fx, fy) = self.apply(x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            if ex.abs() < 1e-15 && ey.abs() < 1e-15 {
                break;
            }
            let h = 1e-7;
            let (ax, ay) = self.apply(x + h, y);
            let (bx, by) = self.apply(x, y + h);
            let (j11, j21, j12, j22) = ((ax - fx) / h, (ay - fy) / h, (bx - fx) / h, (by - fy) / h);
            let det = j11 * j22 - j12 * j21;
            if det.abs() < 1e-12 {
                break;
            }
            x -= (j22 * ex - j12 * ey) / det;
            y -= (-j21 * ex + j11 * ey) / det;
        }
        (x, y)
    }
}

/// A calibrated camera: pinhole [`Camera`] (intrinsics, image size, `T_world_camera`) plus
/// its [`Distortion`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraModel {
    /// Pinhole intrinsics and pose.
    pub pinhole: Camera,
    /// Lens distortion.
    pub distortion: Distortion,
}

impl CameraModel {
    /// An undistorted camera.
    pub fn pinhole(camera: Camera) -> Self {
        Self {
            pinhole: camera,
            distortion: Distortion::None,
        }
    }

    /// The same camera at another pose.
    pub fn with_pose(&self, pose: Pose) -> Self {
        Self {
            pinhole: Camera {
                pose,
                ..self.pinhole
            },
            ..*self
        }
    }

    /// The camera centre in `world`.
    pub fn center(&self) -> Point3 {
        Point3::from(self.pinhole.pose.translation.vector)
    }

    /// Projects a `world` point to pixels; `None` behind the camera (z ≤ 0).
    pub fn project(&self, p_world: &Point3) -> Option<(f64, f64)> {
        self.project_camera_frame(&self.pinhole.pose.inverse_transform_point(p_world))
    }

    /// Projects a point already in the `camera` frame (no pose transform).
    #[inline]
    pub fn project_camera_frame(&self, p: &Point3) -> Option<(f64, f64)> {
        if p.z <= 0.0 {
            return None;
        }
        let (xd, yd) = self.distortion.apply(p.x / p.z, p.y / p.z);
        Some((
            self.pinhole.fx * xd + self.pinhole.cx,
            self.pinhole.fy * yd + self.pinhole.cy,
        ))
    }

    /// The unit viewing ray through pixel `(u, v)`, in `world`: (camera centre, direction).
    pub fn ray(&self, u: f64, v: f64) -> (Point3, Unit<Vector3>) {
        let (x, y) = self.distortion.remove(
            (u - self.pinhole.cx) / self.pinhole.fx,
            (v - self.pinhole.cy) / self.pinhole.fy,
        );
        let d = self.pinhole.pose.rotation * Vector3::new(x, y, 1.0);
        (self.center(), Unit::new_normalize(d))
    }

    /// Loads intrinsics and distortion from a ROS `camera_info` YAML file
    /// (`image_width`, `image_height`, `camera_matrix.data` row-major 3×3,
    /// `distortion_model` `plumb_bob` or `none`, `distortion_coefficients.data`); the pose
    /// is given separately (`T_world_camera`).
    pub fn from_camera_info_file(path: &Path, pose: Pose) -> Result<Self, VisionError> {
        let io = |source| VisionError::Io {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > crate::MAX_CAMERA_FILE_BYTES {
            return Err(VisionError::Parse {
                path: path.to_path_buf(),
                message: format!(
                    "{size} bytes: a camera_info file is at most {} bytes (MAX_CAMERA_FILE_BYTES)",
                    crate::MAX_CAMERA_FILE_BYTES
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_camera_info_yaml(&text, pose).map_err(|e| match e {
            VisionError::Parse { message, .. } => VisionError::Parse {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })
    }

    /// The intrinsics and distortion as a ROS `camera_info` YAML text (the fields
    /// [`CameraModel::from_camera_info_yaml`] reads, plus the identity rectification and the
    /// projection matrix ROS tools expect); `camera_name` names the camera. The pose is not
    /// part of a `camera_info`.
    pub fn to_camera_info_yaml(&self, camera_name: &str) -> String {
        let c = &self.pinhole;
        let (model, d) = match self.distortion {
            Distortion::None => ("plumb_bob", [0.0; 5]),
            Distortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                ("plumb_bob", [k1, k2, p1, p2, k3])
            }
        };
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "image_width: {w}\nimage_height: {h}\ncamera_name: {camera_name}\n\
             camera_matrix:\n  rows: 3\n  cols: 3\n  data: [{k}]\n\
             distortion_model: {model}\n\
             distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [{d}]\n\
             rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n\
             projection_matrix:\n  rows: 3\n  cols: 4\n  data: [{p}]\n",
            w = c.width,
            h = c.height,
            k = list(&[c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0]),
            d = list(&d),
            p = list(&[
                c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0
            ]),
        )
    }

    /// [`CameraModel::from_camera_info_file`] on YAML text.
    pub fn from_camera_info_yaml(yaml: &str, pose: Pose) -> Result<Self, VisionError> {
        #[derive(Deserialize)]
        struct Mat {
            data: Vec<f64>,
        }
        #[derive(Deserialize)]
        struct Info {
            image_width: u32,
            image_height: u32,
            camera_matrix: Mat,
            #[serde(default)]
            distortion_model: Option<String>,
            #[serde(default)]
            distortion_coefficients: Option<Mat>,
        }
        let parse = |message: String| VisionError::Parse {
            path: "<camera_info>".into(),
            message,
        };
        let info: Info = serde_norway::from_str(yaml).map_err(|e| parse(e.to_string()))?;
        let k = &info.camera_matrix.data;
        if k.len() != 9 {
            return Err(parse(format!(
                "camera_matrix.data has {} entries, expected 9",
                k.len()
            )));
        }
        let camera = Camera::new(
            k[0],
            k[4],
            k[2],
            k[5],
            info.image_width,
            info.image_height,
            pose,
        )?;
        let coeffs = info
            .distortion_coefficients
            .map(|m| m.data)
            .unwrap_or_default();
        if coeffs.iter().any(|c| !c.is_finite()) {
            return Err(parse("non-finite distortion coefficient".into()));
        }
        let model = info.distortion_model.unwrap_or_else(|| "plumb_bob".into());
        let distortion = match model.as_str() {
            _ if coeffs.iter().all(|&c| c == 0.0) => Distortion::None,
            "plumb_bob" | "radtan" => {
                let c = |i: usize| coeffs.get(i).copied().unwrap_or(0.0);
                Distortion::RadialTangential {
                    k1: c(0),
                    k2: c(1),
                    p1: c(2),
                    p2: c(3),
                    k3: c(4),
                }
            }
            other => {
                return Err(parse(format!(
                    "distortion model `{other}` is not supported (plumb_bob is)"
                )));
            }
        };
        Ok(Self {
            pinhole: camera,
            distortion,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const YAML: &str = "image_width: 640\nimage_height: 480\ncamera_name: eye\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [525.0, 0.0, 319.5, 0.0, 520.0, 239.5, 0.0, 0.0, 1.0]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.12, -0.25, 0.001, -0.002, 0.05]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";

    #[test]
    fn camera_info_round_trip_through_distortion() {
        let pose = grasp_core::pose_from_xyz_rpy([0.1, 0.2, 0.5], [3.0, 0.1, 0.2]);
        let cam = CameraModel::from_camera_info_yaml(YAML, pose).unwrap();
        assert_eq!(cam.pinhole.fx, 525.0);
        assert_eq!(cam.pinhole.cy, 239.5);
        assert!(matches!(cam.distortion, Distortion::RadialTangential { k1, .. } if k1 == 0.12));
        for (u, v) in [(10.0, 20.0), (320.0, 240.0), (600.5, 400.25)] {
            let (o, d) = cam.ray(u, v);
            let (u2, v2) = cam.project(&(o + d.into_inner() * 0.8)).unwrap();
            assert!(
                (u - u2).abs() < 1e-8 && (v - v2).abs() < 1e-8,
                "({u},{v}) -> ({u2},{v2})"
            );
        }
        let bad = YAML.replace("525.0, 0.0, 319.5", "0.0, 0.0, 319.5");
        assert!(matches!(
            CameraModel::from_camera_info_yaml(&bad, pose),
            Err(VisionError::Core(_))
        ));
        let fisheye = YAML.replace("plumb_bob", "equidistant");
        assert!(matches!(
            CameraModel::from_camera_info_yaml(&fisheye, pose),
            Err(VisionError::Parse { .. })
        ));
        assert!(CameraModel::from_camera_info_yaml("image_width: [", pose).is_err());
    }
}
