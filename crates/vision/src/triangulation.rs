//! The object's centre by least-squares triangulation (thesis Sec. 3.2.3: the centre of mass
//! is first estimated, for a homogeneous density, from the silhouettes' centroids).
//!
//! For rays `o_i + t d_i` (unit `d_i`) the point closest to all of them in the least-squares
//! sense solves `Σ (I − d_i d_iᵀ) x = Σ (I − d_i d_iᵀ) o_i`.

use grasp_core::{Matrix3, Point3, Unit, Vector3};

use crate::error::VisionError;

/// The triangulated point and how well the rays agree.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Triangulation {
    /// The least-squares point (`world`, m).
    pub point: Point3,
    /// Root-mean-square distance from the point to the rays (m).
    pub rms_distance: f64,
    /// Largest distance from the point to a ray (m).
    pub max_distance: f64,
}

/// Triangulates the point closest to `rays` (origin, unit direction), all in `world`.
///
/// ```
/// use grasp_core::{Point3, Unit, Vector3};
/// let target = Point3::new(0.1, -0.2, 0.3);
/// let rays: Vec<_> = [Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 1.0), Point3::new(-1.0, 0.0, 2.0)]
///     .iter()
///     .map(|o| (*o, Unit::new_normalize(target - o)))
///     .collect();
/// let t = vision::triangulate_rays(&rays).unwrap();
/// assert!((t.point - target).norm() < 1e-12 && t.rms_distance < 1e-12);
/// ```
pub fn triangulate_rays(rays: &[(Point3, Unit<Vector3>)]) -> Result<Triangulation, VisionError> {
    if rays.len() < 2 {
        return Err(VisionError::TooFewViews {
            operation: "triangulation",
            needed: 2,
            found: rays.len(),
        });
    }
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for (o, d) in rays {
        if o.iter().chain(d.iter()).any(|v| !v.is_finite()) {
            return Err(VisionError::InvalidParameter {
                name: "ray",
                value: f64::NAN,
                expected: "finite origin and direction",
            });
        }
        let p = Matrix3::identity() - d.into_inner() * d.transpose();
        a += p;
        b += p * o.coords;
    }
    let eig = a.symmetric_eigenvalues();
    let condition = eig.min() / eig.max();
    if condition.is_nan() || condition <= 1e-8 {
        return Err(VisionError::DegenerateRays {
            count: rays.len(),
            condition,
        });
    }
    let x = a
        .cholesky()
        .ok_or(VisionError::DegenerateRays {
            count: rays.len(),
            condition,
        })?
        .solve(&b);
    let point = Point3::from(x);
    let dists: Vec<f64> = rays
        .iter()
        .map(|(o, d)| {
            let v = point - o;
            (v - d.into_inner() * v.dot(d)).norm()
        })
        .collect();
    let rms = (dists.iter().map(|d| d * d).sum::<f64>() / dists.len() as f64).sqrt();
    Ok(Triangulation {
        point,
        rms_distance: rms,
        max_distance: dists.iter().copied().fold(0.0, f64::max),
    })
}

/// Where the optical axes of `cameras` (each z axis of its optical frame, from its centre)
/// meet, in the least-squares sense ([`triangulate_rays`]): the point a set of photos was
/// aimed at. Errors on fewer than two cameras and on axes that do not meet (all parallel).
pub fn optical_axes_meeting(cameras: &[crate::CameraModel]) -> Result<Triangulation, VisionError> {
    let axes: Vec<(Point3, Unit<Vector3>)> = cameras
        .iter()
        .map(|c| {
            let axis = c.pinhole.pose.rotation * Vector3::z();
            (c.center(), Unit::new_normalize(axis))
        })
        .collect();
    triangulate_rays(&axes)
}
