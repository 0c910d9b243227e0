//! The table and the hand's links: idle fingers held above the ground plane
//! (`hold_idle_fingers`), and the planner's ground plane excluding targets where a link of
//! the finger, not only its tip, dips below it.

use grasp_core::{Isometry3, Point3, SurfaceGrid, Unit, UnitQuaternion, Vector3};
use grasp_planner::{HandReach, HandReachParams, IdleFingerParams, hold_idle_fingers};
use hand_model::Hand;
use hand_model::parry_bridge::parry;

use crate::surfaces::{dexmart, fingers, sphere_grid};

/// The lowest world z of finger `f`'s link bounds at `q`, the palm at `palm`.
fn lowest(hand: &Hand, f: usize, palm: &Isometry3, q: &[f64]) -> f64 {
    let up = palm.inverse().rotation * Vector3::z();
    hand.finger_lowest_height(&hand.link_poses(q).unwrap(), f, &up)
        .unwrap()
        + palm.translation.vector.z
}

/// A palm pose that points the open ring finger straight down (−z of `world`).
fn fingers_down(hand: &Hand, q: &[f64]) -> Isometry3 {
    let ring = hand.finger_index("ring").unwrap();
    let tip = hand.fingertip_pose(ring, q).unwrap().translation.vector;
    let rotation = UnitQuaternion::rotation_between(&tip, &-Vector3::z()).unwrap();
    Isometry3::from_parts(Vector3::new(0.0, 0.0, 0.3).into(), rotation)
}

/// An object far from the hand (nothing to touch).
fn far_object() -> SurfaceGrid {
    sphere_grid(Point3::new(2.0, 2.0, 2.0), 0.03, 15)
}

#[test]
fn open_idle_fingers_through_the_table_bend_above_it_and_the_used_ones_stay() {
    let hand = dexmart();
    let used = fingers(&hand, &["thumb", "index", "middle"]);
    let idle = fingers(&hand, &["ring", "little"]);
    let q = hand.grasp_start_configuration(&used);
    let palm = fingers_down(&hand, &q);
    let open = lowest(&hand, idle[0], &palm, &q);
    // Curled to the upper limits the finger ends higher: the table between the two.
    let mut curled = q.clone();
    for &j in &hand.fingers()[idle[0]].joints {
        let d = hand.joints()[j].dof.unwrap();
        curled[d] = hand.dof_joint(d).limits.upper;
    }
    let high = lowest(&hand, idle[0], &palm, &curled);
    assert!(high > open + 0.03, "open {open}, curled {high}");
    let table = open + 0.5 * (high - open);
    let params = IdleFingerParams {
        ground_height: Some(table),
        ..IdleFingerParams::default()
    };
    let held = hold_idle_fingers(&hand, &used, &palm, &q, &far_object(), &params).unwrap();
    let mut bent = held.bent.clone();
    bent.sort_unstable();
    let mut want = idle.clone();
    want.sort_unstable();
    assert_eq!(bent, want);
    for &f in &idle {
        let z = lowest(&hand, f, &palm, &held.q);
        assert!(
            z >= table + params.ground_clearance - 1e-12,
            "{f}: {z} vs {table}"
        );
    }
    assert!(held.lowest_clearance >= params.ground_clearance - 1e-12);
    // The used fingers' joints are untouched.
    for &f in &used {
        for &j in &hand.fingers()[f].joints {
            let d = hand.joints()[j].dof.unwrap();
            assert_eq!(held.q[d], q[d]);
        }
    }
    // The least bend that clears the table: a quarter of the way to the limits is not enough
    // here (the table is half-way), so the chosen posture is beyond it.
    hand.check_limits(&held.q).unwrap();
    // No table, or a table below the open fingers: nothing moves.
    for ground in [None, Some(open - 0.01)] {
        let p = IdleFingerParams {
            ground_height: ground,
            ..IdleFingerParams::default()
        };
        let same = hold_idle_fingers(&hand, &used, &palm, &q, &far_object(), &p).unwrap();
        assert_eq!(same.q, q);
        assert!(same.bent.is_empty());
    }
}

#[test]
fn a_bend_into_the_object_is_refused() {
    let hand = dexmart();
    let used = fingers(&hand, &["thumb", "index", "middle"]);
    let ring = hand.finger_index("ring").unwrap();
    let q = hand.grasp_start_configuration(&used);
    let palm = fingers_down(&hand, &q);
    let open = lowest(&hand, ring, &palm, &q);
    let params = IdleFingerParams {
        ground_height: Some(open + 0.02),
        ..IdleFingerParams::default()
    };
    let free = hold_idle_fingers(&hand, &used, &palm, &q, &far_object(), &params).unwrap();
    assert!(free.bent.contains(&ring));
    // An object where that posture's ring fingertip is.
    let tip = palm
        * Point3::from(
            hand.fingertip_pose(ring, &free.q)
                .unwrap()
                .translation
                .vector,
        );
    let radius = 0.012;
    let object = sphere_grid(tip, radius, 31);
    let held = hold_idle_fingers(&hand, &used, &palm, &q, &object, &params).unwrap();
    assert_ne!(held.q, free.q);
    // Whatever was chosen keeps the ring finger off the ball (parry's exact distance).
    let ball = parry::shape::Ball::new(radius);
    let poses: Vec<_> = hand
        .link_poses(&held.q)
        .unwrap()
        .iter()
        .map(|p| palm * p)
        .collect();
    let d = hand
        .finger_shape_distance(
            &poses,
            ring,
            &ball,
            &Isometry3::translation(tip.x, tip.y, tip.z),
        )
        .unwrap()
        .unwrap();
    assert!(d >= params.object_clearance - 1e-9, "distance {d}");
}

#[test]
fn invalid_clearances_are_typed_errors() {
    let hand = dexmart();
    let used = fingers(&hand, &["thumb", "index", "middle"]);
    let q = hand.grasp_start_configuration(&used);
    for params in [
        IdleFingerParams {
            ground_clearance: f64::NAN,
            ..IdleFingerParams::default()
        },
        IdleFingerParams {
            object_clearance: -1.0,
            ..IdleFingerParams::default()
        },
        IdleFingerParams {
            ground_height: Some(f64::INFINITY),
            ..IdleFingerParams::default()
        },
    ] {
        let e = hold_idle_fingers(
            &hand,
            &used,
            &Isometry3::identity(),
            &q,
            &far_object(),
            &params,
        )
        .unwrap_err();
        assert!(
            matches!(e, grasp_planner::PlannerError::InvalidParameter { .. }),
            "{e}"
        );
    }
}

#[test]
fn a_target_whose_finger_links_dip_below_the_ground_is_a_collision() {
    let hand = dexmart();
    let index = hand.finger_index("index").unwrap();
    let mut q = hand.grasp_start_configuration(&[index]);
    let jn = hand.joint_names();
    for (j, v) in [("index_mcp", 0.4), ("index_pip", 0.4), ("index_dip", 0.2)] {
        q[jn.iter().position(|n| *n == j).unwrap()] = v;
    }
    let r = grasp_planner::tip_radius(&hand, index);
    let params = HandReachParams {
        delta_f: r + 1e-4,
        ..HandReachParams::default()
    };
    let tip_palm = Point3::from(hand.fingertip_pose(index, &q).unwrap().translation.vector);
    // The palm turned so that a link of the finger is lower than its tip's skin.
    let palm = [
        Isometry3::identity(),
        Isometry3::rotation(Vector3::x() * std::f64::consts::PI),
    ]
    .into_iter()
    .find(|palm| lowest(&hand, index, palm, &q) < (palm * tip_palm).z - r - 0.005)
    .expect("a palm pose with a link below the tip");
    let link_low = lowest(&hand, index, &palm, &q);
    // The floating point is the tip (δ_f just over the tip radius, the normal down).
    let n = Unit::new_normalize(-Vector3::z());
    let tip = palm * tip_palm;
    let target = tip - n.into_inner() * params.delta_f;
    let evaluate = |ground: Option<f64>| {
        let p = HandReachParams {
            ground_height: ground,
            ..params
        };
        let mut reach = HandReach::new(&hand, &[index], palm, q.clone(), p).unwrap();
        reach.evaluate(0, &target, &n).unwrap()
    };
    let free = evaluate(None);
    assert!(free.reachable && free.collision.is_finite(), "{free:?}");
    // The ground between the lowest link and the tip's skin: the tip clears it, a link
    // does not.
    let ground = link_low + 0.002;
    assert!(tip.z - r - ground > 0.002);
    let low = evaluate(Some(ground));
    assert!(low.reachable && low.collision.is_infinite(), "{low:?}");
    // Just under the lowest link: clear again.
    let under = evaluate(Some(link_low - 0.002));
    assert!(under.collision.is_finite(), "{under:?}");
}
