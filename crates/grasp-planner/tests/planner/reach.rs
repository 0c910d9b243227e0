//! `HandReach`: its memo of finger evaluations agrees with a fresh evaluation, after another
//! finger moved (only the finger–finger clearance depends on the others) and after the
//! finger itself moved (its memo stays for the palm: the same candidates, and a fresh
//! evaluation from the new joints agrees on reachability, on the barriers within 1e-4 and
//! on the joints within 0.01 rad).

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
    let after_other: Vec<_> = ring0.iter().map(|&j| eval(&mut reach, 0, j)).collect();
    for (&j, a) in ring0.iter().zip(&after_other) {
        let b = eval(&mut fresh, 0, j);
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
    // Finger 0 itself moves: its memo stays for this palm (the IK started where the finger
    // was at the first evaluation), so its candidates are unchanged, bit for bit...
    let own = ring0
        .iter()
        .map(|&j| eval(&mut reach, 0, j))
        .find(|c| c.reachable)
        .expect("a reachable neighbour for finger 0");
    reach.commit(0, &own).unwrap();
    for (&j, c) in ring0.iter().zip(&after_other) {
        assert_eq!(&eval(&mut reach, 0, j), c);
    }
    // ...and a fresh HandReach at the new joints (the IK starting from them) reaches the
    // same points, with barriers equal to 1e-4 and joints to 0.01 rad: a finger with more
    // joints than the tip position's 3 coordinates ends on another solution from another
    // start (measured: barriers within 4e-6, joints within 6.2 mrad).
    let mut fresh = fresh_at(&reach);
    for &j in &ring0 {
        let (a, b) = (eval(&mut reach, 0, j), eval(&mut fresh, 0, j));
        assert_eq!(a.reachable, b.reachable, "{a:?} vs {b:?}");
        for (x, y) in [
            (a.joint_limit, b.joint_limit),
            (a.singularity, b.singularity),
            (a.collision, b.collision),
        ] {
            assert!((x - y).abs() <= 1e-4 * (1.0 + x.abs()), "{a:?} vs {b:?}");
        }
        for (x, y) in a.finger_q.iter().zip(&b.finger_q) {
            assert!((x - y).abs() < 0.01, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn a_target_that_puts_a_link_on_an_idle_finger_is_a_collision() {
    use grasp_core::Isometry3;
    let hand = dexmart();
    let index = hand.finger_index("index").unwrap();
    let middle = hand.finger_index("middle").unwrap();
    // The index alone, the other fingers parked open (straight).
    let q = hand.grasp_start_configuration(&[index]);
    let jn = hand.joint_names();
    let at = |q: &[f64], name: &str| q[jn.iter().position(|n| *n == name).unwrap()];
    assert_eq!(at(&q, "middle_mcp"), 0.0);
    // A floating point the index reaches only abducted onto the straight middle finger.
    let (onto, target, n, params) = abducted_index_target(&hand, &q);
    let poses = hand.link_poses(&onto).unwrap();
    assert_eq!(
        hand.finger_finger_distance(&poses, index, middle).unwrap(),
        Some(0.0)
    );
    let mut reach =
        HandReach::new(&hand, &[index], Isometry3::identity(), q.clone(), params).unwrap();
    let c = reach.evaluate(0, &target, &n).unwrap();
    assert!(c.reachable, "{c:?}");
    assert!(c.collision.is_infinite(), "{c:?}");
    // With the middle finger curled out of the way the same target is clear.
    let mut curled = q.clone();
    for j in ["middle_mcp", "middle_pip", "middle_dip"] {
        let k = jn.iter().position(|n| *n == j).unwrap();
        curled[k] = hand.joints()[hand.joint_index(j).unwrap()].limits.upper;
    }
    let mut reach = HandReach::new(&hand, &[index], Isometry3::identity(), curled, params).unwrap();
    let c = reach.evaluate(0, &target, &n).unwrap();
    assert!(c.reachable && c.collision.is_finite(), "{c:?}");
}

#[test]
fn a_link_contact_follows_the_other_finger_when_it_moves_into_the_way_and_out_at_either_end() {
    use grasp_core::Isometry3;
    use grasp_planner::ReachCandidate;
    let hand = dexmart();
    let index = hand.finger_index("index").unwrap();
    let middle = hand.finger_index("middle").unwrap();
    // The index abducted onto where the straight middle finger would be.
    let q = hand.grasp_start_configuration(&[index, middle]);
    let (_, target, n, params) = abducted_index_target(&hand, &q);
    // The middle finger's joints (chain order), curled to their upper limits or straight.
    let middle_joints = &hand.fingers()[middle].joints;
    let curled_q: Vec<f64> = middle_joints
        .iter()
        .map(|&j| {
            let joint = &hand.joints()[j];
            if joint.name.ends_with("_abd") {
                0.0
            } else {
                joint.limits.upper
            }
        })
        .collect();
    let straight_q = vec![0.0; middle_joints.len()];
    let middle_at = |finger_q: &[f64]| ReachCandidate {
        reachable: true,
        residual: 0.0,
        joint_limit: 0.0,
        singularity: 0.0,
        collision: 0.0,
        finger_q: finger_q.to_vec(),
        touching_q: finger_q.to_vec(),
    };
    let mut start = q.clone();
    for (&j, v) in middle_joints.iter().zip(&curled_q) {
        start[hand.joints()[j].dof.unwrap()] = *v;
    }
    hand.apply_mimic(&mut start);
    let mut reach = HandReach::new(
        &hand,
        &[index, middle],
        Isometry3::identity(),
        start,
        params,
    )
    .unwrap();
    let clear = reach.evaluate(0, &target, &n).unwrap();
    assert!(clear.reachable && clear.collision.is_finite(), "{clear:?}");
    // The middle finger straightens into the index's way: the same (memoised) candidate is
    // now a link contact; curled again, it is clear again.
    reach.commit(1, &middle_at(&straight_q)).unwrap();
    let blocked = reach.evaluate(0, &target, &n).unwrap();
    assert!(
        blocked.reachable && blocked.collision.is_infinite(),
        "{blocked:?}"
    );
    reach.commit(1, &middle_at(&curled_q)).unwrap();
    assert_eq!(reach.evaluate(0, &target, &n).unwrap(), clear);
    // The touching end is checked against the other finger's touching end: the middle
    // finger floating curled but touching straight still blocks the index, and floating
    // straight but touching curled blocks it through the floating end.
    for (floating, touching) in [(&curled_q, &straight_q), (&straight_q, &curled_q)] {
        let mut middle = middle_at(floating);
        middle.touching_q.clone_from(touching);
        reach.commit(1, &middle).unwrap();
        let c = reach.evaluate(0, &target, &n).unwrap();
        assert!(c.reachable && c.collision.is_infinite(), "{c:?}");
    }
}

/// From configuration `q`: the index abducted by 0.2 rad and flexed by 0.1 rad per joint
/// (`onto`, where it meets the straight middle finger), and a target (point, outward normal)
/// whose floating and touching points are 0.1 mm apart (δ_f just above the tip radius), so
/// both ends of the final approach are that abducted tip.
fn abducted_index_target(
    hand: &hand_model::Hand,
    q: &[f64],
) -> (
    Vec<f64>,
    Point3,
    grasp_core::Unit<grasp_core::Vector3>,
    HandReachParams,
) {
    let index = hand.finger_index("index").unwrap();
    let jn = hand.joint_names();
    let mut onto = q.to_vec();
    onto[jn.iter().position(|n| *n == "index_abd").unwrap()] = 0.2;
    for j in ["index_mcp", "index_pip", "index_dip"] {
        onto[jn.iter().position(|n| *n == j).unwrap()] = 0.1;
    }
    let tip = Point3::from(
        hand.fingertip_pose(index, &onto)
            .unwrap()
            .translation
            .vector,
    );
    let params = HandReachParams {
        delta_f: grasp_planner::tip_radius(hand, index) + 1e-4,
        ..HandReachParams::default()
    };
    let n = grasp_core::Unit::new_normalize(grasp_core::Vector3::new(0.0, 0.0, -1.0));
    (onto, tip - n.into_inner() * params.delta_f, n, params)
}
