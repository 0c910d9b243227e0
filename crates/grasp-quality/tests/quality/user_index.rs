//! A user-defined index, written outside the crate, used through the trait next to Q1–Q3.

use grasp_core::{ContactModel, CoreError, GraspQualityIndex, GraspQuery, Point3};
use grasp_quality::{
    EllipsoidVolume, FerrariCannyEpsilon, GraspGeometry, MinSingularValue, QualityWorkspace,
    epsilon_l1,
};

use crate::disk_grasp;

/// Q3 with the torque scale fixed to 1/(0.5 m), defined by a user on top of the crate.
struct HalfMetreEpsilon;

impl GraspQualityIndex for HalfMetreEpsilon {
    fn name(&self) -> &str {
        "q3_half_metre"
    }
    fn evaluate(&self, q: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let g = GraspGeometry::new(q.contacts, q.center_of_mass, None, Some(2.0), None).map_err(
            |e| CoreError::QualityUndefined {
                index: self.name().into(),
                reason: e.to_string(),
            },
        )?;
        epsilon_l1(q.contacts, &g, None, 8, &mut QualityWorkspace::new()).map_err(|e| {
            CoreError::QualityUndefined {
                index: self.name().into(),
                reason: e.to_string(),
            }
        })
    }
}

fn best<'a>(indices: &'a [Box<dyn GraspQualityIndex>], q: &GraspQuery<'_>) -> Vec<(&'a str, f64)> {
    indices
        .iter()
        .map(|i| (i.name(), i.evaluate(q).unwrap()))
        .collect()
}

#[test]
fn user_index_is_swappable_with_the_classic_ones() {
    let c = disk_grasp(0.3, ContactModel::HardFinger { friction: 0.5 });
    let q = GraspQuery {
        contacts: &c,
        center_of_mass: Point3::origin(),
    };
    let indices: Vec<Box<dyn GraspQualityIndex>> = vec![
        Box::new(MinSingularValue::default()),
        Box::new(EllipsoidVolume::default()),
        Box::new(FerrariCannyEpsilon::default()),
        Box::new(HalfMetreEpsilon),
    ];
    let v = best(&indices, &q);
    assert_eq!(v[3].0, "q3_half_metre");
    // Three coplanar hard fingers can be 3-D force closure (friction resists the out-of-
    // plane wrenches); the scaled variant differs from the default Q3.
    assert!(v[2].1 > 0.0 && v[3].1 > 0.0);
    assert!((v[2].1 - v[3].1).abs() > 1e-6);
    // Errors surface as CoreError through the trait.
    let empty = GraspQuery {
        contacts: &[],
        center_of_mass: Point3::origin(),
    };
    assert!(indices[0].evaluate(&empty).is_err());
}
