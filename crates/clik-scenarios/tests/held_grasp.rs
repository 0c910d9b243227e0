//! A held grasp (the hand-object CLIK started from a given configuration, object pose and
//! per-contact charts) against the closed-form scenario it must reproduce, and its errors.

use clik_scenarios::ScenarioError;
use clik_scenarios::hand_object::{
    HandClikParams, HandScenario, HandScenarioParams, ObjectMotion, ObjectPoseSample,
    summarize_hand,
};
use clik_scenarios::held_grasp::{HeldContact, HeldGrasp, HeldGraspParams};
use std::sync::Arc;

use clik_scenarios::sliding_contact::{ContactChart, PatchAtlas, Sliding, SlidingContact};
use contact_kinematics::{SphereChart, SurfaceChart};
use grasp_core::{Isometry3, Point3, SurfaceGrid, Translation3, Unit, UnitQuaternion, Vector3};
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
                chart: ContactChart::Global(chart),
                contact: None,
                sliding: None,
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

/// A sphere of radius `radius` about the origin sampled at `n` nearly even points (a
/// Fibonacci lattice: spacing `√(4π/n)·radius`), with its exact normals.
fn sphere_grid(radius: f64, n: usize) -> SurfaceGrid {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let (mut points, mut normals) = (Vec::new(), Vec::new());
    for k in 0..n {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
        let rho = (1.0 - z * z).sqrt();
        let a = golden * k as f64;
        let u = Vector3::new(rho * a.cos(), rho * a.sin(), z);
        points.push(Point3::from(u * radius));
        normals.push(Unit::new_normalize(u));
    }
    SurfaceGrid::new(points, normals, vec![Vec::new(); n]).unwrap()
}

/// The sphere scenario with its thumb sliding towards a point 40° away on the sphere: the
/// longer segments give the contact time to get there. The sphere's chart coordinates are
/// angles: the saturation 0.2 rad is 5 mm on it, the default on a patch (in metres).
fn sliding_thumb() -> (HandScenarioParams, Point3) {
    let mut p = short_sphere();
    p.segment_duration = 1.0;
    p.clik.sliding_saturation = 0.2;
    let hard = HandScenario::new(p.clone()).unwrap();
    let start = hard.object_poses(hard.initial_configuration()).unwrap()[0];
    // The thumb's contact at the grasp, turned 40° about the object's x axis.
    let tip = hand()
        .fingertip_pose(0, hard.hand_configuration())
        .unwrap()
        .translation
        .vector;
    let c0 = start.inverse_transform_point(&Point3::from(tip));
    let turn = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 40f64.to_radians());
    let target = turn * c0;
    p.sliding = vec![SlidingContact {
        finger: "thumb".into(),
        target: Some(target.coords.into()),
    }];
    (p, target)
}

/// A sliding contact (point contact without friction, every contact variable passive) is
/// driven by the lowest-priority task to its target while the object task is tracked as with
/// hard fingers: the thumb slides 17 mm over the closed-form sphere and ends within 0.2 mm of
/// its target (measured 0.08 mm); the object's pose error stays below 1e-4 and the chains
/// closed.
#[test]
fn a_sliding_contact_reaches_its_target_in_the_null_space() {
    let (p, target) = sliding_thumb();
    let sc = HandScenario::new(p).unwrap();
    assert_eq!(sc.n_variables(), 3 * 4 + 3 * 3 + 2);
    assert!(sc.variable_names().iter().any(|n| n == "xi_thumb_1"));
    assert_eq!(sc.task_names().last().unwrap(), "slide_thumb");
    let h = sc.run(true).unwrap();
    let first = Point3::from(h.rows[0].contact_points[0]);
    let last = Point3::from(h.rows.last().unwrap().contact_points[0]);
    let travel = (last - first).norm();
    let miss = (last - target).norm();
    eprintln!(
        "thumb slid {:.2} mm, ends {:.4} mm from its target",
        travel * 1e3,
        miss * 1e3
    );
    assert!(travel > 0.01, "the contact did not slide ({travel} m)");
    assert!(miss < 2e-4, "ends {miss} m from its target");
    // The other contacts stay at their material points.
    for k in 1..3 {
        let d = (Point3::from(h.rows.last().unwrap().contact_points[k])
            - Point3::from(h.rows[0].contact_points[k]))
        .norm();
        assert!(d < 1e-12, "finger {k} moved {d} m on the object");
    }
    let s = summarize_hand(&h, sc.joint_columns().len() * 2);
    assert!(s.max_pose_error < 1e-4, "{s:?}");
    assert!(s.max_closure_residual < 1e-9, "{s:?}");
    assert!(h.refits.is_empty(), "a global chart is never re-fitted");
}

/// The same sliding thumb on quadric patches of a sampled sphere (1,500 points, 2.3 mm apart;
/// each patch valid about 7 mm from its centre): the contact crosses onto new patches as it
/// slides, every re-fit is within 1e-5 m of the surface, and the run agrees with the one on
/// the closed-form sphere — the thumb ends within 0.1 mm of where it ends there (measured
/// 0.01 mm) and the joint paths differ by less than 5e-3 rad (measured 2.3e-3: the task's
/// error is in the sphere chart's angles there, in metres on a patch, so the two approach
/// the target along slightly different paths).
#[test]
fn a_sliding_contact_is_refitted_patch_by_patch_as_on_the_closed_form_surface() {
    let (p, _) = sliding_thumb();
    let reference = HandScenario::new(p.clone()).unwrap();
    let grid = Arc::new(sphere_grid(0.025, 1500));
    let atlas = PatchAtlas::new(grid);
    let start = reference
        .object_poses(reference.initial_configuration())
        .unwrap()[0];
    let held = HeldGrasp {
        q: reference.hand_configuration().to_vec(),
        object_pose: start,
        contacts: p
            .fingers
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let tip = hand()
                    .fingertip_pose(
                        hand().finger_index(f).unwrap(),
                        reference.hand_configuration(),
                    )
                    .unwrap();
                let c = start.inverse_transform_point(&Point3::from(tip.translation.vector));
                HeldContact {
                    finger: f.clone(),
                    chart: ContactChart::Patch {
                        patch: atlas.fit(&c).unwrap(),
                        atlas: atlas.clone(),
                    },
                    contact: Some(c),
                    sliding: (k == 0).then(|| Sliding {
                        target: p.sliding[0].target.map(Point3::from),
                    }),
                }
            })
            .collect(),
    };
    let (sc, _) = HandScenario::holding(
        hand(),
        held,
        &p.motion(),
        &HeldGraspParams {
            clik: HandClikParams {
                sliding_saturation: 0.005,
                ..p.clik.clone()
            },
            ..HeldGraspParams::default()
        },
    )
    .unwrap();
    let a = reference.run(true).unwrap();
    let b = sc.run(true).unwrap();
    eprintln!(
        "{} re-fits: {:?}",
        b.refits.len(),
        b.refits.iter().map(|r| r.jump_m).collect::<Vec<_>>()
    );
    assert!(b.refits.len() >= 2, "{} re-fits", b.refits.len());
    assert!(
        b.refits
            .iter()
            .all(|r| r.finger == "thumb" && r.jump_m < 1e-5)
    );
    let s = summarize_hand(&b, sc.joint_columns().len() * 2);
    assert!(s.max_pose_error < 1e-4, "{s:?}");
    assert!(s.max_closure_residual < 1e-9, "{s:?}");
    let end = |h: &clik_scenarios::hand_object::HandHistory| {
        Point3::from(h.rows.last().unwrap().contact_points[0])
    };
    let d = (end(&a) - end(&b)).norm();
    // On the sphere: the contact is the tip centre, on the sphere itself.
    let r = end(&b).coords.norm();
    let joints: Vec<usize> = sc.joint_columns().iter().map(|c| c.0).collect();
    let worst = a
        .rows
        .iter()
        .zip(&b.rows)
        .flat_map(|(r, s)| joints.iter().map(move |&j| (r.x[j] - s.x[j]).abs()))
        .fold(0.0, f64::max);
    eprintln!(
        "patches vs closed form: thumb ends {:.4} mm apart, {:.2e} m off the sphere, joints \
         within {worst:.2e} rad",
        d * 1e3,
        (r - 0.025).abs()
    );
    assert!(d < 1e-4, "the thumb ends {d} m from the closed-form run's");
    assert!(
        (r - 0.025).abs() < 1e-5,
        "the contact is {r} m from the centre"
    );
    assert!(worst < 5e-3, "joint paths differ by {worst} rad");
}

/// Every contact sliding through the whole default sphere motion (a translation and two 20°
/// turns): with 5 passive variables per finger the null space holds every active limit task
/// and the 2-D sliding tasks only while it has room — the run tracks the object and keeps the
/// chains closed (a sliding task is dropped, not stacked past the variables).
#[test]
fn three_sliding_contacts_follow_the_whole_motion() {
    let mut p = HandScenarioParams::sphere(3);
    p.clik.sliding_saturation = 0.2;
    p.sliding = p
        .fingers
        .iter()
        .map(|f| SlidingContact {
            finger: f.clone(),
            target: None,
        })
        .collect();
    let sc = HandScenario::new(p).unwrap();
    assert_eq!(sc.n_variables(), 3 * (4 + 5));
    let h = sc.run(true).unwrap();
    let s = summarize_hand(&h, sc.joint_columns().len() * 2);
    eprintln!("{s:?}");
    assert!(s.max_pose_error < 1e-4, "{s:?}");
    assert!(s.max_closure_residual < 1e-9, "{s:?}");
}

/// A sliding contact's atlas and target are checked.
#[test]
fn sliding_contacts_are_checked() {
    let atlas = PatchAtlas {
        refit_fraction: 1.5,
        ..PatchAtlas::new(Arc::new(sphere_grid(0.025, 200)))
    };
    assert!(matches!(
        atlas.validate(),
        Err(ScenarioError::InvalidParameter {
            name: "refit_fraction",
            ..
        })
    ));
    let mut p = short_sphere();
    p.sliding = vec![SlidingContact {
        finger: "ring".into(),
        target: None,
    }];
    assert!(matches!(
        HandScenario::new(p.clone()),
        Err(ScenarioError::Finger { .. })
    ));
    p.sliding = vec![SlidingContact {
        finger: "thumb".into(),
        target: Some([f64::NAN, 0.0, 0.0]),
    }];
    assert!(matches!(
        HandScenario::new(p),
        Err(ScenarioError::NonFinite { .. })
    ));
}
