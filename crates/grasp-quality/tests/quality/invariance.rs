//! Rigid-motion and permutation invariance of every index (proptest).

use grasp_core::{
    Contact, ContactModel, GraspQualityIndex, GraspQuery, Isometry3, Point3, Translation3,
    UnitQuaternion, Vector3,
};
use grasp_quality::WrenchSpace;
use grasp_quality::{
    EllipsoidVolume, FerrariCannyEpsilon, GraspGeometry, MinSingularValue, QualityConfig,
    QualityWorkspace, WrenchSpaceNorm, ferrari_canny, force_closure, gws_volume,
};
use proptest::prelude::*;

use crate::{random_sphere_grasp, rng};

fn moved(contacts: &[Contact], iso: &Isometry3) -> Vec<Contact> {
    contacts
        .iter()
        .map(|c| Contact::new(iso * c.position, iso * c.normal.into_inner(), c.model).unwrap())
        .collect()
}

fn indices() -> Vec<Box<dyn GraspQualityIndex>> {
    vec![
        Box::new(MinSingularValue::default()),
        Box::new(EllipsoidVolume::default()),
        Box::new(FerrariCannyEpsilon::default()),
    ]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-8 * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn every_index_is_invariant_under_rigid_motion_and_permutation(
        seed in 0u64..10_000,
        n in 2usize..6,
        mu in 0.2f64..1.0,
        soft in proptest::bool::ANY,
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.0f64..3.0,
        shift in prop::array::uniform3(-2.0f64..2.0),
        rot in 0usize..6,
    ) {
        let model = if soft {
            ContactModel::SoftFinger { friction: mu, torsional: 0.05 }
        } else {
            ContactModel::HardFinger { friction: mu }
        };
        let mut r = rng(seed);
        let c = random_sphere_grasp(&mut r, n, model);
        let com = Point3::new(0.05, -0.02, 0.01);
        let ax = Vector3::from(axis);
        let rotation = if ax.norm() > 1e-3 {
            UnitQuaternion::from_scaled_axis(ax.normalize() * angle)
        } else {
            UnitQuaternion::identity()
        };
        let iso = Isometry3::from_parts(Translation3::from(Vector3::from(shift)), rotation);
        let mut perm = moved(&c, &iso);
        perm.rotate_left(rot % n);
        perm.swap(0, n - 1);
        let q0 = GraspQuery { contacts: &c, center_of_mass: com };
        let q1 = GraspQuery { contacts: &perm, center_of_mass: iso * com };
        for idx in indices() {
            let a = idx.evaluate(&q0).unwrap();
            let b = idx.evaluate(&q1).unwrap();
            prop_assert!(close(a, b), "{}: {a} vs {b}", idx.name());
        }
        // L∞ epsilon, GWS volume and force closure too.
        let mut ws = QualityWorkspace::new();
        let g0 = GraspGeometry::new(&c, com, None, None, None).unwrap();
        let g1 = GraspGeometry::new(&perm, iso * com, None, None, None).unwrap();
        let v0 = gws_volume(&c, &g0, None, 4, &mut ws).unwrap();
        let v1 = gws_volume(&perm, &g1, None, 4, &mut ws).unwrap();
        prop_assert!(close(v0, v1), "{} vs {}", v0, v1);
        if n <= 3 {
            let l0 = ferrari_canny(&c, &g0, &WrenchSpace {
cone_edges: 4,
norm: WrenchSpaceNorm::LInf,
..WrenchSpace::default()
}, &mut ws).unwrap();
            let l1 = ferrari_canny(&perm, &g1, &WrenchSpace {
cone_edges: 4,
norm: WrenchSpaceNorm::LInf,
..WrenchSpace::default()
}, &mut ws).unwrap();
            prop_assert!(close(l0.epsilon, l1.epsilon), "{} vs {}", l0.epsilon, l1.epsilon);
        }
        let f0 = force_closure(&c, &g0, None, 4, &mut ws).unwrap();
        let f1 = force_closure(&perm, &g1, None, 4, &mut ws).unwrap();
        prop_assert_eq!(f0.force_closure, f1.force_closure);
    }

    /// Planar indices do not depend on where the in-plane basis starts: rotating the
    /// grasp about the plane normal leaves them unchanged.
    #[test]
    fn planar_indices_are_invariant_under_in_plane_rotation(angle in -3.0f64..3.0, tilt in -0.8f64..0.8) {
        let c = crate::disk_grasp(tilt, ContactModel::HardFinger { friction: 0.4 });
        let iso = Isometry3::rotation(Vector3::z() * angle);
        let m = moved(&c, &iso);
        let cfg = QualityConfig { plane_normal: Some(Vector3::z_axis()), ..QualityConfig::default() };
        for idx in [
            Box::new(MinSingularValue::new(cfg)) as Box<dyn GraspQualityIndex>,
            Box::new(EllipsoidVolume::new(cfg)),
            Box::new(FerrariCannyEpsilon::new(cfg)),
        ] {
            let a = idx.evaluate(&GraspQuery { contacts: &c, center_of_mass: Point3::origin() }).unwrap();
            let b = idx.evaluate(&GraspQuery { contacts: &m, center_of_mass: Point3::origin() }).unwrap();
            prop_assert!(close(a, b), "{}: {a} vs {b}", idx.name());
        }
    }
}
