//! The swappable grasp-quality index.

use crate::contact::Contact;
use crate::error::CoreError;
use crate::math::Point3;

/// What a grasp-quality index is evaluated on: the contacts and the object's centre of
/// mass, all in one frame (normally `object` or `world`).
#[derive(Debug, Clone, Copy)]
pub struct GraspQuery<'a> {
    /// The contacts, normals outward.
    pub contacts: &'a [Contact],
    /// The object's (estimated) centre of mass; torques are taken about it.
    pub center_of_mass: Point3,
}

/// A grasp-quality index: a scalar, **larger is better**, computed from contacts on a
/// discretised surface (thesis Sec. 3.4: any such index can replace the proposed one).
///
/// Implementations must be deterministic and frame-invariant (a rigid motion of all
/// contacts and the centre of mass leaves the value unchanged). The planner takes any
/// implementor, so users can swap in their own:
///
/// ```
/// use grasp_core::{Contact, ContactModel, CoreError, GraspQualityIndex, GraspQuery, Point3, Vector3};
///
/// /// Mean distance of the contacts from the centre of mass, negated (closer is better).
/// struct Compactness;
/// impl GraspQualityIndex for Compactness {
///     fn name(&self) -> &str { "compactness" }
///     fn evaluate(&self, q: &GraspQuery<'_>) -> Result<f64, CoreError> {
///         if q.contacts.is_empty() {
///             return Err(CoreError::QualityUndefined { index: self.name().into(), reason: "no contacts".into() });
///         }
///         let sum: f64 = q.contacts.iter().map(|c| (c.position - q.center_of_mass).norm()).sum();
///         Ok(-sum / q.contacts.len() as f64)
///     }
/// }
///
/// let c = Contact::new(Point3::new(0.0, 0.0, 0.1), Vector3::z(), ContactModel::Frictionless).unwrap();
/// let q = GraspQuery { contacts: &[c], center_of_mass: Point3::origin() };
/// assert!((Compactness.evaluate(&q).unwrap() + 0.1).abs() < 1e-15);
/// ```
pub trait GraspQualityIndex: Send + Sync {
    /// A short stable name (used in reports, e.g. `"q1_min_singular_value"`).
    fn name(&self) -> &str;

    /// The index for this grasp; larger is better. Errors when the index is undefined
    /// (too few contacts, degenerate geometry), never a silent NaN.
    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError>;
}
