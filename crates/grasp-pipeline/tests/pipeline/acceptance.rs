//! The acceptance test of a visual grasp: repeated free-running runs on several objects are
//! accepted; each check of `accept_grasp` fails on a grasp made to violate it; the checks
//! before the work fail fast with a message naming the fix.

use grasp_pipeline::grasp_core::{Point3, Unit, Vector3};
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::{
    AcceptanceParams, GraspStatus, PipelineError, ReasonCode, VisualGraspParams,
    VisualPreshapeParams, accept_grasp, check_object_fits, triangle_mesh::procedural_shapes,
    visual_grasp,
};

fn hand() -> Hand {
    Hand::from_urdf_str(
        grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
        &HandOptions::default(),
    )
    .unwrap()
}

fn shape(name: &str) -> grasp_pipeline::triangle_mesh::TriangleMesh {
    procedural_shapes()
        .unwrap()
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no shape {name}"))
        .1
}

/// Free-running (the default feed), three runs each on the default scene's object with 3
/// and with 4 fingers and on a sphere resting on the table (whose grasps used to put the
/// palm through it) with 3: every run is accepted, with Q3 within 10 % of the run-to-run
/// best. (The whole unseen set is measured, not asserted, in `docs/bench.md`: on some
/// objects runs still fail the acceptance test.)
#[test]
fn repeated_free_running_runs_are_accepted() {
    let hand = hand();
    for (name, fingers) in [("bottle-like", 3), ("bottle-like", 4), ("sphere", 3)] {
        let mesh = shape(name);
        let params = VisualGraspParams {
            fingers,
            ..VisualGraspParams::default()
        };
        let mut q3 = Vec::new();
        for run in 0..3 {
            let g = visual_grasp(&mesh, 0.0, &hand, &params).unwrap();
            assert_eq!(
                g.acceptance.status,
                GraspStatus::Ok,
                "{name}, {fingers} fingers, run {run}: {}",
                g.acceptance.summary()
            );
            assert!(g.acceptance.reasons.is_empty());
            assert!(g.acceptance.checks.force_closure_3d);
            assert!(g.acceptance.checks.q3_epsilon >= 0.1);
            assert!(g.acceptance.checks.min_link_height_m >= -0.001);
            q3.push(g.quality.q3_epsilon);
        }
        eprintln!("{name}, {fingers} fingers: Q3 {q3:?}");
        let best = q3.iter().copied().fold(0.0, f64::max);
        let worst = q3.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            best - worst <= 0.1 * best,
            "{name}, {fingers} fingers: Q3 {q3:?}"
        );
    }
}

/// Each check, on a real accepted grasp altered to violate it, gives its reason code.
#[test]
fn each_check_reports_its_reason() {
    let hand = hand();
    let mesh = shape("bottle-like");
    let g = visual_grasp(&mesh, 0.0, &hand, &VisualGraspParams::default()).unwrap();
    assert!(g.acceptance.is_ok(), "{}", g.acceptance.summary());
    let params = AcceptanceParams::default();
    let codes = |g: &grasp_pipeline::VisualGrasp, table: f64| -> Vec<ReasonCode> {
        accept_grasp(g, &hand, table, &params)
            .unwrap()
            .reasons
            .iter()
            .map(|r| r.code)
            .collect()
    };
    assert!(codes(&g, 0.0).is_empty());

    let mut unreachable = g.clone();
    unreachable.reachable = false;
    assert_eq!(codes(&unreachable, 0.0), vec![ReasonCode::Unreachable]);

    let mut no_trajectory = g.clone();
    no_trajectory.trajectory = Err(std::sync::Arc::new(PipelineError::Planner(
        grasp_pipeline::grasp_planner::PlannerError::InvalidParameter {
            name: "fingertip IK",
            value: 1.0,
            expected: "a path the IK follows",
        },
    )));
    assert_eq!(codes(&no_trajectory, 0.0), vec![ReasonCode::NoTrajectory]);

    // A contact 5 mm off the surface along its normal.
    let mut off = g.clone();
    let (p, n) = off.contacts[0];
    off.contacts[0] = (p + n.into_inner() * 0.005, n);
    assert!(codes(&off, 0.0).contains(&ReasonCode::ContactOffSurface));

    // Every normal turned to +z: no planar closure, no 3-D closure.
    let mut flat = g.clone();
    for c in &mut flat.contacts {
        c.1 = Unit::new_normalize(Vector3::z());
    }
    flat.quality.q3_epsilon = 0.0;
    let c = codes(&flat, 0.0);
    assert!(c.contains(&ReasonCode::WeakClosure), "{c:?}");
    assert!(c.contains(&ReasonCode::NotForceClosure3d), "{c:?}");

    // The table 5 cm higher than the one the grasp was planned on.
    assert!(codes(&g, 0.05).contains(&ReasonCode::BelowTable));

    let mut bad = params;
    bad.min_q3 = f64::NAN;
    assert!(accept_grasp(&g, &hand, 0.0, &bad).is_err());
}

/// A mesh in millimetres (1.9 m tall) is refused before any rendering, with the fix.
#[test]
fn object_size_is_checked_against_the_stations_before_rendering() {
    let params = VisualPreshapeParams::default();
    let cuboid = |lo: [f64; 3], hi: [f64; 3]| {
        grasp_pipeline::triangle_mesh::TriangleMesh::new(
            (0..8)
                .map(|k| {
                    let pick = |bit: usize, a: f64, b: f64| if k >> bit & 1 == 1 { b } else { a };
                    Point3::new(
                        pick(0, lo[0], hi[0]),
                        pick(1, lo[1], hi[1]),
                        pick(2, lo[2], hi[2]),
                    )
                })
                .collect(),
            vec![[0, 1, 2], [4, 5, 6]],
        )
        .unwrap()
    };
    let err =
        check_object_fits(&cuboid([-0.5, -0.3, 0.0], [0.5, 0.3, 1.9]), 0.0, &params).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, PipelineError::Usage { .. }));
    assert!(
        text.contains("1.900 m")
            && text.contains("millimetres")
            && text.contains("--fit-size 0.15"),
        "{text}"
    );
    let small = check_object_fits(&cuboid([0.0; 3], [0.004; 3]), 0.0, &params)
        .unwrap_err()
        .to_string();
    assert!(small.contains("too small"), "{small}");
    let aside = check_object_fits(&cuboid([0.5, 0.5, 0.0], [0.6, 0.6, 0.1]), 0.0, &params)
        .unwrap_err()
        .to_string();
    assert!(aside.contains("near the origin"), "{aside}");
    check_object_fits(
        &cuboid([-0.05, -0.05, 0.0], [0.05, 0.05, 0.14]),
        0.0,
        &params,
    )
    .unwrap();
}
