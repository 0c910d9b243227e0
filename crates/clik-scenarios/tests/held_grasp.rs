//! A held grasp (the hand-object CLIK started from a given configuration, object pose and
//! per-contact charts) against the closed-form scenario it must reproduce, and its errors.

use clik_scenarios::ScenarioError;
use clik_scenarios::hand_object::{
    HandScenario, HandScenarioParams, ObjectMotion, ObjectPoseSample, summarize_hand,
};
use clik_scenarios::held_grasp::{HeldContact, HeldGrasp, HeldGraspParams};
use contact_kinematics::{SphereChart, SurfaceChart};
use grasp_core::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};

fn hand() -> Hand {
    Hand::from_urdf_str(DEXMART_LIKE_URDF, &HandOptions::default()).unwrap()
}

fn sphere_charts(n: usize, radius: f64) -> Vec<Box<dyn SurfaceChart>> {
    (0..n)
        .map(|_| {
            Box::new(SphereChart::new(Point3::origin(), radius).unwrap()) as Box<dyn SurfaceChart>
        })
        .collect()
}

/// A short version of the sphere scenario (one translation, one rotation).
fn short_sphere() -> HandScenarioParams {
    let mut p = HandScenarioParams::sphere(3);
    p.segment_duration = 0.4;
    p.pause = 0.05;
    p.rotations.truncate(1);
    p
}

fn held_from(reference: &HandScenario, params: &HandScenarioParams) -> HeldGrasp {
    HeldGrasp {
        q: reference.hand_configuration().to_vec(),
        object_pose: reference.initial_object_pose(),
        contacts: params
            .fingers
            .iter()
            .zip(sphere_charts(params.fingers.len(), 0.025))
            .map(|(f, chart)| HeldContact {
                finger: f.clone(),
                chart,
                contact: None,
            })
            .collect(),
    }
}

/// Started from the closed-form scenario's own grasp with the same charts and motion, a
/// held grasp is the same model: the same state, and the same history to round-off.
#[test]
fn a_held_grasp_reproduces_the_closed_form_scenario() {
    let params = short_sphere();
    let reference = HandScenario::new(params.clone()).unwrap();
    let (held, seat) = HandScenario::holding(
        hand(),
        held_from(&reference, &params),
        &params.motion(),
        &HeldGraspParams {
            clik: params.clik.clone(),
            ..HeldGraspParams::default()
        },
    )
    .unwrap();
    assert!(seat.distances.iter().all(|&d| d < 1e-9), "{seat:?}");
    assert!(seat.joint_changes.iter().all(|&d| d < 1e-6), "{seat:?}");
    let dx = (held.initial_configuration() - reference.initial_configuration()).amax();
    assert!(dx < 1e-9, "initial states differ by {dx}");
    assert_eq!(held.steps(), reference.steps());
    let a = reference.run(true).unwrap();
    let b = held.run(true).unwrap();
    let worst = a
        .rows
        .iter()
        .zip(&b.rows)
        .flat_map(|(r, s)| r.x.iter().zip(&s.x).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-7, "joint paths differ by {worst} rad");
    let s = summarize_hand(&b, held.joint_columns().len() * 2);
    assert!(s.max_pose_error < 1e-4, "{s:?}");
    assert!(s.max_closure_residual < 1e-9, "{s:?}");
}

/// A grasp whose tips sit a few millimetres off the surface is seated onto it; one farther
/// than the seat tolerance is refused, naming the finger.
#[test]
fn seating_closes_small_gaps_and_refuses_large_ones() {
    let params = short_sphere();
    let reference = HandScenario::new(params.clone()).unwrap();
    // The object moved 2 mm along x: every tip is now up to 2 mm off the sphere.
    let mut grasp = held_from(&reference, &params);
    grasp.object_pose = Translation3::new(0.002, 0.0, 0.0) * grasp.object_pose;
    let (held, seat) =
        HandScenario::holding(hand(), grasp, &params.motion(), &HeldGraspParams::default())
            .unwrap();
    assert!(seat.distances.iter().any(|&d| d > 5e-4), "{seat:?}");
    assert!(held.closure_residual(held.initial_configuration()).unwrap() < 1e-9);

    let mut far = held_from(&reference, &params);
    far.object_pose = Translation3::new(0.0, 0.0, 0.05) * far.object_pose;
    match HandScenario::holding(hand(), far, &params.motion(), &HeldGraspParams::default()) {
        Err(ScenarioError::Finger { reason, .. }) => {
            assert!(reason.contains("from the surface"), "{reason}")
        }
        other => panic!("expected a finger error, got {:?}", other.map(|_| ())),
    }
}

/// A sampled path: interpolated between samples, held after the last; the desired twist is
/// the samples' finite difference; bad samples are typed errors.
#[test]
fn a_sampled_path_is_followed_and_checked() {
    let params = short_sphere();
    let reference = HandScenario::new(params.clone()).unwrap();
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2);
    let samples = vec![
        ObjectPoseSample {
            t: 0.0,
            displacement: [0.0; 3],
            rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
        },
        ObjectPoseSample {
            t: 0.5,
            displacement: [0.0, 0.0, 0.01],
            rotation_wxyz: [turn.w, turn.i, turn.j, turn.k],
        },
    ];
    let (held, _) = HandScenario::holding(
        hand(),
        held_from(&reference, &params),
        &ObjectMotion::Samples(samples.clone()),
        &HeldGraspParams::default(),
    )
    .unwrap();
    assert!((held.duration() - 0.5).abs() < 1e-12);
    let start: Isometry3 = held.initial_object_pose();
    let (mid, v) = held.desired(0.25);
    let dp = mid.translation.vector - start.translation.vector;
    assert!((dp - Vector3::new(0.0, 0.0, 0.005)).norm() < 1e-12);
    assert!(
        (v[2] - 0.02).abs() < 1e-12 && (v[5] - 0.4).abs() < 1e-9,
        "{v:?}"
    );
    let turned = mid.rotation * start.rotation.inverse();
    assert!((turned.angle() - 0.1).abs() < 1e-9);
    let (end, v_end) = held.desired(0.7);
    assert!((end.translation.vector.z - start.translation.vector.z - 0.01).abs() < 1e-12);
    assert_eq!(v_end.norm(), 0.0);
    let history = held.run(true).unwrap();
    let s = summarize_hand(&history, held.joint_columns().len() * 2);
    assert!(s.final_pose_error < 1e-3, "{s:?}");

    let bad = |samples: Vec<ObjectPoseSample>| {
        HandScenario::holding(
            hand(),
            held_from(&reference, &params),
            &ObjectMotion::Samples(samples),
            &HeldGraspParams::default(),
        )
        .err()
        .expect("must fail")
    };
    let mut late = samples.clone();
    late[0].t = 0.1;
    let mut backwards = samples.clone();
    backwards[1].t = 0.0;
    let mut moved = samples.clone();
    moved[0].displacement = [0.01, 0.0, 0.0];
    let mut not_unit = samples.clone();
    not_unit[1].rotation_wxyz = [2.0, 0.0, 0.0, 0.0];
    for e in [
        bad(samples[..1].to_vec()),
        bad(late),
        bad(backwards),
        bad(moved),
        bad(not_unit),
    ] {
        assert!(matches!(e, ScenarioError::InvalidParameter { .. }), "{e}");
    }
    let mut nan = samples;
    nan[1].displacement[0] = f64::NAN;
    assert!(matches!(bad(nan), ScenarioError::NonFinite { .. }));
}
