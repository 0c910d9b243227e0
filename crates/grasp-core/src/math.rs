//! Math aliases: everything is `f64` nalgebra fixed-size geometry.

pub use nalgebra::{Quaternion as NQuaternion, Unit};

/// A 3-vector (m, m/s, N, … as the using type documents).
pub type Vector3 = nalgebra::Vector3<f64>;
/// A 6-vector, `[linear; angular]` by the project's convention.
pub type Vector6 = nalgebra::Vector6<f64>;
/// A point in 3-space (m); the frame is named by the using type.
pub type Point3 = nalgebra::Point3<f64>;
/// A 3×3 matrix.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// A rigid transform (rotation + translation).
pub type Isometry3 = nalgebra::Isometry3<f64>;
/// A unit quaternion rotation.
pub type UnitQuaternion = nalgebra::UnitQuaternion<f64>;
/// A rotation matrix.
pub type Rotation3 = nalgebra::Rotation3<f64>;
/// A translation.
pub type Translation3 = nalgebra::Translation3<f64>;

/// The skew-symmetric matrix `S(v)` with `S(v) w = v × w` (thesis Ch. 4 notation).
///
/// ```
/// use grasp_core::{skew, Vector3};
/// let v = Vector3::new(1.0, 2.0, 3.0);
/// let w = Vector3::new(-0.5, 0.25, 4.0);
/// assert!((skew(&v) * w - v.cross(&w)).norm() < 1e-15);
/// ```
pub fn skew(v: &Vector3) -> Matrix3 {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// A (not necessarily unit) quaternion.
pub type Quaternion = NQuaternion<f64>;
