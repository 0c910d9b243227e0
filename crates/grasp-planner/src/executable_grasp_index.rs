//! A planar Table 3.1 index restricted to grasps a hand can execute from above a table, as a
//! [`GraspQualityIndex`] wrapper ([`ExecutableGraspIndex`]).
//!
//! The planar indices judge a grasp in its contacts' own least-squares plane with the
//! normals *projected* into it and re-normalised. Two kinds of grasp score well there and
//! fail in the world:
//! - **normals tilted out of the contact plane** by more than the friction cone's half-angle
//!   `atan μ`: the friction cones then miss the plane, and the grasp is not force closure in
//!   3-D however good its planar Q3 (three contacts at different heights on a vertical
//!   bottle, squeezing horizontally);
//! - **a contact plane far from horizontal**: the palm, which stands off along the plane's
//!   normal toward the approach side, ends up beside the object and through the table.
//!
//! The wrapper returns the inner index when the largest normal tilt is within
//! `max_normal_tilt` and the plane's normal within `max_plane_tilt` of `approach`; otherwise
//! the grasp is infeasible and the value is `−(excess angles, rad)`, so every infeasible
//! grasp ranks below every feasible one of an index ≥ 0 and steepest ascent from an
//! infeasible start walks into the feasible set first. Unlike the indices it wraps, the
//! plane-tilt term depends on the world frame (the approach direction).

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Point3, Unit, Vector3};
use grasp_quality::GraspPlane;

/// `inner`, restricted to grasps whose normals stay near the contact plane and whose plane
/// faces the approach direction (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExecutableGraspIndex<I> {
    /// The index on feasible grasps (≥ 0 there).
    pub inner: I,
    /// Largest angle (rad) of a contact normal out of the contacts' plane (default in the
    /// pipeline: 0.8 · atan 0.5 ≈ 21°, inside the μ = 0.5 friction cone with a margin).
    pub max_normal_tilt: f64,
    /// Largest angle (rad) between the contact plane's normal (either side) and `approach`.
    pub max_plane_tilt: f64,
    /// The side the palm comes from (`world`, unit; +z from above the table).
    pub approach: Unit<Vector3>,
}

impl<I> ExecutableGraspIndex<I> {
    /// `(largest normal tilt out of the contact plane, plane tilt from the approach)`, rad,
    /// of `query`'s contacts.
    ///
    /// # Errors
    /// [`CoreError::QualityUndefined`] for fewer than three or collinear contacts.
    pub fn tilts(&self, query: &GraspQuery<'_>) -> Result<(f64, f64), CoreError> {
        let points: Vec<Point3> = query.contacts.iter().map(|c| c.position).collect();
        let plane = GraspPlane::fit(&points).map_err(|e| CoreError::QualityUndefined {
            index: "executable_grasp".into(),
            reason: e.to_string(),
        })?;
        let k = plane.normal.into_inner();
        let normal_tilt = query
            .contacts
            .iter()
            .map(|c| c.normal.dot(&k).abs().min(1.0).asin())
            .fold(0.0, f64::max);
        let plane_tilt = k.dot(&self.approach).abs().min(1.0).acos();
        Ok((normal_tilt, plane_tilt))
    }
}

impl<I: GraspQualityIndex> GraspQualityIndex for ExecutableGraspIndex<I> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        for (name, v) in [
            ("max_normal_tilt", self.max_normal_tilt),
            ("max_plane_tilt", self.max_plane_tilt),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CoreError::QualityUndefined {
                    index: self.inner.name().into(),
                    reason: format!("{name} {v} is not finite and >= 0"),
                });
            }
        }
        let (normal_tilt, plane_tilt) = self.tilts(query)?;
        let excess = (normal_tilt - self.max_normal_tilt).max(0.0)
            + (plane_tilt - self.max_plane_tilt).max(0.0);
        if excess > 0.0 {
            Ok(-excess)
        } else {
            self.inner.evaluate(query)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TableIndex;
    use grasp_core::{Contact, ContactModel};

    /// Three contacts 120° apart on a circle of radius 3 cm in a plane tilted by `tilt`
    /// about x, normals radial and horizontal-in-plane, each normal also tilted out of the
    /// plane by `out`.
    fn grasp(tilt: f64, out: f64) -> Vec<Contact> {
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), tilt);
        (0..3)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 3.0;
                let radial = Vector3::new(a.cos(), a.sin(), 0.0);
                let n = radial * out.cos() + Vector3::z() * out.sin();
                Contact::new(
                    Point3::from(rot * (radial * 0.03)),
                    rot * n,
                    ContactModel::HardFinger { friction: 0.5 },
                )
                .unwrap()
            })
            .collect()
    }

    fn index() -> ExecutableGraspIndex<TableIndex> {
        ExecutableGraspIndex {
            inner: TableIndex::Epsilon,
            max_normal_tilt: 0.3,
            max_plane_tilt: 0.7,
            approach: Vector3::z_axis(),
        }
    }

    fn query(c: &[Contact]) -> GraspQuery<'_> {
        GraspQuery {
            contacts: c,
            center_of_mass: Point3::origin(),
        }
    }

    #[test]
    fn a_feasible_grasp_keeps_the_inner_value_and_tilts_are_measured() {
        let c = grasp(0.2, 0.1);
        let (nt, pt) = index().tilts(&query(&c)).unwrap();
        assert!((nt - 0.1).abs() < 1e-9, "{nt}");
        assert!((pt - 0.2).abs() < 1e-9, "{pt}");
        let inner = TableIndex::Epsilon.evaluate(&query(&c)).unwrap();
        assert_eq!(index().evaluate(&query(&c)).unwrap(), inner);
        assert!(inner > 0.4);
    }

    #[test]
    fn infeasible_grasps_rank_below_feasible_ones_closer_first() {
        let tilted_normals = grasp(0.0, 0.5);
        let v = index().evaluate(&query(&tilted_normals)).unwrap();
        assert!((v + 0.2).abs() < 1e-9, "{v}");
        let steep_plane = grasp(1.2, 0.0);
        let w = index().evaluate(&query(&steep_plane)).unwrap();
        assert!((w + 0.5).abs() < 1e-9, "{w}");
        assert!(w < v && v < 0.0);
    }

    #[test]
    fn bad_parameters_and_too_few_contacts_are_errors() {
        let c = grasp(0.0, 0.0);
        let mut bad = index();
        bad.max_plane_tilt = f64::NAN;
        assert!(bad.evaluate(&query(&c)).is_err());
        assert!(index().evaluate(&query(&c[..2])).is_err());
    }
}
