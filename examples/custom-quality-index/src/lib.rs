//! A grasp-quality index of one's own: the **wide radial grasp**, written against
//! `grasp-core` alone (the `GraspQualityIndex` trait, contacts, points), as a third-party
//! index crate would be.
//!
//! The value is the area of the contact polygon (m², triangulated from its centroid) times
//! the worst radial alignment of the contacts: for each contact, the cosine between its
//! outward normal and the direction from the polygon's centroid to it, clamped at 0. A large
//! value asks for contacts spread wide around the object, each pushing toward the middle —
//! a different trade-off from the planar Ferrari–Canny Q3 the pipeline climbs by default,
//! which weighs torques about the centre of mass. Larger is better; fewer than three
//! contacts is an error.
//!
//! Frame-invariant (a rigid motion moves the points and normals together) and
//! deterministic, as the trait asks.

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Vector3};

/// Area of the contact polygon × the worst radial alignment (module doc).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WideRadialGrasp;

impl GraspQualityIndex for WideRadialGrasp {
    fn name(&self) -> &str {
        "wide_radial_grasp"
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let contacts = query.contacts;
        if contacts.len() < 3 {
            return Err(CoreError::QualityUndefined {
                index: self.name().into(),
                reason: format!("{} contacts; at least 3", contacts.len()),
            });
        }
        let n = contacts.len() as f64;
        let centroid = contacts
            .iter()
            .fold(Vector3::zeros(), |acc, c| acc + c.position.coords)
            / n;
        // The polygon in the contacts' order, as a fan about the centroid.
        let mut area = 0.0;
        for (i, c) in contacts.iter().enumerate() {
            let next = &contacts[(i + 1) % contacts.len()];
            let a = c.position.coords - centroid;
            let b = next.position.coords - centroid;
            area += 0.5 * a.cross(&b).norm();
        }
        let alignment = contacts
            .iter()
            .map(|c| {
                let out = c.position.coords - centroid;
                match out.try_normalize(1e-12) {
                    Some(dir) => c.normal.dot(&dir).max(0.0),
                    None => 0.0,
                }
            })
            .fold(f64::INFINITY, f64::min);
        Ok(area * alignment)
    }
}
