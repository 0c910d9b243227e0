//! The discretised Mirtich–Canny index (App. A.2): closed forms of CEI, EEGI and the prism
//! area, admissible vs discarded grasps, invariance, errors, the index through the trait.

// Index loops over several parallel arrays read more clearly in these tests.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{FRAC_PI_2, TAU};

use grasp_core::{
    Contact, ContactModel, CoreError, GraspQualityIndex, GraspQuery, Isometry3, Point3, Unit,
    UnitQuaternion, Vector3,
};
use grasp_quality::{
    MirtichCannyEvaluation, MirtichCannyIndex, MirtichCannyParams, QualityError,
    evaluate_mirtich_canny,
};
use proptest::prelude::*;

/// Contacts on a circle of radius `r` in z = 0 at 90°, 210°, 330°; normal `j` is the radial
/// direction rotated in-plane by `gamma[j]` then tilted toward +z by `beta[j]` (rad).
fn circle_grasp(r: f64, gamma: [f64; 3], beta: [f64; 3]) -> ([Point3; 3], [Unit<Vector3>; 3]) {
    let mut p = [Point3::origin(); 3];
    let mut v = [Vector3::x_axis(); 3];
    for j in 0..3 {
        let a = FRAC_PI_2 + j as f64 * TAU / 3.0;
        p[j] = Point3::new(r * a.cos(), r * a.sin(), 0.0);
        let b = a + gamma[j];
        let d = Vector3::new(
            beta[j].cos() * b.cos(),
            beta[j].cos() * b.sin(),
            beta[j].sin(),
        );
        v[j] = Unit::new_normalize(d);
    }
    (p, v)
}

fn eval(p: &[Point3], v: &[Unit<Vector3>]) -> MirtichCannyEvaluation {
    evaluate_mirtich_canny(&MirtichCannyParams::default(), p, v).unwrap()
}

fn area_equilateral(r: f64) -> f64 {
    3.0 * 3f64.sqrt() * r * r
}

#[test]
fn ideal_planar_grasp_has_zero_errors_and_the_equilateral_prism() {
    for r in [0.01, 0.05, 0.3] {
        let (p, v) = circle_grasp(r, [0.0; 3], [0.0; 3]);
        let e = eval(&p, &v);
        assert!(e.cei_deg.abs() < 1e-12 && e.eegi_deg.abs() < 1e-12, "{e:?}");
        assert!(e.admissible);
        for j in 0..3 {
            assert!((e.normal_plane_angles_deg[j] - 90.0).abs() < 1e-12);
            assert!((e.projected_normal_angles_deg[j] - 120.0).abs() < 1e-12);
        }
        let area = e.prism_area.unwrap();
        assert!((area - area_equilateral(r)).abs() < 1e-12 * r * r, "{area}");
        assert_eq!(e.value(&MirtichCannyParams::default()), area);
    }
}

#[test]
fn tilted_normals_give_the_mean_tilt_as_cei() {
    // Tilting normal j out of the grip plane by β_j gives ϑ_j = 90° − β_j, so
    // CEI = mean |β_j|; the projections stay radial: EEGI = 0 and the prism is unchanged.
    let r = 0.04;
    let beta_deg = [10.0f64, -5.0, 20.0];
    let (p, v) = circle_grasp(r, [0.0; 3], beta_deg.map(f64::to_radians));
    let e = eval(&p, &v);
    assert!((e.cei_deg - 35.0 / 3.0).abs() < 1e-10, "{}", e.cei_deg);
    assert!(e.eegi_deg.abs() < 1e-10);
    assert!((e.prism_area.unwrap() - area_equilateral(r)).abs() < 1e-12);
    assert!(e.admissible, "CEI 11.7° ≤ 15°");

    // A 20° tilt of every normal: CEI = 20° > 15°, discarded with value −(20 − 15).
    let (p, v) = circle_grasp(r, [0.0; 3], [20f64.to_radians(); 3]);
    let e = eval(&p, &v);
    assert!((e.cei_deg - 20.0).abs() < 1e-10);
    assert!(!e.admissible);
    assert!((e.value(&MirtichCannyParams::default()) + 5.0).abs() < 1e-9);
}

#[test]
fn rotated_normals_closed_forms() {
    let r = 0.05;
    // All three normals rotated in-plane by γ: still 120° apart (EEGI = 0); the lines are at
    // distance r cos γ from the centre, so the prism has inradius r cos γ.
    for g in [10f64, 30.0, -45.0] {
        let gamma = g.to_radians();
        let (p, v) = circle_grasp(r, [gamma; 3], [0.0; 3]);
        let e = eval(&p, &v);
        assert!(e.eegi_deg.abs() < 1e-10 && e.cei_deg.abs() < 1e-10);
        let expected = area_equilateral(r) * gamma.cos().powi(2);
        assert!((e.prism_area.unwrap() - expected).abs() < 1e-12, "γ = {g}");
    }
    // One normal rotated by γ: φ_prev += γ, φ_next −= γ, so EEGI = 2|γ|/3.
    let (p, v) = circle_grasp(r, [0.0, 12f64.to_radians(), 0.0], [0.0; 3]);
    let e = eval(&p, &v);
    assert!((e.eegi_deg - 8.0).abs() < 1e-10);
    assert!((e.projected_normal_angles_deg[0] - 132.0).abs() < 1e-10);
    assert!((e.projected_normal_angles_deg[1] - 108.0).abs() < 1e-10);
    assert!(e.admissible);
    let (p, v) = circle_grasp(r, [0.0, 18f64.to_radians(), 0.0], [0.0; 3]);
    let e = eval(&p, &v);
    assert!((e.eegi_deg - 12.0).abs() < 1e-10);
    assert!(!e.admissible);
    assert!((e.value(&MirtichCannyParams::default()) + 2.0).abs() < 1e-9);
}

#[test]
fn prism_area_of_an_irregular_triangle() {
    // Contacts on the sides of the triangle (0,0), (4,0), (0,3) (cm) with the sides' outward
    // normals: the outer triangle is that triangle, area 6 cm², whatever the contacts'
    // positions along the sides.
    let s = 0.01;
    let p = [
        Point3::new(1.0 * s, 0.0, 0.0),
        Point3::new(2.0 * s, 1.5 * s, 0.0),
        Point3::new(0.0, 2.0 * s, 0.0),
    ];
    let v = [
        -Vector3::y_axis(),
        Unit::new_normalize(Vector3::new(3.0, 4.0, 0.0)),
        -Vector3::x_axis(),
    ];
    let e = eval(&p, &v);
    assert!((e.prism_area.unwrap() - 6.0 * s * s).abs() < 1e-15);
    // Normals at 143.13°, 126.87°, 90° apart: EEGI = (30 + 23.13 + 6.87)/3 = 20°.
    let phi = e.projected_normal_angles_deg;
    let hyp = 4f64.atan2(3.0).to_degrees(); // 53.13°
    assert!((phi[0] - (hyp + 90.0)).abs() < 1e-10 && (phi[1] - (180.0 - hyp)).abs() < 1e-10);
    assert!((phi.iter().sum::<f64>() - 360.0).abs() < 1e-10);
    assert!((e.eegi_deg - 20.0).abs() < 1e-10, "{phi:?}");
    assert!(!e.admissible);
}

#[test]
fn parallel_lines_have_no_prism() {
    // Two opposed contacts (antiparallel normals) and a third: two lines are parallel.
    let p = [
        Point3::new(0.05, 0.0, 0.0),
        Point3::new(0.0, 0.05, 0.0),
        Point3::new(-0.05, 0.0, 0.0),
    ];
    let v = [Vector3::x_axis(), Vector3::y_axis(), -Vector3::x_axis()];
    let e = eval(&p, &v);
    assert_eq!(e.prism_area, None);
    assert!(!e.admissible);
    // φ = 90°, 90°, 180°: EEGI = 40°; value −(40 − 10) = −30.
    assert!((e.eegi_deg - 40.0).abs() < 1e-10);
    assert!((e.value(&MirtichCannyParams::default()) + 30.0).abs() < 1e-9);
}

#[test]
fn discarded_values_grade_the_distance_to_admissibility() {
    let params = MirtichCannyParams::default();
    let mut last = f64::INFINITY;
    for tilt in [0.0f64, 5.0, 14.0, 16.0, 25.0, 40.0, 60.0] {
        let (p, v) = circle_grasp(0.05, [0.0; 3], [tilt.to_radians(); 3]);
        let e = eval(&p, &v);
        let value = e.value(&params);
        assert_eq!(e.admissible, tilt <= 15.0);
        assert_eq!(value < 0.0, tilt > 15.0, "tilt {tilt}: {value}");
        if tilt > 15.0 {
            assert!(value < last, "monotone beyond the threshold");
            assert!((value + (tilt - 15.0)).abs() < 1e-9);
            last = value;
        }
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let params = MirtichCannyParams::default();
    let (p, v) = circle_grasp(0.05, [0.0; 3], [0.0; 3]);
    assert!(matches!(
        evaluate_mirtich_canny(&params, &p[..2], &v[..2]),
        Err(QualityError::TooFewContacts { found: 2, .. })
    ));
    let p4 = [p[0], p[1], p[2], Point3::new(0.0, 0.0, 0.1)];
    assert!(matches!(
        evaluate_mirtich_canny(&params, &p4, &v),
        Err(QualityError::LengthMismatch {
            expected: 3,
            found: 4,
            ..
        })
    ));
    assert!(matches!(
        evaluate_mirtich_canny(&params, &p, &v[..2]),
        Err(QualityError::LengthMismatch {
            what: "normals",
            ..
        })
    ));
    let mut vz = v;
    vz[1] = -Vector3::z_axis();
    assert!(matches!(
        evaluate_mirtich_canny(&params, &p, &vz),
        Err(QualityError::ProjectedNormalUndefined { contact: 1 })
    ));
    let line = [
        Point3::origin(),
        Point3::new(0.1, 0.0, 0.0),
        Point3::new(0.3, 0.0, 0.0),
    ];
    assert!(matches!(
        evaluate_mirtich_canny(&params, &line, &v),
        Err(QualityError::Degenerate { .. })
    ));
    for bad in [
        MirtichCannyParams {
            phi_cei_deg: -1.0,
            ..params
        },
        MirtichCannyParams {
            phi_eegi_deg: 45.0,
            ..params
        },
        MirtichCannyParams {
            phi_eegi_deg: f64::NAN,
            ..params
        },
    ] {
        assert!(matches!(
            evaluate_mirtich_canny(&bad, &p, &v),
            Err(QualityError::InvalidParameter { .. })
        ));
    }
}

fn contacts(p: &[Point3], v: &[Unit<Vector3>]) -> Vec<Contact> {
    p.iter()
        .zip(v)
        .map(|(p, v)| {
            Contact::new(
                *p,
                v.into_inner(),
                ContactModel::HardFinger { friction: 0.5 },
            )
            .unwrap()
        })
        .collect()
}

#[test]
fn mirtich_canny_index_through_the_trait() {
    let index: &dyn GraspQualityIndex = &MirtichCannyIndex::default();
    assert_eq!(index.name(), "mirtich_canny");
    let q = |p: &[Point3], v: &[Unit<Vector3>]| {
        index.evaluate(&GraspQuery {
            contacts: &contacts(p, v),
            center_of_mass: Point3::origin(),
        })
    };
    let (p, v) = circle_grasp(0.05, [0.0; 3], [0.0; 3]);
    let ideal = q(&p, &v).unwrap();
    assert!((ideal - area_equilateral(0.05)).abs() < 1e-12);
    let (p2, v2) = circle_grasp(0.05, [0.0, 0.1, 0.0], [0.05, 0.0, -0.1]);
    let good = q(&p2, &v2).unwrap();
    let (p3, v3) = circle_grasp(0.05, [0.0; 3], [0.5; 3]);
    let bad = q(&p3, &v3).unwrap();
    // Admissible grasps score their prism area (> 0), discarded ones below zero.
    let e2 = evaluate_mirtich_canny(&MirtichCannyParams::default(), &p2, &v2).unwrap();
    assert!(e2.admissible && (good - e2.prism_area.unwrap()).abs() < 1e-15);
    assert!(good > 0.0 && bad < 0.0);
    assert!((bad + (0.5f64.to_degrees() - 15.0)).abs() < 1e-9);
    let e = q(&p[..2], &v[..2]).unwrap_err();
    assert!(matches!(e, CoreError::QualityUndefined { ref index, .. } if index == "mirtich_canny"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Invariance under a rigid motion and under every permutation of the three contacts.
    #[test]
    fn rigid_motion_and_permutation_invariance(
        r in 0.01f64..0.2,
        gamma in proptest::array::uniform3(-0.3f64..0.3),
        beta in proptest::array::uniform3(-0.3f64..0.3),
        t in proptest::array::uniform3(-1.0f64..1.0),
        axis in proptest::array::uniform3(-3.0f64..3.0),
        perm in 0usize..6,
    ) {
        let (p, v) = circle_grasp(r, gamma, beta);
        let e = eval(&p, &v);
        let iso = Isometry3::new(Vector3::from(t), Vector3::from(axis));
        let rot: UnitQuaternion = iso.rotation;
        let order = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]][perm];
        let p2 = order.map(|j| iso * p[j]);
        let v2 = order.map(|j| rot * v[j]);
        let e2 = eval(&p2, &v2);
        prop_assert!((e.cei_deg - e2.cei_deg).abs() < 1e-9);
        prop_assert!((e.eegi_deg - e2.eegi_deg).abs() < 1e-9);
        let (a, a2) = (e.prism_area.unwrap(), e2.prism_area.unwrap());
        prop_assert!((a - a2).abs() < 1e-9 * r * r, "{} vs {}", a, a2);
        prop_assert_eq!(e.admissible, e2.admissible);
        let mut phi = e.projected_normal_angles_deg;
        let mut phi2 = e2.projected_normal_angles_deg;
        phi.sort_by(f64::total_cmp);
        phi2.sort_by(f64::total_cmp);
        for j in 0..3 {
            prop_assert!((phi[j] - phi2[j]).abs() < 1e-9);
        }
    }
}
