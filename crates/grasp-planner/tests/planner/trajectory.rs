//! Trajectory generation (thesis Sec. 3.5): the spatial filter on lines and zig-zags, the
//! δ_f-lifted path and the perpendicular approach on a sphere, the quintic timing, and
//! joint trajectories on the DEXMART-like hand (IK tracking, limits, collisions, exports,
//! typed errors).

use grasp_core::{
    Isometry3, Point3, Pose, QuinticTimeLaw, Rotation3, Unit, Vector3, pose_from_xyz_rpy,
};
use grasp_planner::PlannerError;
use grasp_planner::trajectory::*;
use hand_model::{Hand, HandOptions, IkParams, IkWorkspace};
use proptest::prelude::*;

struct Scenario {
    hand: Hand,
    world_palm: Pose,
    q_start: Vec<f64>,
    requests: Vec<FingerTargets>,
    center: Point3,
    radius: f64,
}

/// A sphere in front of the hand (centre `radius + δ_f` from the mean fingertip along `u`,
/// palm frame) and, per finger, `n` targets on it sweeping `sweep` rad about the palm x axis
/// with a ±0.01 rad zig-zag, ending where the fingertip points at the centre; the hand's
/// palm at a generic world pose; the start configuration puts each tip on its first lifted
/// target. `spread` abducts index/ring/little away from their neighbours first.
fn scenario(
    fingers: &[&str],
    radius: f64,
    u: Vector3,
    n: usize,
    sweep: f64,
    spread: bool,
) -> Scenario {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let delta = TrajectoryParams::default().delta_f;
    let world_palm = pose_from_xyz_rpy([0.4, -0.1, 0.3], [0.3, -0.2, 1.0]);
    let mut mid = hand.mid_configuration();
    let spread_joints: &[(&str, f64)] = if spread {
        &[
            ("index_abd", -0.15),
            ("ring_abd", 0.1),
            ("little_abd", 0.25),
        ]
    } else {
        &[]
    };
    for &(j, v) in spread_joints {
        mid[hand.joint_names().iter().position(|n| *n == j).unwrap()] = v;
    }
    let idx: Vec<usize> = fingers
        .iter()
        .map(|f| hand.finger_index(f).unwrap())
        .collect();
    let tips: Vec<Point3> = idx
        .iter()
        .map(|&f| Point3::from(hand.fingertip_pose(f, &mid).unwrap().translation.vector))
        .collect();
    let mean = tips.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / tips.len() as f64;
    let c = Point3::from(mean + (radius + delta) * u.normalize());
    let mut q = mid.clone();
    let mut ws = IkWorkspace::new(&hand);
    let mut requests = vec![];
    for (k, &f) in idx.iter().enumerate() {
        let d_f = (tips[k] - c).normalize();
        let targets: Vec<SurfaceTarget> = (0..n)
            .map(|i| {
                let s = 1.0 - i as f64 / (n - 1) as f64;
                let zig = if i + 1 < n && i % 2 == 1 { 0.01 } else { 0.0 };
                let r = Rotation3::from_axis_angle(&Vector3::x_axis(), sweep * s)
                    * Rotation3::from_axis_angle(
                        &Unit::new_normalize(d_f.cross(&Vector3::x())),
                        zig,
                    );
                let d = r * d_f;
                SurfaceTarget::new(world_palm * (c + radius * d), world_palm * d)
            })
            .collect();
        let first = world_palm.inverse() * (targets[0].position + delta * targets[0].normal);
        let info = hand
            .solve_fingertip_position(f, &first, &mut q, &IkParams::default(), &mut ws)
            .unwrap();
        assert!(info.converged, "{} start {:?}", fingers[k], info);
        requests.push(FingerTargets { finger: f, targets });
    }
    Scenario {
        hand,
        world_palm,
        q_start: q,
        requests,
        center: world_palm * c,
        radius,
    }
}

/// The two-finger reference case: index and ring on a 10 cm sphere in front of the hand.
fn hand_case() -> Scenario {
    scenario(&["index", "ring"], 0.1, Vector3::y(), 30, 0.2, true)
}

#[test]
fn filter_keeps_lines_straight_and_damps_zigzags() {
    let f = SpatialFilter::default();
    let (mut p, mut n) = (vec![], vec![]);
    // A straight line with uneven spacing stays on the line; its ends do not move.
    let dir = Vector3::new(1.0, 2.0, -0.5).normalize();
    let a = Point3::new(0.1, 0.2, 0.3);
    let line: Vec<Point3> = (0..20)
        .map(|i| a + dir * (0.003 * i as f64 + 0.001 * (i % 3) as f64))
        .collect();
    let normals = vec![Vector3::new(2.0, -1.0, 0.0); 20];
    f.apply(&line, &normals, &mut p, &mut n).unwrap();
    for q in &p {
        let off = (q - a) - dir * (q - a).dot(&dir);
        assert!(off.norm() < 1e-15, "{off}");
    }
    assert_eq!((p[0], p[19]), (line[0], line[19]));
    assert!((n[7] - Vector3::new(2.0, -1.0, 0.0).normalize()).norm() < 1e-15);
    // Zig-zags across a plane (normal +z): gain cos^4(ω/2) in the interior.
    let zig = |period: f64| -> Vec<Point3> {
        (0..40)
            .map(|i| {
                let y = 0.001 * (std::f64::consts::TAU * i as f64 / period).sin()
                    + if period == 2.0 {
                        0.001 * if i % 2 == 0 { 1.0 } else { -1.0 }
                    } else {
                        0.0
                    };
                Point3::new(0.005 * i as f64, y, 0.0)
            })
            .collect()
    };
    let up = vec![Vector3::z(); 40];
    // Period 2 (±1 mm): removed entirely.
    f.apply(&zig(2.0), &up, &mut p, &mut n).unwrap();
    let interior = |p: &[Point3]| p[2..38].iter().map(|q| q.y.abs()).fold(0.0, f64::max);
    assert!(interior(&p) < 1e-15, "{}", interior(&p));
    // Period 4 (amplitude 1 mm): scaled by cos^4(π/4) = 1/4.
    f.apply(&zig(4.0), &up, &mut p, &mut n).unwrap();
    assert!((interior(&p) - 0.25e-3).abs() < 1e-15, "{}", interior(&p));
    // Period 20: gain cos^4(π/20) = 0.9755 — a smooth path passes almost untouched.
    f.apply(&zig(20.0), &up, &mut p, &mut n).unwrap();
    let gain = (std::f64::consts::PI / 20.0).cos().powi(4);
    assert!(
        (interior(&p) - 1e-3 * gain).abs() < 1e-6,
        "{} vs {}",
        interior(&p),
        1e-3 * gain
    );
    assert!(p.iter().all(|q| q.z == 0.0));
    // Bad input.
    assert!(f.apply(&line[..3], &normals[..2], &mut p, &mut n).is_err());
    assert!(
        f.apply(&line[..2], &[Vector3::zeros(); 2], &mut p, &mut n)
            .is_err()
    );
}

/// Targets on a 5 cm sphere: a zig-zagging great-circle walk ending at `end`.
fn sphere_targets(c: Point3, r: f64, n: usize) -> Vec<SurfaceTarget> {
    (0..n)
        .map(|i| {
            let a = 0.9 * (1.0 - i as f64 / (n - 1) as f64);
            let b: f64 = if i + 1 < n && i % 2 == 1 { 0.03 } else { 0.0 };
            let d = Vector3::new(a.cos() * b.cos(), a.sin() * b.cos(), b.sin());
            SurfaceTarget::new(c + r * d, d)
        })
        .collect()
}

#[test]
fn offset_path_stays_delta_f_off_a_sphere_then_approaches_along_the_normal() {
    let (c, r) = (Point3::new(0.3, -0.1, 0.2), 0.05);
    let params = TrajectoryParams::default();
    let delta = params.delta_f;
    let targets = sphere_targets(c, r, 30);
    let start = targets[0].position + delta * targets[0].normal;
    let path = FingertipPath::new(start, &targets, &params).unwrap();
    // Filtered points stay on the sphere (curvature compensation), via points δ_f off it.
    for p in path.filtered_points() {
        assert!(((p - c).norm() - r).abs() < 1e-14);
    }
    assert!(path.via_points().len() >= 4);
    for v in path.via_points() {
        assert!(((v - c).norm() - (r + delta)).abs() < 1e-14);
    }
    let timing = PhaseTiming {
        transfer: QuinticTimeLaw::new(1.0).unwrap(),
        approach: QuinticTimeLaw::new(0.5).unwrap(),
    };
    // Along the whole transfer the tip is δ_f off the sphere (to the spline's accuracy).
    let mut worst: f64 = 0.0;
    for k in 0..=1000 {
        let (p, _) = path.sample(k as f64 / 1000.0, &timing);
        worst = worst.max(((p - c).norm() - (r + delta)).abs());
    }
    // Measured 7.5e-6 m for 1 cm via spacing on a 7 cm offset sphere (O(h⁴/R³) in between).
    assert!(worst < 2e-5, "{worst}");
    // The approach: on the final normal's line, moving along −n, ending on the surface at rest.
    let n_c = path.final_normal();
    assert!((n_c - targets[29].normal).norm() < 1e-15);
    for k in 0..=50 {
        let t = 1.0 + 0.5 * k as f64 / 50.0;
        let (p, v) = path.sample(t, &timing);
        let off = p - path.contact();
        assert!(off.cross(&n_c).norm() < 1e-15, "off the normal line at {t}");
        assert!(off.dot(&n_c) >= -1e-15 && off.dot(&n_c) <= delta + 1e-15);
        if k > 0 && k < 50 {
            assert!(
                (v.normalize() + n_c).norm() < 1e-12,
                "approach direction at {t}"
            );
        }
    }
    let (end, v_end) = path.sample(1.5, &timing);
    assert!(((end - c).norm() - r).abs() < 1e-15 && v_end.norm() == 0.0);
    assert_eq!(end, targets[29].position);
}

#[test]
fn time_law_rests_at_both_ends_is_continuous_and_matches_its_derivative() {
    let (c, r) = (Point3::new(0.0, 0.0, 0.0), 0.05);
    let params = TrajectoryParams::default();
    let targets = sphere_targets(c, r, 30);
    let start = targets[0].position + 0.03 * targets[0].normal;
    let path = FingertipPath::new(start, &targets, &params).unwrap();
    let timing = PhaseTiming {
        transfer: QuinticTimeLaw::new(0.8).unwrap(),
        approach: QuinticTimeLaw::new(0.4).unwrap(),
    };
    assert!((timing.duration() - 1.2).abs() < 1e-15);
    for t in [0.0, 0.8, 1.2, 2.0] {
        assert!(path.sample(t, &timing).1.norm() < 1e-12, "velocity at {t}");
    }
    assert!((path.sample(0.0, &timing).0 - start).norm() < 1e-15);
    // Velocity = central finite difference of the position, everywhere (including across the
    // phase boundary); no jumps in position.
    let h = 1e-6;
    for k in 1..240 {
        let t = 0.005 * k as f64;
        let fd = (path.sample(t + h, &timing).0 - path.sample(t - h, &timing).0) / (2.0 * h);
        let v = path.sample(t, &timing).1;
        assert!(
            (fd - v).norm() < 1e-6 * (1.0 + v.norm()),
            "t = {t}: {fd} vs {v}"
        );
        let jump = (path.sample(t + 1e-9, &timing).0 - path.sample(t - 1e-9, &timing).0).norm();
        assert!(jump < 1e-9);
    }
}

#[test]
fn joint_trajectory_on_the_dexmart_like_hand() {
    let s = hand_case();
    let params = TrajectoryParams::default();
    let traj = plan_trajectory(&s.hand, &s.world_palm, &s.q_start, &s.requests, &params).unwrap();
    let info = traj.info;
    // Synchronised timing on whole sample periods; duration = transfer + approach.
    let duration = info.transfer_duration + info.approach_duration;
    assert_eq!(info.samples, traj.times.len());
    assert!((traj.times.last().unwrap() - duration).abs() < 1e-12);
    assert!((info.approach_duration - 0.5).abs() < 1e-12);
    assert!(info.max_tip_speed <= params.max_tip_speed * (1.0 + 1e-9));
    // IK tracks the planned fingertips.
    assert!(
        info.max_tracking_error <= 1e-4,
        "{}",
        info.max_tracking_error
    );
    let mut ws = hand_model::FingertipKinematics::new(&s.hand);
    for (k, q) in traj.positions.iter().enumerate() {
        s.hand.check_limits(q).unwrap();
        s.hand.fingertip_kinematics(q, &mut ws).unwrap();
        for ft in &traj.fingertips {
            let tip = s.world_palm * ws.tip_position(ft.finger);
            assert!((tip - ft.positions[k]).norm() <= 1e-4);
        }
    }
    assert!(info.min_limit_distance >= 0.0 && info.min_limit_distance <= 1.0);
    // Collisions were checked and cleared.
    assert!(info.min_finger_finger_distance.unwrap() > 0.0);
    assert!(info.min_finger_palm_distance.unwrap() > 0.0);
    // Start and end: q_start, then every tip on its contact, on the sphere, at rest.
    assert_eq!(traj.positions[0], s.q_start);
    assert!(
        traj.velocities[0]
            .iter()
            .chain(traj.velocities.last().unwrap())
            .all(|v| *v == 0.0)
    );
    for ft in &traj.fingertips {
        let end = *ft.positions.last().unwrap();
        assert!(((end - s.center).norm() - s.radius).abs() < 1e-12);
        assert_eq!(
            end,
            s.requests
                .iter()
                .find(|r| r.finger == ft.finger)
                .unwrap()
                .targets
                .last()
                .unwrap()
                .position
        );
        assert_eq!(ft.velocities.last().unwrap().norm(), 0.0);
    }
    // Joint velocities are the central differences of the positions.
    let dt = params.sample_period;
    let k = info.samples / 3;
    for j in 0..s.hand.dof() {
        let fd = (traj.positions[k + 1][j] - traj.positions[k - 1][j]) / (2.0 * dt);
        assert!((traj.velocities[k][j] - fd).abs() < 1e-12);
    }
    // Fingers not moving stay put.
    let mid_joints: Vec<usize> = s
        .hand
        .joint_names()
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with("middle"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(mid_joints.len(), 4);
    for q in &traj.positions {
        for &j in &mid_joints {
            assert_eq!(q[j], s.q_start[j]);
        }
    }
}

#[test]
fn json_and_csv_exports() {
    let s = hand_case();
    let traj = plan_trajectory(
        &s.hand,
        &s.world_palm,
        &s.q_start,
        &s.requests,
        &TrajectoryParams::default(),
    )
    .unwrap();
    let mut buf = Vec::new();
    traj.write_json(&mut buf).unwrap();
    // Round trip (serde_json's default float parser may be off by one ulp).
    let msg: JointTrajectoryMsg = serde_json::from_slice(&buf).unwrap();
    let orig = traj.to_joint_trajectory_msg();
    assert_eq!(
        (&msg.header, &msg.joint_names),
        (&orig.header, &orig.joint_names)
    );
    assert_eq!(msg.points.len(), traj.times.len());
    for (a, b) in msg.points.iter().zip(&orig.points) {
        assert_eq!(a.time_from_start, b.time_from_start);
        assert!(a.effort.is_empty());
        assert_eq!(a.accelerations.len(), 20);
        for (x, y) in a
            .positions
            .iter()
            .chain(&a.velocities)
            .chain(&a.accelerations)
            .zip(
                b.positions
                    .iter()
                    .chain(&b.velocities)
                    .chain(&b.accelerations),
            )
        {
            assert!((x - y).abs() <= 1e-15 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
    // The exported numbers are the trajectory's to 10 significant digits, and the
    // accelerations its second differences: zero at both ends, (q₊ − 2q + q₋)/dt² inside.
    let dt = traj.times[1] - traj.times[0];
    for (k, p) in orig.points.iter().enumerate() {
        for j in 0..20 {
            let q = traj.positions[k][j];
            assert!(
                (p.positions[j] - q).abs() <= 1e-9 * q.abs().max(1e-300),
                "{q}"
            );
            let a = if k == 0 || k + 1 == traj.times.len() {
                0.0
            } else {
                (traj.positions[k + 1][j] - 2.0 * q + traj.positions[k - 1][j]) / (dt * dt)
            };
            assert!(
                (p.accelerations[j] - a).abs() <= 1e-9 * a.abs() + 1e-12,
                "{a}"
            );
        }
    }
    assert!(orig.points[0].accelerations.iter().all(|a| *a == 0.0));
    // ROS 2 field names.
    let v: serde_json::Value = serde_json::from_slice(&buf).unwrap();
    assert_eq!(v["joint_names"].as_array().unwrap().len(), 20);
    assert_eq!(v["joint_names"][4], "index_abd");
    assert_eq!(v["header"]["frame_id"], "palm");
    let last = &v["points"][traj.times.len() - 1];
    assert_eq!(last["positions"].as_array().unwrap().len(), 20);
    assert_eq!(last["velocities"].as_array().unwrap().len(), 20);
    let t = last["time_from_start"]["sec"].as_f64().unwrap()
        + 1e-9 * last["time_from_start"]["nanosec"].as_f64().unwrap();
    assert!((t - traj.times.last().unwrap()).abs() < 1e-9);
    assert_eq!(v["points"][1]["time_from_start"]["nanosec"], 10_000_000);
    // CSV.
    let mut csv = Vec::new();
    traj.write_joint_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("# joint positions (rad"),
        "{}",
        lines[0]
    );
    assert_eq!(lines[1], format!("t,{}", traj.joint_names.join(",")));
    assert_eq!(lines.len(), traj.times.len() + 2);
    let row: Vec<f64> = lines[6].split(',').map(|x| x.parse().unwrap()).collect();
    assert!((row[0] - traj.times[4]).abs() < 1e-12);
    for (x, q) in row[1..].iter().zip(&traj.positions[4]) {
        assert!((x - q).abs() <= 1e-9 * q.abs(), "{x} vs {q}");
    }
    // Fixed significant digits: no 17-digit decimals, no negative zero.
    assert!(
        lines[2..]
            .iter()
            .flat_map(|l| l.split(','))
            .all(|x| x.len() <= 17 && x != "-0"),
        "{}",
        lines[6]
    );
    let mut csv = Vec::new();
    traj.write_fingertip_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .contains("in world (the table frame, z up)")
    );
    assert_eq!(
        lines.next().unwrap(),
        "t,index_x,index_y,index_z,index_vx,index_vy,index_vz,ring_x,ring_y,ring_z,ring_vx,ring_vy,ring_vz"
    );
    assert_eq!(text.lines().count(), traj.times.len() + 2);
}

#[test]
fn typed_errors() {
    let s = hand_case();
    let p = TrajectoryParams::default();
    let plan = |req: &[FingerTargets], params: &TrajectoryParams| {
        plan_trajectory(&s.hand, &s.world_palm, &s.q_start, req, params)
    };
    // An unreachable final contact (30 cm further along its normal... inward, through the object).
    let mut far = s.requests.clone();
    let last = far[1].targets.last_mut().unwrap();
    last.position -= 0.3 * last.normal;
    match plan(&far, &p) {
        Err(PlannerError::IkFailed {
            finger,
            time,
            residual,
            ..
        }) => {
            assert_eq!(finger, "ring");
            assert!(time > 0.0 && residual > 1e-5, "{time} {residual}");
        }
        other => panic!("{other:?}"),
    }
    // A clearance no hand can keep: the palm is too close at t = 0.
    let strict = TrajectoryParams {
        min_clearance: 0.5,
        ..p
    };
    match plan(&s.requests, &strict) {
        Err(PlannerError::Collision { finger, time, .. }) => {
            assert_eq!((finger.as_str(), time), ("index", 0.0));
        }
        other => panic!("{other:?}"),
    }
    let mut empty = s.requests.clone();
    empty[0].targets.clear();
    assert!(
        matches!(plan(&empty, &p), Err(PlannerError::EmptyTargets { finger }) if finger == "index")
    );
    let dup = vec![s.requests[0].clone(), s.requests[0].clone()];
    assert!(matches!(
        plan(&dup, &p),
        Err(PlannerError::DuplicateFinger { .. })
    ));
    let mut bad = s.requests.clone();
    bad[1].targets[3].normal = Vector3::zeros();
    assert!(matches!(
        plan(&bad, &p),
        Err(PlannerError::InvalidTarget { index: 3, .. })
    ));
    bad[1].targets[3].normal = Vector3::new(f64::NAN, 0.0, 1.0);
    assert!(matches!(
        plan(&bad, &p),
        Err(PlannerError::InvalidTarget { index: 3, .. })
    ));
    let oob = vec![FingerTargets {
        finger: 9,
        targets: s.requests[0].targets.clone(),
    }];
    assert!(matches!(plan(&oob, &p), Err(PlannerError::Hand(_))));
    assert!(matches!(
        plan(
            &s.requests,
            &TrajectoryParams {
                sample_period: 0.0,
                ..p
            }
        ),
        Err(PlannerError::InvalidParameter {
            name: "sample_period",
            ..
        })
    ));
    assert!(matches!(
        plan(
            &s.requests,
            &TrajectoryParams {
                delta_f: f64::NAN,
                ..p
            }
        ),
        Err(PlannerError::InvalidParameter {
            name: "delta_f",
            ..
        })
    ));
    let mut q_bad = s.q_start.clone();
    q_bad[5] = 10.0;
    assert!(plan_trajectory(&s.hand, &s.world_palm, &q_bad, &s.requests, &p).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// The Cartesian path is equivariant under a rigid motion of the whole scene.
    #[test]
    fn path_is_frame_invariant(
        xyz in prop::array::uniform3(-1.0f64..1.0),
        rpy in prop::array::uniform3(-3.0f64..3.0),
        n in 2usize..40,
    ) {
        let t: Isometry3 = pose_from_xyz_rpy(xyz, rpy);
        let (c, r) = (Point3::new(0.1, 0.0, 0.0), 0.05);
        let targets = sphere_targets(c, r, n);
        let moved: Vec<SurfaceTarget> = targets.iter().map(|s| SurfaceTarget::new(t * s.position, t * s.normal)).collect();
        let start = Point3::new(0.2, 0.05, 0.01);
        let params = TrajectoryParams::default();
        let a = FingertipPath::new(start, &targets, &params).unwrap();
        let b = FingertipPath::new(t * start, &moved, &params).unwrap();
        let timing = PhaseTiming { transfer: QuinticTimeLaw::new(1.0).unwrap(), approach: QuinticTimeLaw::new(0.5).unwrap() };
        for k in 0..=30 {
            let time = 0.05 * k as f64;
            let (pa, va) = a.sample(time, &timing);
            let (pb, vb) = b.sample(time, &timing);
            prop_assert!((t * pa - pb).norm() < 1e-12);
            prop_assert!((t * va - vb).norm() < 1e-10);
        }
    }
}
