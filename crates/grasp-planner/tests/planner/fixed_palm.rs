//! The exhaustive fixed-palm search of Table 3.1 against brute force.

use grasp_core::{
    Contact, ContactModel, GraspQualityIndex, GraspQuery, Point3, SurfaceGrid, Vector3,
};
use grasp_planner::{
    ConventionIndex, FixedPalmSearchParams, HandReach, LocalGrasp, LocalPlanner,
    LocalPlannerParams, LocalRule, PalmFollowing, PlannerError, TableConvention, TableIndex,
    fixed_palm_search,
};
use hand_model::Hand;

use crate::surfaces::{dexmart, ellipsoid_grid, fingers, on_equator};

fn thesis_planner_grasp(hand: &Hand, f: &[usize], grid: &SurfaceGrid) -> LocalGrasp {
    let c = grid.centroid().unwrap();
    let start = on_equator(c, 0.028, &[0.0, 100.0, 220.0]);
    let params = LocalPlannerParams {
        sub_grid: None,
        palm_following: PalmFollowing::Off,
        ..LocalPlannerParams::default()
    };
    let mut local = LocalPlanner::new(hand, f, grid, &start, params).unwrap();
    local.optimise(grid, LocalRule::ForceField).unwrap();
    local.grasp()
}

/// Every ordered tuple of distinct grid points, checked one by one: grip tolerance, each
/// finger alone, then the index, then the fingers together — the best value that passes.
fn brute_force(
    hand: &Hand,
    f: &[usize],
    g: &LocalGrasp,
    grid: &SurfaceGrid,
    index: &dyn GraspQualityIndex,
    tol: Option<f64>,
) -> Option<(f64, Vec<usize>)> {
    let com = grid.centroid().unwrap();
    let params = FixedPalmSearchParams::default();
    let mut reach = HandReach::new(hand, f, g.palm_pose, g.q.clone(), params.reach).unwrap();
    let n = grid.points.len();
    let alone: Vec<Vec<bool>> = (0..3)
        .map(|k| {
            (0..n)
                .map(|i| {
                    reach
                        .reaches_alone(k, &grid.points[i], &grid.normals[i])
                        .unwrap()
                })
                .collect()
        })
        .collect();
    let mut best: Option<(f64, Vec<usize>)> = None;
    for a in 0..n {
        for b in 0..n {
            for c in 0..n {
                let t = [a, b, c];
                if a == b || b == c || a == c || !(0..3).all(|k| alone[k][t[k]]) {
                    continue;
                }
                let grip =
                    (grid.points[a].coords + grid.points[b].coords + grid.points[c].coords) / 3.0;
                if tol.is_some_and(|tol| (grip - com.coords).norm() > tol) {
                    continue;
                }
                let contacts: Vec<Contact> = t
                    .iter()
                    .map(|&i| Contact {
                        position: grid.points[i],
                        normal: grid.normals[i],
                        model: params.contact_model,
                    })
                    .collect();
                let Ok(v) = index.evaluate(&GraspQuery {
                    contacts: &contacts,
                    center_of_mass: com,
                }) else {
                    continue;
                };
                if best.as_ref().is_some_and(|(bv, _)| v <= *bv) {
                    continue;
                }
                // The fingers together, each against the others.
                let mut ok = true;
                for (k, &i) in t.iter().enumerate() {
                    let cand = reach
                        .evaluate(k, &grid.points[i], &grid.normals[i])
                        .unwrap();
                    reach.commit(k, &cand).unwrap();
                }
                for (k, &i) in t.iter().enumerate() {
                    let cand = reach
                        .evaluate(k, &grid.points[i], &grid.normals[i])
                        .unwrap();
                    ok &= cand.reachable && cand.collision.is_finite();
                }
                if ok {
                    best = Some((v, t.to_vec()));
                }
            }
        }
    }
    best
}

#[test]
fn the_fixed_palm_search_finds_the_brute_force_optimum() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "middle"]);
    let grid = ellipsoid_grid(
        Point3::new(0.0, 0.0, 0.1),
        Vector3::new(0.034, 0.027, 0.022),
        14,
    );
    let g = thesis_planner_grasp(&hand, &f, &grid);
    assert!(g.reachable);
    let object = TableConvention::PlanarObjectRadius { radius: 0.034 };
    for (tol, convention) in [
        (Some(0.01), TableConvention::PlanarGraspRadius),
        (Some(0.007), object),
        (None, object),
    ] {
        let indices: Vec<ConventionIndex> = TableIndex::ALL
            .iter()
            .map(|&index| ConventionIndex { index, convention })
            .collect();
        let dyn_indices: Vec<&dyn GraspQualityIndex> = indices
            .iter()
            .map(|i| i as &dyn GraspQualityIndex)
            .collect();
        let params = FixedPalmSearchParams {
            grip_tolerance: tol,
            ..FixedPalmSearchParams::default()
        };
        let search = fixed_palm_search(
            &hand,
            &g.fingers,
            g.palm_pose,
            &g.q,
            &grid,
            &dyn_indices,
            &params,
        )
        .unwrap();
        let sizes: Vec<usize> = search.candidate_points.iter().map(Vec::len).collect();
        assert!(search.tuples > 0, "{tol:?} {sizes:?}");
        assert!(search.candidate_points.iter().all(|c| !c.is_empty()));
        for (k, index) in indices.iter().enumerate() {
            let brute = brute_force(&hand, &g.fingers, &g, &grid, index, tol);
            let found = search.best[k]
                .as_ref()
                .map(|b| (b.value, b.targets.clone()));
            match (found, brute) {
                (Some((v, t)), Some((bv, _))) => {
                    assert!(
                        (v - bv).abs() <= 1e-12 * bv.abs().max(1.0),
                        "{tol:?} {convention:?} {k}: search {v} at {t:?}, brute force {bv}"
                    );
                }
                (None, None) => {}
                (a, b) => panic!("{tol:?} {convention:?} {k}: search {a:?}, brute {b:?}"),
            }
        }
    }
}

#[test]
fn the_local_grasp_is_in_the_set_and_never_beats_its_optimum() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "middle"]);
    let grid = ellipsoid_grid(
        Point3::new(0.0, 0.0, 0.1),
        Vector3::new(0.036, 0.028, 0.024),
        20,
    );
    let g = thesis_planner_grasp(&hand, &f, &grid);
    assert!(g.reachable);
    let indices: Vec<&dyn GraspQualityIndex> = TableIndex::ALL
        .iter()
        .map(|i| i as &dyn GraspQualityIndex)
        .collect();
    let params = FixedPalmSearchParams {
        grip_tolerance: None,
        ..FixedPalmSearchParams::default()
    };
    let search = fixed_palm_search(
        &hand,
        &g.fingers,
        g.palm_pose,
        &g.q,
        &grid,
        &indices,
        &params,
    )
    .unwrap();
    // Each local target is one of its finger's candidate points.
    for (k, t) in g.targets.iter().enumerate() {
        assert!(
            search.candidate_points[k].contains(t),
            "finger {k} target {t}"
        );
    }
    let com = grid.centroid().unwrap();
    let contacts: Vec<Contact> = g
        .contacts
        .iter()
        .map(|(p, n)| Contact {
            position: *p,
            normal: *n,
            model: ContactModel::HardFinger { friction: 0.5 },
        })
        .collect();
    let query = GraspQuery {
        contacts: &contacts,
        center_of_mass: com,
    };
    for (k, index) in indices.iter().enumerate() {
        let local = index.evaluate(&query).unwrap();
        let global = search.best[k].as_ref().unwrap().value;
        assert!(
            local <= global + 1e-12,
            "{}: {local} > {global}",
            index.name()
        );
    }
    // The Q3 optimum of an ellipsoid from this palm is a real grasp.
    assert!(search.best[2].as_ref().unwrap().value > 0.1);
}

#[test]
fn a_set_beyond_the_limit_is_refused() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "middle"]);
    let grid = ellipsoid_grid(
        Point3::new(0.0, 0.0, 0.1),
        Vector3::new(0.034, 0.027, 0.022),
        14,
    );
    let g = thesis_planner_grasp(&hand, &f, &grid);
    let params = FixedPalmSearchParams {
        grip_tolerance: None,
        max_tuples: 10,
        ..FixedPalmSearchParams::default()
    };
    let err = fixed_palm_search(
        &hand,
        &g.fingers,
        g.palm_pose,
        &g.q,
        &grid,
        &[&TableIndex::Epsilon],
        &params,
    )
    .unwrap_err();
    assert!(
        matches!(err, PlannerError::SearchTooLarge { limit: 10, .. }),
        "{err}"
    );
    let bad = FixedPalmSearchParams {
        grip_tolerance: Some(f64::NAN),
        ..FixedPalmSearchParams::default()
    };
    let err = fixed_palm_search(
        &hand,
        &g.fingers,
        g.palm_pose,
        &g.q,
        &grid,
        &[&TableIndex::Epsilon],
        &bad,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        PlannerError::InvalidParameter {
            name: "grip_tolerance",
            ..
        }
    ));
}
