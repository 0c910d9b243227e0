//! The visual grasp end to end: spheres, an ellipsoid and the bottle-like object through the
//! real vision path; lock-step determinism; the serial approach; bad input. (The Table 3.1
//! cells on the YCB bottle are tested with the bench, in grasp-bench.)

use grasp_pipeline::grasp_core::{Point3, Vector3};
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::{
    FailureFallback, FeedMode, GraspApproach, PipelineError, PlannerRule, VisualGraspParams,
    grasp_planner::TableIndex, triangle_mesh::bottle_like_mesh, visual_grasp,
};

fn hand() -> Hand {
    Hand::from_urdf_str(
        grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
        &HandOptions::default(),
    )
    .unwrap()
}

fn sphere(radius: f64) -> TriangleMesh {
    TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, radius), radius, 48, 96)
}

/// The parallel approach in lock-step, its planner's own grasp kept even when the
/// acceptance test fails it (no global-search fallback: these tests judge the planner).
fn lock_step(fingers: usize) -> VisualGraspParams {
    VisualGraspParams {
        fingers,
        approach: GraspApproach::Parallel {
            feed: FeedMode::LockStep { capacity: 4 },
        },
        fallback: FailureFallback::None,
        ..VisualGraspParams::default()
    }
}

/// Distance from `c` to the plane through the first three contacts.
fn plane_offset(
    contacts: &[(Point3, grasp_pipeline::grasp_core::Unit<Vector3>)],
    c: Point3,
) -> f64 {
    let p: Vec<Point3> = contacts.iter().map(|x| x.0).collect();
    let n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
    (c - p[0]).dot(&n).abs()
}

#[test]
fn a_sphere_is_grasped_through_its_centre_with_spread_contacts() {
    let hand = hand();
    let mesh = sphere(0.025);
    // The thesis' planner with the sub-grid step: no Q3 climb of the rest point, and no
    // table barrier (a ground far below; with the table's barrier the tips keep 8.5 mm
    // above it and this 5 cm sphere's equator grasp is out of reach).
    let mut params = VisualGraspParams {
        refinement: None,
        ..lock_step(3)
    };
    params.planner.reach.ground_height = Some(-1.0);
    let g = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
    assert_eq!(g.contacts.len(), 3);
    let c = Point3::new(0.0, 0.0, 0.025);
    // k_cm = 1: the grasp plane passes within 5 mm of the centre of mass.
    assert!(plane_offset(&g.contacts, c) < 0.005, "{:?}", g.contacts);
    // Contacts on the reconstructed surface, near the true sphere.
    for (p, _) in &g.contacts {
        assert!(((p - c).norm() - 0.025).abs() < 0.004, "{p}");
    }
    // Spread: every pair of contacts at least 60° apart about the centre.
    for i in 0..3 {
        for j in i + 1..3 {
            let a = (g.contacts[i].0 - c)
                .normalize()
                .dot(&(g.contacts[j].0 - c).normalize())
                .acos();
            assert!(a.to_degrees() > 60.0, "{}", a.to_degrees());
        }
    }
    // Equilateral within 5° (the target for symmetric objects): the central angles
    // between consecutive contacts, in the grasp plane about the sphere's centre. The
    // reticulum alone (38 meridians, 9.5° apart) cannot do it; the sub-grid refinement of
    // the force field's rest point does (the rest remains from the visual hull's facets).
    let pts: Vec<Point3> = g.contacts.iter().map(|x| x.0).collect();
    let n = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).normalize();
    for k in 0..3 {
        let a = (pts[k] - c) - n * (pts[k] - c).dot(&n);
        let b = (pts[(k + 1) % 3] - c) - n * (pts[(k + 1) % 3] - c).dot(&n);
        let angle = a.normalize().dot(&b.normalize()).clamp(-1.0, 1.0).acos();
        assert!((angle.to_degrees() - 120.0).abs() < 5.0, "{pts:?}");
    }
    let refined = g.sub_grid.expect("the force field's rest point is refined");
    assert!(refined.residual < refined.residual_before, "{refined:?}");
    assert!(g.quality.q3_epsilon > 0.2, "{:?}", g.quality);
    assert!(g.iterations.snapshots >= 2);
    // The hand reaches the final grasp from its palm, and the trajectory to it exists.
    assert!(g.reachable);
    assert!(g.trajectory.is_ok(), "{:?}", g.trajectory.err());
    // Timings of every stage are reported.
    for ms in [
        g.timing_ms.vision,
        g.timing_ms.preshape,
        g.timing_ms.recon,
        g.timing_ms.plan,
    ] {
        assert!(ms.is_some_and(|v| v >= 0.0));
    }
}

#[test]
fn lock_step_runs_are_identical() {
    let hand = hand();
    let mesh = TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.03), 0.025, 32, 64).transformed(
        &grasp_pipeline::grasp_core::Matrix3::from_diagonal(&Vector3::new(1.0, 0.8, 1.3)),
        &Vector3::zeros(),
    );
    let (lo, _) = mesh.bounds();
    let a = visual_grasp(&mesh, lo.z, &hand, &lock_step(3)).unwrap();
    let b = visual_grasp(&mesh, lo.z, &hand, &lock_step(3)).unwrap();
    assert_eq!(a.contacts, b.contacts);
    assert_eq!(a.q, b.q);
    assert_eq!(a.history, b.history);
    assert_eq!(a.fingers, b.fingers);
    assert_eq!(
        serde_json::to_string(&a.quality).unwrap(),
        serde_json::to_string(&b.quality).unwrap()
    );
    assert_eq!(a.iterations, b.iterations);
}

#[test]
fn the_bottle_like_object_with_four_fingers_and_the_serial_approach() {
    let hand = hand();
    let mesh = bottle_like_mesh(48, 48).unwrap();
    let par = visual_grasp(&mesh, 0.0, &hand, &lock_step(4)).unwrap();
    assert_eq!(par.contacts.len(), 4);
    assert!(par.quality.q3_epsilon > 0.0, "{:?}", par.quality);
    assert!(par.reachable);
    assert!(par.trajectory.is_ok(), "{:?}", par.trajectory.err());
    let serial = VisualGraspParams {
        fingers: 4,
        approach: GraspApproach::Serial {
            index: TableIndex::Epsilon,
        },
        ..VisualGraspParams::default()
    };
    let ser = visual_grasp(&mesh, 0.0, &hand, &serial).unwrap();
    assert_eq!(ser.contacts.len(), 4);
    // The global search maximises Q3 over its candidate set; the local planner follows the
    // force field, not Q3 (the measured ratio is in docs/bench.md; here: the same order).
    assert!(ser.quality.q3_epsilon > 0.0);
    assert!(
        par.quality.q3_epsilon >= 0.5 * ser.quality.q3_epsilon,
        "local {} global {}",
        par.quality.q3_epsilon,
        ser.quality.q3_epsilon
    );
}

#[test]
fn an_index_driven_planner_climbs_its_index_and_keeps_the_grip_centred() {
    let hand = hand();
    let mesh = bottle_like_mesh(48, 48).unwrap();
    let ff = visual_grasp(&mesh, 0.0, &hand, &lock_step(4)).unwrap();
    let mut params = lock_step(4);
    params.rule = PlannerRule::Table {
        index: TableIndex::Epsilon,
        grip_tolerance: Some(0.01),
    };
    params.planner.contour_rings = 3;
    let a = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
    // Steepest ascent on Q3 ends at least as high as the force field's grasp, which does not
    // look at Q3; it is deterministic in lock-step.
    assert!(
        a.quality.q3_epsilon >= ff.quality.q3_epsilon,
        "index-driven {} force field {}",
        a.quality.q3_epsilon,
        ff.quality.q3_epsilon
    );
    assert!(a.iterations.moves > 0);
    let b = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
    assert_eq!(a.contacts, b.contacts);
    // The centre of grip stays within the 1 cm of the centre of mass (of the final surface).
    let com = a.surface.centroid().unwrap();
    let grip = a
        .contacts
        .iter()
        .fold(Vector3::zeros(), |s, (p, _)| s + p.coords)
        / a.contacts.len() as f64;
    assert!(
        (grip - com.coords).norm() <= 0.01,
        "{}",
        (grip - com.coords).norm()
    );
}

#[test]
fn bad_input_is_reported_with_the_stage() {
    let hand = hand();
    let err = visual_grasp(&sphere(0.025), 0.0, &hand, &lock_step(6)).unwrap_err();
    assert!(matches!(err, PipelineError::Planner(_)), "{err}");
    assert!(err.to_string().contains("6 fingers requested"), "{err}");
    // Far too small for the cameras and the hand (4 mm across): refused before anything is
    // rendered, with the measured size and the fix.
    let err = visual_grasp(&sphere(0.002), 0.0, &hand, &lock_step(3)).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(err, PipelineError::Usage { .. })
            && text.contains("too small to see and grasp")
            && text.contains("--fit-size"),
        "{text}"
    );
    // Small but visible (2 cm across, ~0.1 % of each image, less than the lighting
    // gradient's share of the histogram): segmented and grasped.
    let small = visual_grasp(&sphere(0.01), 0.0, &hand, &lock_step(3)).unwrap();
    let c = Point3::new(0.0, 0.0, 0.01);
    for (p, _) in &small.contacts {
        assert!(((p - c).norm() - 0.01).abs() < 0.003, "{p}");
    }
    // Far too big for the hand: the plan stage reports that nothing is reachable.
    let big = sphere(0.1);
    let err = visual_grasp(&big, 0.0, &hand, &lock_step(3)).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("plan stage") && text.contains("no reachable configuration"),
        "{text}"
    );
}

/// On the scorpion (scaled to 14 cm) the parallel grasp is accepted but weak (planar Q3
/// below the default bar of 0.35); the default fallback's global search on the same surface
/// finds a stronger accepted grasp and replaces it, saying so (`rejected` empty: the first
/// grasp was accepted). With `weak_q3: 0` only failures fall back, and the parallel grasp
/// stays.
#[test]
fn a_weak_parallel_grasp_is_replaced_by_a_stronger_global_one() {
    let hand = hand();
    let mut scorpion = TriangleMesh::load(&repo_fixtures::fixture(
        "third_party/scorpion_low_resolution.obj",
    ))
    .unwrap();
    scorpion.fit_size(0.14).unwrap();
    let table = scorpion.bounds().0.z;
    let mut params = lock_step(3);
    params.fallback = VisualGraspParams::default().fallback;
    let g = visual_grasp(&scorpion, table, &hand, &params).unwrap();
    let used = g.fallback.as_ref().expect("the weak grasp was replaced");
    assert!(used.rejected.is_empty(), "{used:?}");
    assert!(used.rejected_q3 < 0.35, "{used:?}");
    assert!(g.acceptance.is_ok(), "{:?}", g.acceptance);
    assert!(g.quality.q3_epsilon > used.rejected_q3, "{:?}", g.quality);
    params.fallback = FailureFallback::GlobalSearch { weak_q3: 0.0 };
    let own = visual_grasp(&scorpion, table, &hand, &params).unwrap();
    assert!(own.fallback.is_none());
    assert!((own.quality.q3_epsilon - used.rejected_q3).abs() < 1e-12);
}
