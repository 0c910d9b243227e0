//! The user's index, swapped in through `PlannerRule::Index`, drives the whole visual grasp:
//! on the default scene (lock-step, deterministic) the grasp it plans differs from the
//! default rule's and scores higher by the user's own index; the index's own analytic values
//! hold (an equilateral triangle's area, and zero for inward-pointing normals).

use std::sync::Arc;

use custom_quality_index::WideRadialGrasp;
use grasp_core::{Contact, ContactModel, GraspQualityIndex, GraspQuery, Point3};
use grasp_pipeline::hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};
use grasp_pipeline::{
    FeedMode, GraspApproach, PlannerRule, VisualGrasp, VisualGraspParams,
    triangle_mesh::bottle_like_mesh, visual_grasp,
};

fn contacts(points: &[[f64; 3]], normals: &[[f64; 3]]) -> Vec<Contact> {
    points
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            Contact::new(
                Point3::from(*p),
                grasp_core::Vector3::from(*n),
                ContactModel::Frictionless,
            )
            .unwrap()
        })
        .collect()
}

fn value_of(grasp: &VisualGrasp) -> f64 {
    let cs: Vec<Contact> = grasp
        .contacts
        .iter()
        .map(|(p, n)| Contact::new(*p, n.into_inner(), ContactModel::Frictionless).unwrap())
        .collect();
    WideRadialGrasp
        .evaluate(&GraspQuery {
            contacts: &cs,
            center_of_mass: grasp.surface.centroid().unwrap(),
        })
        .unwrap()
}

#[test]
fn the_index_has_its_analytic_values() {
    // Unit circle, three contacts 120° apart, radial outward normals: area 3√3/4, alignment 1.
    let p: Vec<[f64; 3]> = (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    let q = GraspQuery {
        contacts: &contacts(&p, &p),
        center_of_mass: Point3::origin(),
    };
    let v = WideRadialGrasp.evaluate(&q).unwrap();
    assert!((v - 3.0 * 3f64.sqrt() / 4.0).abs() < 1e-12, "{v}");
    // Normals pointing inward: no radial alignment, value 0.
    let inward: Vec<[f64; 3]> = p.iter().map(|v| [-v[0], -v[1], 0.0]).collect();
    let q = GraspQuery {
        contacts: &contacts(&p, &inward),
        center_of_mass: Point3::origin(),
    };
    assert_eq!(WideRadialGrasp.evaluate(&q).unwrap(), 0.0);
    // Two contacts: undefined.
    let q = GraspQuery {
        contacts: &contacts(&p[..2], &p[..2]),
        center_of_mass: Point3::origin(),
    };
    assert!(WideRadialGrasp.evaluate(&q).is_err());
}

#[test]
fn a_users_index_drives_the_visual_grasp() {
    let hand = Hand::from_urdf_str(DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let mesh = bottle_like_mesh(64, 64).unwrap();
    let base = VisualGraspParams {
        approach: GraspApproach::Parallel {
            feed: FeedMode::LockStep { capacity: 4 },
        },
        ..VisualGraspParams::default()
    };
    let default = visual_grasp(&mesh, 0.0, &hand, &base).unwrap();
    let rule = PlannerRule::Index(Arc::new(WideRadialGrasp));
    let params = VisualGraspParams {
        rule: rule.clone(),
        ..base.clone()
    };
    let custom = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
    assert!(custom.reachable);
    let moved = default
        .contacts
        .iter()
        .zip(&custom.contacts)
        .map(|(a, b)| (a.0 - b.0).norm())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "the grasp did not change ({moved} m)");
    let (mine, theirs) = (value_of(&custom), value_of(&default));
    assert!(
        mine > theirs,
        "wide_radial_grasp {mine} vs the default grasp's {theirs}"
    );
    // Lock-step with the same index object: the same grasp again.
    let again = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
    assert_eq!(again.contacts, custom.contacts);
}
