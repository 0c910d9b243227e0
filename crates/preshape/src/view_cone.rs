//! One view's bounding-box cone (thesis Sec. 3.2.3): the camera centre and the rays through
//! the four corners of the object's bounding box in that image.

use grasp_core::{Point3, Vector3};

use crate::error::{PreshapeError, check_finite};

/// The cone of one view in `world` (m): the camera's centre of projection and the four rays
/// from it through the bounding-box corners of the object's silhouette.
///
/// `corner_rays` are given **in order around the box** (clockwise or counter-clockwise as
/// seen by the camera: both are accepted); their lengths are irrelevant. Adjacent rays
/// `corner_rays[k]`, `corner_rays[(k + 1) % 4]` span one bounding plane of eq. (3.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViewCone {
    /// Camera centre of projection in `world` (m).
    pub camera_center: Point3,
    /// Directions in `world` of the rays through the four box corners, in order around the
    /// box.
    pub corner_rays: [Vector3; 4],
}

impl ViewCone {
    /// The central ray: the mean of the four unit corner rays (inside the cone).
    pub fn central_ray(&self) -> Vector3 {
        self.corner_rays
            .iter()
            .map(|r| r.normalize())
            .sum::<Vector3>()
            / 4.0
    }

    /// Checks finiteness and non-zero rays; `view` is the index used in errors.
    pub(crate) fn validate(&self, view: usize) -> Result<(), PreshapeError> {
        check_finite("camera centre of view", view, self.camera_center.iter())?;
        for r in &self.corner_rays {
            check_finite("corner ray of view", view, r.iter())?;
            if r.norm() == 0.0 {
                return Err(PreshapeError::ZeroDirection {
                    what: "corner ray of view",
                    index: view,
                });
            }
        }
        Ok(())
    }

    /// The same cone moved by the rigid motion `iso` (`world` → `world`).
    pub fn transformed(&self, iso: &grasp_core::Isometry3) -> Self {
        Self {
            camera_center: iso * self.camera_center,
            corner_rays: self.corner_rays.map(|r| iso * r),
        }
    }
}
