//! Table 3.1's index-driven cells on the YCB mustard bottle, as `cargo xtask bench`
//! computes them (4 fingers, lock-step, [`INDEX_DRIVEN_RINGS`]): the local planner driven by
//! Q1, Q2 or Q3 against the serial search's optimum on the same final surface.

use grasp_bench::INDEX_DRIVEN_RINGS;
use grasp_pipeline::grasp_planner::TableIndex;
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::{
    FailureFallback, FeedMode, GraspApproach, PlannerRule, VisualGraspParams, visual_grasp,
};

fn hand() -> Hand {
    Hand::from_urdf_str(
        grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
        &HandOptions::default(),
    )
    .unwrap()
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

/// Table 3.1's index-driven cell for the YCB bottle (4 fingers, lock-step): Q_k of the
/// local planner driven by `index` against the serial search's optimum for `index` on the
/// same final surface with the same fingers, as `cargo xtask bench` computes it.
fn bottle_local_and_global(k_cm: f64, index: TableIndex) -> (f64, f64) {
    use grasp_pipeline::grasp_planner::{GlobalPlannerParams, PlaneFamily, global_search};
    let hand = hand();
    let root = repo_fixtures::fixture("");
    let mesh = TriangleMesh::load(&root.join("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let mut params = lock_step(4);
    params.planner.force_field.k_cm = k_cm;
    params.rule = PlannerRule::Table {
        index,
        grip_tolerance: (k_cm > 0.0).then_some(0.01),
    };
    params.planner.contour_rings = INDEX_DRIVEN_RINGS;
    let local = visual_grasp(&mesh, mesh.bounds().0.z, &hand, &params).unwrap();
    let planes = if k_cm > 0.0 {
        PlaneFamily::ThroughCenterOfMass {
            grip_tolerance: 0.01,
        }
    } else {
        PlaneFamily::Offsets {
            count: 5,
            span: 0.5,
        }
    };
    let search = global_search(
        &hand,
        &local.fingers,
        &local.surface,
        &[&index],
        &GlobalPlannerParams {
            planes,
            plane_directions: 24,
            ..GlobalPlannerParams::default()
        },
        &|_, _| {},
    )
    .unwrap();
    let q = local.quality;
    let l = match index {
        TableIndex::MinSingularValue => q.q1_min_singular_value,
        TableIndex::EllipsoidVolume => q.q2_ellipsoid_volume,
        TableIndex::Epsilon => q.q3_epsilon,
    };
    (l, search.best[0].value)
}

#[test]
fn on_the_ycb_bottle_the_q3_driven_planner_comes_within_10_percent_of_the_global_search() {
    // k_cm = 0. Following only the moves the re-placed palm reaches with every other finger
    // in place, it stopped at 0.88 of the global optimum.
    let (l, g) = bottle_local_and_global(0.0, TableIndex::Epsilon);
    assert!(l >= 0.9 * g, "local {l:.3} global {g:.3}");
}

#[test]
fn on_the_ycb_bottle_the_q1_driven_planner_comes_within_10_percent_of_the_global_search() {
    // k_cm = 0. The steepest ascent and its wider final pass stopped at 0.87 of the global
    // optimum (a maximum whose improving moves the hand does not reach); the iterated local
    // search's kicks and re-climbs take it past the optimum of the global search's
    // subsampled candidates (1.11 of it).
    let (l, g) = bottle_local_and_global(0.0, TableIndex::MinSingularValue);
    assert!(l >= 0.9 * g, "local {l:.3} global {g:.3}");
}

#[test]
fn on_the_ycb_bottle_the_grip_centred_q2_ascent_reaches_the_global_search() {
    // k_cm = 1 (centre of grip within 1 cm of the centre of mass). Each finger taking its
    // best move in turn (Gauss–Seidel) stopped at 0.53 of the global optimum; the one best
    // move over all fingers per iteration goes past it (the global search subsamples).
    let (l, g) = bottle_local_and_global(1.0, TableIndex::EllipsoidVolume);
    assert!(l >= 0.9 * g, "local {l:.3} global {g:.3}");
}

#[test]
fn as_the_thesis_ran_it_the_local_grasp_is_in_the_set_and_no_ratio_exceeds_one() {
    // Table 3.1's faithful reading on the bottle, k_cm = 1: the thesis' planner against the
    // exhaustive search from its own palm, under every convention.
    let hand = hand();
    let root = repo_fixtures::fixture("");
    let mesh = TriangleMesh::load(&root.join("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let row = grasp_bench::faithful_row(&mesh, &hand, 4, 1.0).unwrap();
    assert_eq!(row.local_in_set, Ok(()), "{:?}", row.local_in_set);
    assert!(row.local_grip_mm <= 1e3 * grasp_bench::FAITHFUL_GRIP_TOLERANCE);
    assert!(row.tuples > 1000, "{}", row.tuples);
    assert_eq!(row.cells.len(), 4);
    for cell in &row.cells {
        for (k, r) in cell.ratios().iter().enumerate() {
            let r = r.unwrap_or_else(|| panic!("{:?} Q{}: no optimum", cell.convention, k + 1));
            assert!(r <= 1.0 + 1e-9, "{:?} Q{}: {r}", cell.convention, k + 1);
        }
    }
    // Under the 3-D convention Q1 of the force field's grasp is within 20 % of the optimum
    // (the thesis' Q1 pattern: local = global on the bottle).
    let spatial = &row.cells[3];
    assert!(spatial.ratios()[0].unwrap() > 0.8, "{:?}", spatial.ratios());
}
