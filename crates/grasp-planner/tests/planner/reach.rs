//! `HandReach`: its memo of finger evaluations agrees with a fresh evaluation, after another
//! finger moved (only the finger–finger clearance depends on the others) and after the
//! finger itself moved (its memo is forgotten).

use grasp_core::Point3;
use grasp_planner::{
    HandReach, HandReachParams, LocalPlanner, LocalPlannerParams, LocalRule, contour_of,
};

use crate::surfaces::{dexmart, fingers, on_equator, sphere_grid};

#[test]
fn memoised_evaluations_match_fresh_ones_after_another_finger_moves() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    let grid = sphere_grid(c, 0.025, 63);
    let start = on_equator(c, 0.025, &[0.0, 120.0, 240.0]);
    let mut planner =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    planner.optimise(&grid, LocalRule::ForceField).unwrap();
    let g = planner.grasp();
    let f = g.fingers.clone();
    let params = HandReachParams::default();
    let mut reach = HandReach::new(&hand, &f, g.palm_pose, g.q.clone(), params).unwrap();

    let mut ring0 = Vec::new();
    contour_of(&grid, g.targets[0], &mut ring0);
    let mut ring1 = Vec::new();
    contour_of(&grid, g.targets[1], &mut ring1);
    let eval = |r: &mut HandReach<'_>, k: usize, j: usize| {
        r.evaluate(k, &grid.points[j], &grid.normals[j]).unwrap()
    };
    let first: Vec<_> = ring0.iter().map(|&j| eval(&mut reach, 0, j)).collect();
    assert!(first.iter().any(|c| c.reachable), "{first:?}");
    // Repeated: the same candidates.
    for (&j, c) in ring0.iter().zip(&first) {
        assert_eq!(&eval(&mut reach, 0, j), c);
    }
    // A fresh HandReach at another's current configuration (nothing memoised).
    let fresh_at = |reach: &HandReach<'_>| {
        HandReach::new(
            &hand,
            &f,
            g.palm_pose,
            reach.configuration().to_vec(),
            params,
        )
        .unwrap()
    };
    // Finger 1 moves to a reachable neighbour; finger 0's candidates then equal those of a
    // fresh HandReach built at the new configuration.
    let moved = ring1
        .iter()
        .map(|&j| eval(&mut reach, 1, j))
        .find(|c| c.reachable)
        .expect("a reachable neighbour for finger 1");
    reach.commit(1, &moved).unwrap();
    let mut fresh = fresh_at(&reach);
    for &j in &ring0 {
        let (a, b) = (eval(&mut reach, 0, j), eval(&mut fresh, 0, j));
        assert_eq!(a.reachable, b.reachable);
        for (x, y) in [
            (a.joint_limit, b.joint_limit),
            (a.singularity, b.singularity),
            (a.collision, b.collision),
            (a.residual, b.residual),
        ] {
            assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "{a:?} vs {b:?}");
        }
    }
    // Finger 0 itself moves: its memo is forgotten, so its candidates are again those of a
    // fresh HandReach at the new joints (the IK starts from them), joints included.
    let own = ring0
        .iter()
        .map(|&j| eval(&mut reach, 0, j))
        .find(|c| c.reachable)
        .expect("a reachable neighbour for finger 0");
    reach.commit(0, &own).unwrap();
    let mut fresh = fresh_at(&reach);
    for &j in &ring0 {
        assert_eq!(eval(&mut reach, 0, j), eval(&mut fresh, 0, j));
    }
}
