//! The local planner on analytic surfaces: rest points, symmetry, reachability errors and a
//! user-defined index through the trait.

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Point3, Vector3};
use grasp_planner::{
    IteratedSearchParams, LocalPlanner, LocalPlannerParams, LocalRule, PlannerError, SnapshotStop,
    TableIndex,
};

use crate::surfaces::{
    consecutive_angles, dexmart, ellipsoid_grid, fingers, on_equator, sphere_grid,
};

const R: f64 = 0.025;

#[test]
fn three_fingers_on_a_sphere_end_equilateral_through_the_centre() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    // 63 parallels: one on the equator; 63 meridians: 120° is 21 steps of 5.7°.
    let grid = sphere_grid(c, R, 63);
    // A lopsided start, 15 mm above the equator for one finger.
    let mut start = on_equator(c, R, &[0.0, 90.0, 200.0]);
    start[1].z += 0.015;
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    let info = planner.optimise(&grid, LocalRule::ForceField).unwrap();
    assert!(info.moves > 3, "{info:?}");
    // On a discretised surface the force field settles on a rest point or on the discrete
    // optimum (no neighbour lowers a finger's tangential force).
    assert!(
        matches!(
            info.stop,
            SnapshotStop::AtRest | SnapshotStop::Stuck | SnapshotStop::Cycle
        ),
        "{info:?}"
    );
    let grasp = planner.grasp();
    let pts: Vec<Point3> = grasp.contacts.iter().map(|(p, _)| *p).collect();
    // Equilateral to within one grid step (360°/63 = 5.7°).
    for a in consecutive_angles(c, &pts) {
        assert!(
            (a - 120.0).abs() <= 5.8,
            "angles {:?}",
            consecutive_angles(c, &pts)
        );
    }
    // k_cm = 1: the grasp plane passes within 5 mm of the centre of mass (three contacts
    // define the plane; any plane through the centre is a great circle).
    let n = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).normalize();
    assert!((c - pts[0]).dot(&n).abs() < 0.005, "{pts:?}");
    // The recorded history starts at the start and ends at the final contact.
    for (k, h) in grasp.history.iter().enumerate() {
        assert_eq!(h.last().unwrap().index, grasp.targets[k]);
    }
    // The hand reaches the floating points.
    assert!(info.reachable);
}

#[test]
fn the_sub_grid_refinement_ends_three_fingers_equilateral_between_grid_points() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    // 38 meridians (9.5° apart), as the default reticulum of ~1500 points: 120° is 12.6
    // steps, so the discrete rest point cannot be equilateral.
    let grid = sphere_grid(c, R, 38);
    let mut start = on_equator(c, R, &[0.0, 90.0, 200.0]);
    start[1].z += 0.01;
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    planner.optimise(&grid, LocalRule::ForceField).unwrap();
    let discrete: Vec<Point3> = planner.grasp().contacts.iter().map(|(p, _)| *p).collect();
    let before = consecutive_angles(c, &discrete);
    let discrete_error = before.iter().map(|a| (a - 120.0).abs()).fold(0.0, f64::max);
    assert!(discrete_error > 2.0, "{before:?}");
    let info = planner.refine_sub_grid(&grid).unwrap().unwrap();
    assert_eq!(info.frozen, 0, "{info:?}");
    assert!(info.residual < 0.2 * info.residual_before, "{info:?}");
    let grasp = planner.grasp();
    assert_eq!(grasp.sub_grid, Some(info));
    let pts: Vec<Point3> = grasp.contacts.iter().map(|(p, _)| *p).collect();
    let after = consecutive_angles(c, &pts);
    for a in &after {
        assert!(
            (a - 120.0).abs() < 1.0,
            "{after:?} (discrete {before:?}) {info:?}"
        );
    }
    for (k, (p, n)) in grasp.contacts.iter().enumerate() {
        // On the sphere between its samples (the quadric patch), with its radial normal, and
        // within the trust region (two grid steps) of the discrete rest point.
        assert!(((p - c).norm() - R).abs() < 2e-5, "{}", (p - c).norm() - R);
        assert!(n.dot(&(p - c).normalize()) > 0.9999);
        let step = std::f64::consts::TAU * R / 38.0;
        assert!((p - discrete[k]).norm() <= 2.0 * step * 1.01);
        // The history ends at the refined contact; the target is the nearest grid point.
        assert_eq!(grasp.history[k].last().unwrap().position, *p);
        let nearest = (0..grid.points.len())
            .min_by(|&a, &b| {
                (grid.points[a] - p)
                    .norm()
                    .total_cmp(&(grid.points[b] - p).norm())
            })
            .unwrap();
        assert_eq!(grasp.targets[k], nearest);
    }
    // The plane still passes through the centre (k_cm = 1).
    let n = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).normalize();
    assert!((c - pts[0]).dot(&n).abs() < 0.001, "{pts:?}");
    assert!(grasp.reachable);
}

#[test]
fn refine_force_field_keeps_frozen_fingers_is_deterministic_and_rejects_bad_input() {
    use grasp_planner::{SubGridParams, SubGridStop, refine_force_field};
    use grasp_quality::ForceFieldParams;
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, R, 38);
    let com = grid.centroid().unwrap();
    let nearest = |p: &Point3| {
        (0..grid.points.len())
            .min_by(|&a, &b| {
                (grid.points[a] - p)
                    .norm()
                    .total_cmp(&(grid.points[b] - p).norm())
            })
            .unwrap()
    };
    let targets: Vec<usize> = on_equator(c, R, &[0.0, 110.0, 235.0])
        .iter()
        .map(nearest)
        .collect();
    let (ff, sg) = (ForceFieldParams::default(), SubGridParams::default());
    let run = |frozen: &[bool]| refine_force_field(&grid, &targets, frozen, com, &ff, 1e-3, &sg);
    let free = run(&[false; 3]).unwrap();
    assert_eq!(free, run(&[false; 3]).unwrap(), "deterministic");
    assert!(
        free.info.residual < 0.1 * free.info.residual_before,
        "{:?}",
        free.info
    );
    assert_eq!(free.info.frozen, 0);
    // A frozen finger stays on its grid point; the others still lower the residual.
    let one = run(&[true, false, false]).unwrap();
    assert_eq!(
        one.contacts[0],
        (grid.points[targets[0]], grid.normals[targets[0]])
    );
    assert_eq!(one.anchors[0], targets[0]);
    assert_eq!(one.info.frozen, 1);
    assert!(
        one.info.residual < one.info.residual_before,
        "{:?}",
        one.info
    );
    // All frozen: nothing moves.
    let all = run(&[true; 3]).unwrap();
    assert_eq!(all.info.steps, 0);
    assert_eq!(all.info.stop, SubGridStop::StepFloor);
    assert_eq!(all.info.residual, all.info.residual_before);
    // Bad input: typed errors.
    assert!(matches!(
        run(&[false; 2]),
        Err(PlannerError::LengthMismatch { .. })
    ));
    assert!(matches!(
        refine_force_field(&grid, &[0, 1, 99_999], &[false; 3], com, &ff, 1e-3, &sg),
        Err(PlannerError::Surface { .. })
    ));
    for bad in [
        SubGridParams {
            trust_steps: 0.0,
            ..sg
        },
        SubGridParams {
            min_step: f64::NAN,
            ..sg
        },
        SubGridParams { max_steps: 0, ..sg },
        SubGridParams {
            patch_rings: 0,
            ..sg
        },
    ] {
        assert!(matches!(
            refine_force_field(&grid, &targets, &[false; 3], com, &ff, 1e-3, &bad),
            Err(PlannerError::InvalidParameter { .. })
        ));
    }
    assert!(matches!(
        refine_force_field(&grid, &targets, &[false; 3], com, &ff, -1.0, &sg),
        Err(PlannerError::InvalidParameter {
            name: "length_unit",
            ..
        })
    ));
}

#[test]
fn without_sub_grid_parameters_the_contacts_stay_on_grid_points() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    let grid = sphere_grid(c, R, 38);
    let start = on_equator(c, R, &[0.0, 90.0, 200.0]);
    let params = LocalPlannerParams {
        sub_grid: None,
        ..LocalPlannerParams::default()
    };
    let mut planner = LocalPlanner::new(&hand, &f, &grid, &start, params).unwrap();
    // Before any snapshot: a clear error, not a silent no-op.
    let mut fresh =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    assert!(matches!(
        fresh.refine_sub_grid(&grid),
        Err(PlannerError::Surface { .. })
    ));
    planner.optimise(&grid, LocalRule::ForceField).unwrap();
    let before = planner.grasp();
    assert_eq!(planner.refine_sub_grid(&grid).unwrap(), None);
    assert_eq!(planner.grasp(), before);
    for (k, (p, _)) in before.contacts.iter().enumerate() {
        assert_eq!(*p, grid.points[before.targets[k]]);
    }
}

#[test]
fn four_fingers_on_a_sphere_end_ninety_degrees_apart() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "ring", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, 0.02, 36);
    let start = on_equator(c, 0.02, &[0.0, 70.0, 180.0, 250.0]);
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    let info = planner.optimise(&grid, LocalRule::ForceField).unwrap();
    let pts: Vec<Point3> = planner.grasp().contacts.iter().map(|(p, _)| *p).collect();
    let angles = consecutive_angles(c, &pts);
    // From 70°/110° gaps (errors of 20°) toward 90°: the total error at least halves and no
    // gap gets worse; with the palm of this placement the hand's reach stops some fingers
    // one or two grid steps (10°) short on this small sphere.
    let start_error: f64 = [70.0f64, 110.0, 70.0, 110.0]
        .iter()
        .map(|a| (a - 90.0).abs())
        .sum();
    let end_error: f64 = angles.iter().map(|a| (a - 90.0).abs()).sum();
    for a in &angles {
        assert!(
            (a - 90.0).abs() <= 20.0 + 1e-9,
            "angles {angles:?} {info:?}"
        );
    }
    assert!(end_error <= 0.5 * start_error, "{angles:?}");
}

#[test]
fn an_equilateral_start_is_already_at_rest() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, R, 33);
    let start = on_equator(c, R, &[0.0, 120.0, 240.0]);
    // Without the (asymmetric) hand barriers the symmetric layout is an exact rest point of
    // eq. (3.2); unreachable points stay excluded.
    let mut params = LocalPlannerParams::default();
    params.reach.joint_limit_gain = 0.0;
    params.reach.singularity_gain = 0.0;
    params.reach.collision_gain = 0.0;
    params.reach.unreachable_magnitude = 0.0;
    let mut planner = LocalPlanner::new(&hand, &f, &grid, &start, params).unwrap();
    let info = planner.optimise(&grid, LocalRule::ForceField).unwrap();
    assert_eq!(info.moves, 0, "{info:?}");
    assert_eq!(info.stop, SnapshotStop::AtRest);
    assert!(info.residual <= LocalPlannerParams::default().force_field.sigma_f);
}

#[test]
fn an_ellipsoid_snapshot_sequence_keeps_the_targets_and_converges() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    // Shrinking ellipsoids, as the reconstruction would publish them.
    let grids: Vec<_> = [1.15, 1.07, 1.0]
        .iter()
        .map(|s| ellipsoid_grid(c, Vector3::new(0.03, 0.022, 0.045) * *s, 36))
        .collect();
    let start = on_equator(c, 0.035, &[10.0, 100.0, 230.0]);
    let mut planner =
        LocalPlanner::new(&hand, &f, &grids[0], &start, LocalPlannerParams::default()).unwrap();
    let mut last = None;
    for g in &grids {
        last = Some(planner.optimise(g, LocalRule::ForceField).unwrap());
    }
    let grasp = planner.grasp();
    assert_eq!(grasp.snapshots, 3);
    let last = last.unwrap();
    assert!(
        matches!(
            last.stop,
            SnapshotStop::AtRest | SnapshotStop::Stuck | SnapshotStop::Cycle
        ),
        "{last:?}"
    );
    // k_cm = 1: the grasp plane passes within 5 mm of the centre of mass.
    let p: Vec<Point3> = grasp.contacts.iter().map(|(p, _)| *p).collect();
    let n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
    assert!((c - p[0]).dot(&n).abs() < 0.005, "{p:?}");
    // The targets are reticulum indices carried over: the final contacts are points of the
    // final grid.
    for (k, &t) in grasp.targets.iter().enumerate() {
        assert_eq!(grids[2].points[t], p[k]);
    }
    // A snapshot of another size is rejected.
    let other = sphere_grid(c, R, 20);
    assert!(matches!(
        planner.optimise(&other, LocalRule::ForceField),
        Err(PlannerError::Surface { .. })
    ));
}

#[test]
fn an_object_too_big_for_the_hand_is_a_clear_error() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.3);
    let grid = sphere_grid(c, 0.3, 20);
    let start = on_equator(c, 0.3, &[0.0, 120.0, 240.0]);
    let err =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap_err();
    assert!(matches!(err, PlannerError::Unreachable { .. }), "{err}");
    assert!(err.to_string().contains("no reachable configuration"));
}

#[test]
fn more_fingers_than_the_hand_has_is_an_error() {
    let hand = dexmart();
    let grid = sphere_grid(Point3::origin(), R, 12);
    let six = vec![0, 1, 2, 3, 4, 0];
    let start = vec![Point3::origin(); 6];
    let err =
        LocalPlanner::new(&hand, &six, &grid, &start, LocalPlannerParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            PlannerError::FingerCount {
                requested: 6,
                available: 5
            }
        ),
        "{err}"
    );
}

#[test]
fn zero_contour_rings_is_an_error() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    let grid = sphere_grid(c, R, 24);
    let start = on_equator(c, R, &[0.0, 120.0, 240.0]);
    let params = LocalPlannerParams {
        contour_rings: 0,
        ..LocalPlannerParams::default()
    };
    let err = LocalPlanner::new(&hand, &f, &grid, &start, params).unwrap_err();
    assert!(
        matches!(
            err,
            PlannerError::InvalidParameter {
                name: "contour_rings",
                ..
            }
        ),
        "{err}"
    );
}

/// A user-defined index, written outside the crate: the perimeter of the contact polygon.
struct Perimeter;
impl GraspQualityIndex for Perimeter {
    fn name(&self) -> &str {
        "perimeter"
    }
    fn evaluate(&self, q: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let n = q.contacts.len();
        if n < 2 {
            return Err(CoreError::QualityUndefined {
                index: "perimeter".into(),
                reason: "fewer than two contacts".into(),
            });
        }
        Ok((0..n)
            .map(|k| (q.contacts[(k + 1) % n].position - q.contacts[k].position).norm())
            .sum())
    }
}

#[test]
fn a_user_defined_index_drives_the_planner_through_the_trait() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, R, 24);
    let start = on_equator(c, R, &[0.0, 60.0, 150.0]);
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    let before: Vec<Point3> = planner.targets().iter().map(|&i| grid.points[i]).collect();
    let p0: f64 = (0..3)
        .map(|k| (before[(k + 1) % 3] - before[k]).norm())
        .sum();
    let info = planner
        .optimise(&grid, LocalRule::Index(&Perimeter))
        .unwrap();
    assert_eq!(info.stop, SnapshotStop::AtRest);
    let after: Vec<Point3> = planner.grasp().contacts.iter().map(|(p, _)| *p).collect();
    let p1: f64 = (0..3).map(|k| (after[(k + 1) % 3] - after[k]).norm()).sum();
    assert!(p1 > p0 + 0.01, "perimeter {p0} -> {p1}");
    // The largest perimeter of a triangle on a sphere: equilateral on a great circle, 3√3 R.
    assert!(p1 > 0.9 * 3.0 * 3f64.sqrt() * R, "{p1}"); // within the hand's reach
    assert!(
        (info.residual + p1).abs() < 1e-12,
        "{} {} {:?}",
        info.residual,
        p1,
        info
    );
}

#[test]
fn the_best_finger_subset_is_chosen_by_reach() {
    let hand = dexmart();
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, R, 33);
    let start = on_equator(c, R, &[0.0, 120.0, 240.0]);
    let planner =
        LocalPlanner::with_best_fingers(&hand, 3, &grid, &start, LocalPlannerParams::default())
            .unwrap();
    let names: Vec<&str> = planner
        .grasp()
        .fingers
        .iter()
        .map(|&f| hand.fingers()[f].name.as_str())
        .collect();
    assert!(names.contains(&"thumb"), "{names:?}");
    // Index and middle sit side by side: the spread pair wins.
    assert!(
        !(names.contains(&"index") && names.contains(&"middle")),
        "{names:?}"
    );
    assert!(matches!(
        LocalPlanner::with_best_fingers(&hand, 6, &grid, &start, LocalPlannerParams::default()),
        Err(PlannerError::FingerCount {
            requested: 6,
            available: 5
        })
    ));
}

/// The oval ellipsoid of the index-driven tests (semi-axes 4, 3 and 8 cm about
/// (0, 0, 0.1) m, 40 parallels) and a lopsided 3-finger start on its equator (0°, 100°,
/// 220°).
fn oval_ellipsoid_and_start() -> (grasp_core::SurfaceGrid, Vec<Point3>) {
    let c = Point3::new(0.0, 0.0, 0.1);
    let semi = Vector3::new(0.04, 0.03, 0.08);
    let start = [0.0f64, 100.0, 220.0]
        .iter()
        .map(|a| {
            c + Vector3::new(
                semi.x * a.to_radians().cos(),
                semi.y * a.to_radians().sin(),
                0.0,
            )
        })
        .collect();
    (ellipsoid_grid(c, semi, 40), start)
}

#[test]
fn an_index_at_the_reach_of_its_palm_climbs_on_with_the_palm_following() {
    // 3 fingers on an oval ellipsoid, Q3 (planar epsilon, μ = 0.5) driving the planner. From
    // the palms placed for its current targets the climb stops at Q3 = 0.4709: the moves
    // that raise Q3 further are out of reach from there. With the palm placed for one of
    // those moves (the palm following), the climb goes on to 0.4739.
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "middle"]);
    let (grid, start) = oval_ellipsoid_and_start();
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    let q3 = TableIndex::Epsilon;
    let info = planner.optimise(&grid, LocalRule::Index(&q3)).unwrap();
    assert_eq!(info.stop, SnapshotStop::AtRest, "{info:?}");
    assert!(info.reachable, "{info:?}");
    let value = -info.residual;
    assert!(value > 0.4725, "Q3 {value}: the palm did not follow");
    // A final pass with contours twice as wide does not lose it.
    let err = planner.polish_index(&grid, &q3, 1).unwrap_err();
    assert!(
        matches!(err, PlannerError::InvalidParameter { name: "rings", .. }),
        "{err}"
    );
    let polished = planner.polish_index(&grid, &q3, 4).unwrap();
    assert!(-polished.residual >= value, "{value} -> {polished:?}");
    assert!(polished.reachable);
    assert_eq!(planner.grasp().snapshots, 2);
}

#[test]
fn kicks_and_re_climbs_raise_an_index_the_hand_still_reaches() {
    // The ellipsoid of the palm-following test, Q1 (planar frictionless smallest singular
    // value) driving the planner: the steepest ascent and its wider final pass stop on a
    // maximum; the iterated local search (kicks 5–6 rings away, re-climbs) leaves it.
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "middle"]);
    let (grid, start) = oval_ellipsoid_and_start();
    let q1 = TableIndex::MinSingularValue;
    let climbed = || {
        let mut planner =
            LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
        planner.optimise(&grid, LocalRule::Index(&q1)).unwrap();
        let polished = planner.polish_index(&grid, &q1, 4).unwrap();
        assert!(polished.reachable);
        (planner, -polished.residual)
    };
    let (mut planner, polished) = climbed();
    let before = planner.grasp();
    let params = IteratedSearchParams::default();
    let info = planner.iterate_index(&grid, &q1, &params).unwrap();
    assert!((info.initial_value - polished).abs() < 1e-12, "{info:?}");
    // Measured: 0.880 → 0.935 in the first of two rounds (16 re-climbs).
    assert!(info.improvements >= 1 && info.value > 0.93, "{info:?}");
    assert!(info.climbs >= params.kicks_per_round, "{info:?}");
    assert!(info.rounds <= params.max_rounds);
    let after = planner.grasp();
    // The reported value is the final grasp's, the hand reaches it, and the search counts
    // as one more pass; every finger's history ends on its target.
    let value = q1
        .evaluate(&GraspQuery {
            contacts: &after
                .targets
                .iter()
                .map(|&i| grasp_core::Contact {
                    position: grid.points[i],
                    normal: grid.normals[i],
                    model: LocalPlannerParams::default().contact_model,
                })
                .collect::<Vec<_>>(),
            center_of_mass: grid.centroid().unwrap(),
        })
        .unwrap();
    assert!((value - info.value).abs() < 1e-12, "{value} vs {info:?}");
    assert!(after.reachable);
    assert_eq!(after.snapshots, before.snapshots + 1);
    assert!(after.iterations > before.iterations);
    assert_eq!(after.iterated_search, Some(info));
    for (k, h) in after.history.iter().enumerate() {
        assert_eq!(h.last().unwrap().index, after.targets[k]);
    }
    // Deterministic: the same search from the same state ends on the same grasp.
    let (mut again, _) = climbed();
    assert_eq!(again.iterate_index(&grid, &q1, &params).unwrap(), info);
    assert_eq!(again.grasp(), after);
    // Bad parameters and a foreign grid are errors.
    for (bad, name) in [
        (
            IteratedSearchParams {
                kick_reach: 2,
                ..params
            },
            "kick_reach",
        ),
        (
            IteratedSearchParams {
                kicks_per_round: 0,
                ..params
            },
            "kicks_per_round",
        ),
        (
            IteratedSearchParams {
                max_rounds: 0,
                ..params
            },
            "max_rounds",
        ),
    ] {
        let err = planner.iterate_index(&grid, &q1, &bad).unwrap_err();
        assert!(
            matches!(err, PlannerError::InvalidParameter { name: n, .. } if n == name),
            "{err}"
        );
        let err = LocalPlanner::new(
            &hand,
            &f,
            &grid,
            &start,
            LocalPlannerParams {
                iterated_search: Some(bad),
                ..LocalPlannerParams::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(err, PlannerError::InvalidParameter { name: n, .. } if n == name),
            "{err}"
        );
    }
    // A grasp not (yet) reached is left alone.
    let mut fresh =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    let targets = fresh.targets().to_vec();
    let idle = fresh.iterate_index(&grid, &q1, &params).unwrap();
    assert_eq!((idle.rounds, idle.climbs), (0, 0), "{idle:?}");
    assert_eq!(fresh.targets(), targets.as_slice());
    // Its report is kept, and no pass is counted.
    assert_eq!(fresh.grasp().iterated_search, Some(idle));
    assert_eq!(fresh.grasp().snapshots, 0);
    let other = ellipsoid_grid(
        Point3::new(0.0, 0.0, 0.1),
        Vector3::new(0.04, 0.03, 0.08),
        30,
    );
    assert!(matches!(
        planner.iterate_index(&other, &q1, &params),
        Err(PlannerError::Surface { .. })
    ));
}
