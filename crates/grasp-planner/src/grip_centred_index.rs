//! The k_cm = 1 constraint of the thesis' serial comparison (Sec. 3.6: "for k_cm = 1 also
//! grasps whose centre of grip is far from the centre of mass" are excluded) as a
//! [`GraspQualityIndex`] wrapper, so a *local* search driven by an index obeys the same
//! constraint as the global one ([`PlaneFamily::ThroughCenterOfMass`](crate::PlaneFamily)).
//!
//! The centre of grip is the mean of the contact positions. Within `tolerance` of the centre
//! of mass the wrapped index's value is returned unchanged. Beyond it the grasp is
//! infeasible and the value is `−(d − tolerance)` (m), `d` the distance: every infeasible
//! grasp ranks below every feasible one of an index that is ≥ 0 (Q1, Q2, Q3 are), and among
//! infeasible grasps the closer is better — so steepest ascent from an infeasible start walks
//! into the feasible set first, then climbs the index.

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Vector3};

/// `inner`, restricted to grasps whose centre of grip lies within `tolerance` (m) of the
/// centre of mass (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripCentredIndex<I> {
    /// The index on feasible grasps (must be ≥ 0 there for the ranking of the module doc).
    pub inner: I,
    /// Largest centre-of-grip to centre-of-mass distance (m, > 0).
    pub tolerance: f64,
}

impl<I> GripCentredIndex<I> {
    /// The distance (m) from the centre of grip of `query`'s contacts to its centre of mass.
    ///
    /// # Errors
    /// [`CoreError::QualityUndefined`] without contacts.
    pub fn grip_distance(query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let n = query.contacts.len();
        if n == 0 {
            return Err(CoreError::QualityUndefined {
                index: "grip_centred".into(),
                reason: "no contacts".into(),
            });
        }
        let sum = query
            .contacts
            .iter()
            .fold(Vector3::zeros(), |a, c| a + c.position.coords);
        Ok((sum / n as f64 - query.center_of_mass.coords).norm())
    }
}

impl<I: GraspQualityIndex> GraspQualityIndex for GripCentredIndex<I> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(CoreError::QualityUndefined {
                index: self.inner.name().into(),
                reason: format!("grip tolerance {} is not finite and > 0", self.tolerance),
            });
        }
        let d = Self::grip_distance(query)?;
        if d <= self.tolerance {
            self.inner.evaluate(query)
        } else {
            Ok(-(d - self.tolerance))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TableIndex;
    use grasp_core::{Contact, ContactModel, Point3, Unit};

    fn contacts(offset: f64) -> Vec<Contact> {
        (0..3)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 3.0;
                let n = Unit::new_normalize(Vector3::new(a.cos(), a.sin(), 0.0));
                Contact {
                    position: Point3::new(0.03 * a.cos() + offset, 0.03 * a.sin(), 0.0),
                    normal: n,
                    model: ContactModel::HardFinger { friction: 0.5 },
                }
            })
            .collect()
    }

    #[test]
    fn feasible_grasps_keep_their_value_and_infeasible_ones_rank_below_by_distance() {
        let index = GripCentredIndex {
            inner: TableIndex::Epsilon,
            tolerance: 0.01,
        };
        fn q(c: &[Contact]) -> GraspQuery<'_> {
            GraspQuery {
                contacts: c,
                center_of_mass: Point3::origin(),
            }
        }
        let centred = contacts(0.0);
        let inner = TableIndex::Epsilon.evaluate(&q(&centred)).unwrap();
        assert!(inner > 0.1);
        assert_eq!(index.evaluate(&q(&centred)).unwrap(), inner);
        // 5 mm off: still feasible (the inner index sees the same contacts).
        let near = contacts(0.005);
        assert_eq!(
            index.evaluate(&q(&near)).unwrap(),
            TableIndex::Epsilon.evaluate(&q(&near)).unwrap()
        );
        // 15 mm and 25 mm off: −5 mm and −15 mm.
        let far = index.evaluate(&q(&contacts(0.015))).unwrap();
        let farther = index.evaluate(&q(&contacts(0.025))).unwrap();
        assert!((far + 0.005).abs() < 1e-12, "{far}");
        assert!((farther + 0.015).abs() < 1e-12, "{farther}");
        assert!(farther < far && far < 0.0);
        assert_eq!(index.name(), "q3_epsilon");
    }

    #[test]
    fn a_bad_tolerance_or_no_contacts_is_an_error() {
        let com = Point3::origin();
        let c = contacts(0.0);
        let bad = GripCentredIndex {
            inner: TableIndex::Epsilon,
            tolerance: f64::NAN,
        };
        let q = GraspQuery {
            contacts: &c,
            center_of_mass: com,
        };
        assert!(bad.evaluate(&q).is_err());
        let ok = GripCentredIndex {
            inner: TableIndex::Epsilon,
            tolerance: 0.01,
        };
        let empty = GraspQuery {
            contacts: &[],
            center_of_mass: com,
        };
        assert!(ok.evaluate(&empty).is_err());
    }
}
