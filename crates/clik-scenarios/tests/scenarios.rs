//! Integration tests of the manipulation scenarios: the Sec. 4.5 case-study claims (pose
//! error, joint limit, tip distance, sliding contacts with and without the secondary tasks),
//! clik's task Jacobians at the case study's indices against finite differences, the planar
//! contact kinematics against `contact-kinematics`, and scenario 2 (the hand and an object).

use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

use approx::assert_relative_eq;
use clik::{
    BoundSide, ContactSeparationTask, JointLimitTask, ManipulabilityTask, SecondaryTask,
    SlidingContactTask, TaskOutput, Threshold,
};
use clik_scenarios::planar_bimanual::{
    N_VARIABLES, PlanarBimanual, PlanarBimanualParams, Q3, ScenarioRun, XI1, XI3, dof_counts,
    run_planar_bimanual,
};
use nalgebra::{DMatrix, DVector};

fn scenario_run() -> &'static ScenarioRun {
    static RUN: OnceLock<ScenarioRun> = OnceLock::new();
    RUN.get_or_init(|| {
        run_planar_bimanual(&PlanarBimanualParams::default()).expect("scenario runs")
    })
}

fn fd_check(task: &dyn SecondaryTask, x: &DVector<f64>, tol: f64) {
    let m = task.dim();
    let n = x.len();
    let mut out = TaskOutput::zeros(m, n);
    task.evaluate(x, &mut out).unwrap();
    let h = 1e-6;
    for c in 0..n {
        let mut xp = x.clone();
        xp[c] += h;
        let mut op = TaskOutput::zeros(m, n);
        task.evaluate(&xp, &mut op).unwrap();
        let mut xm = x.clone();
        xm[c] -= h;
        let mut om = TaskOutput::zeros(m, n);
        task.evaluate(&xm, &mut om).unwrap();
        for r in 0..m {
            let fd = (op.value[r] - om.value[r]) / (2.0 * h);
            assert!(
                (fd - out.jacobian[(r, c)]).abs() < tol,
                "{} row {r} col {c}: fd {fd} vs {}",
                task.name(),
                out.jacobian[(r, c)]
            );
        }
    }
}

#[test]
fn task_jacobians_match_finite_differences() {
    let x = DVector::from_fn(N_VARIABLES, |i, _| 0.1 * (i as f64 + 1.0).sin());
    let lim = Threshold {
        side: BoundSide::Upper,
        bound: FRAC_PI_2,
        activate: 1.4,
        full: 1.5,
        gain: 1.0,
    };
    fd_check(
        &JointLimitTask {
            name: "q3".into(),
            index: Q3,
            threshold: lim,
        },
        &x,
        1e-8,
    );
    let sep = Threshold {
        side: BoundSide::Lower,
        bound: 0.3,
        activate: 0.4,
        full: 0.35,
        gain: 1.0,
    };
    fd_check(
        &ContactSeparationTask {
            name: "d13".into(),
            first: XI1,
            second: XI3,
            threshold: sep,
        },
        &x,
        1e-8,
    );
    fd_check(
        &SlidingContactTask {
            name: "c".into(),
            indices: vec![XI1, XI3],
            targets: vec![0.1, 0.1],
            gain: 1.0,
            saturation: 0.1,
        },
        &x,
        1e-8,
    );
    // Manipulability of a 3-link planar arm (positions), gradient by FD inside the task: check
    // it against an independent FD at a coarser step.
    let measure = |q: &DVector<f64>| -> Result<f64, clik::ClikError> {
        let a = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        let mut j: DMatrix<f64> = DMatrix::zeros(2, 3);
        for c in 0..3 {
            for ak in a.iter().skip(c) {
                j[(0, c)] -= ak.sin();
                j[(1, c)] += ak.cos();
            }
        }
        let jjt: DMatrix<f64> = &j * j.transpose();
        Ok(jjt.determinant().sqrt())
    };
    let man = ManipulabilityTask {
        name: "w".into(),
        measure,
        target: 10.0,
        gain: 1.0,
        fd_step: 1e-6,
    };
    fd_check(&man, &DVector::from_vec(vec![0.2, 0.9, 0.6]), 1e-5);
}

#[test]
fn scenario_extended_chain_jacobian_matches_finite_differences() {
    let sc = PlanarBimanual::new(PlanarBimanualParams::default()).unwrap();
    let x0 = sc.params.geometry.initial_configuration().unwrap();
    let x = x0.map(|v| v) + DVector::from_fn(N_VARIABLES, |i, _| 0.05 * (i as f64).cos());
    let (j, g) = sc.stacked_jacobian(&x);
    // d(object pose seen by finger i)/dx = G_i^{-T} J̃_i.
    let a = g.clone().lu().solve(&j).unwrap();
    let h = 1e-6;
    for c in 0..N_VARIABLES {
        let mut xp = x.clone();
        xp[c] += h;
        let mut xm = x.clone();
        xm[c] -= h;
        let (ep, em) = (sc.object_poses(&xp), sc.object_poses(&xm));
        for i in 0..4 {
            for r in 0..3 {
                let fd = (ep[i][r] - em[i][r]) / (2.0 * h);
                assert!(
                    (fd - a[(3 * i + r, c)]).abs() < 1e-7,
                    "finger {i} row {r} col {c}: {fd} vs {}",
                    a[(3 * i + r, c)]
                );
            }
        }
    }
}

#[test]
fn scenario_dof_counts_from_the_model() {
    let d = dof_counts();
    assert_eq!((d.variables, d.constraints, d.free), (20, 9, 11));
    // The stacked Jacobian has full row rank 12 at the start: 20 − 12 = 8 internal DOFs
    // plus the 3 of the object = 11.
    let sc = PlanarBimanual::new(PlanarBimanualParams::default()).unwrap();
    let x = sc.params.geometry.initial_configuration().unwrap();
    let (j, _) = sc.stacked_jacobian(&x);
    assert_eq!(j.rank(1e-9), 12);
    // Initial closure: all fingers see the same object pose; geometry as the thesis states.
    let est = sc.object_poses(&x);
    for e in &est {
        let d = clik::planar_pose_error(e, &est[0]);
        assert!(d.iter().all(|v| v.abs() < 1e-12), "{d:?}");
    }
    assert_relative_eq!(x[XI3] - x[XI1], 0.7, epsilon = 1e-12);
}

#[test]
fn scenario_pose_error_same_with_and_without_tasks_and_small() {
    let r = scenario_run();
    assert!(
        r.summary.max_pose_error_difference < 1e-9,
        "{}",
        r.summary.max_pose_error_difference
    );
    assert!(
        r.summary.with_tasks.max_pose_error < 1e-4,
        "{:?}",
        r.summary.with_tasks
    );
    assert!(r.summary.with_tasks.max_closure_residual < 1e-10);
    assert!(r.summary.without_tasks.max_closure_residual < 1e-10);
}

#[test]
fn scenario_joint_limit_holds_only_with_tasks() {
    let r = scenario_run();
    assert!(
        r.summary.with_tasks.max_q3 <= FRAC_PI_2 + 1e-3,
        "{}",
        r.summary.with_tasks.max_q3
    );
    assert!(
        r.summary.without_tasks.max_q3 > FRAC_PI_2 + 0.05,
        "{}",
        r.summary.without_tasks.max_q3
    );
}

#[test]
fn scenario_tip_distance_holds_only_with_tasks() {
    let r = scenario_run();
    assert!(
        r.summary.with_tasks.min_tip_1_3_distance >= 0.3 - 1e-3,
        "{:?}",
        r.summary.with_tasks
    );
    assert!(!r.summary.with_tasks.tips_crossed);
    // Without tasks the sliding tips drift together (0.7 m → ≈ 0.51 m); this geometry does not
    // reproduce the thesis' crossing (README), so only the drift is asserted.
    assert!(
        r.summary.without_tasks.min_tip_1_3_distance < 0.6,
        "{:?}",
        r.summary.without_tasks
    );
    // d13 from the FK tips equals ξ3 − ξ1 on the closed chains.
    for row in r.with_tasks.rows.iter().step_by(997) {
        assert!((row.tip_1_3_distance - (row.x[XI3] - row.x[XI1])).abs() < 1e-9);
    }
}

#[test]
fn scenario_sliding_contacts_stay_nearer_the_midpoint_with_tasks() {
    let r = scenario_run();
    let (w, wo) = (&r.summary.with_tasks, &r.summary.without_tasks);
    assert!(
        w.mean_contact_offset < 0.8 * wo.mean_contact_offset,
        "{w:?} vs {wo:?}"
    );
    assert!(w.final_contact_offset < wo.final_contact_offset);
}

/// Fig. 4.7 right as the priorities allow it: the hard-finger contacts 2 and 4 stay where the
/// geometry puts them (−0.85 m, 0.35 m); with the tasks, contact 3 ends on their midpoint
/// while contact 1 is held at least task (b)'s 0.3 m away by the higher-priority tip
/// distance, so the two cannot both reach it.
#[test]
fn scenario_sliding_contacts_end_one_on_the_midpoint_one_a_tip_distance_away() {
    let r = scenario_run();
    assert_eq!(r.hard_contacts, [-0.85, 0.35]);
    let last = r.with_tasks.rows.last().unwrap();
    let [o1, o3] = last.contact_offsets;
    assert!(o3.abs() < 0.02, "contact 3 offset {o3}");
    assert!(
        o1 < -0.3 && last.tip_1_3_distance >= 0.3,
        "{o1} {}",
        last.tip_1_3_distance
    );
    assert!((last.x[XI3] - last.x[XI1] - (o3 - o1)).abs() < 1e-12);
}

#[test]
fn scenario_csv_has_named_columns() {
    let r = scenario_run();
    let mut buf = Vec::new();
    r.with_tasks.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let header = text.lines().next().unwrap();
    for col in [
        "t",
        "pose_error",
        "q_a3",
        "xi_1",
        "theta_4",
        "h_joint_limit_q3",
        "q3",
        "tip_1_3_distance",
    ] {
        assert!(header.split(',').any(|c| c == col), "missing {col}");
    }
    assert_eq!(text.lines().count(), r.with_tasks.rows.len() + 1);
    assert_eq!(r.with_tasks.rows.len(), 44_001);
}

#[test]
fn bad_parameters_are_typed_errors() {
    let p = PlanarBimanualParams {
        dt: -1.0,
        ..PlanarBimanualParams::default()
    };
    assert!(PlanarBimanual::new(p).is_err());
    let mut p = PlanarBimanualParams::default();
    p.tip_distance.full = 0.5; // above the activation threshold of a lower bound
    assert!(PlanarBimanual::new(p).is_err());
    let mut p = PlanarBimanualParams::default();
    p.geometry.xi[0] = -5.0; // out of reach
    assert!(
        PlanarBimanual::new(p.clone())
            .unwrap()
            .params
            .geometry
            .initial_configuration()
            .is_err()
    );
}

/// The scenario's local planar contact kinematics agree with `contact-kinematics`' planar
/// specialisation (Gᵀ, J_ξ, contact frame angle) on both sides of the bar.
#[test]
fn scenario_planar_contact_matches_contact_kinematics() {
    use clik_scenarios::planar_contact::{BarSide, grasp_transpose, j_xi, rotate};
    use contact_kinematics::{PlanarContactFrame, PlanarContactJacobians, PlanarLine};
    use nalgebra::{Isometry2, Point2, Vector2};
    let h = 0.05;
    let pose = [0.3, -0.2, 0.4];
    let iso = Isometry2::new(Vector2::new(pose[0], pose[1]), pose[2]);
    for (side, y, n) in [(BarSide::Top, h, 1.0), (BarSide::Bottom, -h, -1.0)] {
        let line = PlanarLine::new(
            Point2::new(0.0, y),
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, n),
        )
        .unwrap();
        let xi = 0.37;
        let frame = PlanarContactFrame::new(&line, xi).unwrap();
        let ck = PlanarContactJacobians::new(&iso, &frame);
        let r = rotate(pose[2], side.chart(xi, h));
        let gt = grasp_transpose(r);
        let ck_gt = ck.grasp_matrix.transpose();
        for a in 0..3 {
            for b in 0..3 {
                assert!(
                    (gt[a][b] - ck_gt[(a, b)]).abs() < 1e-14,
                    "{side:?} G^T[{a}][{b}]"
                );
            }
        }
        let jx = j_xi(pose[2]);
        for (a, v) in jx.iter().enumerate() {
            assert!((v - ck.j_xi[a]).abs() < 1e-14, "{side:?} J_xi[{a}]");
        }
        let d = clik::wrap_angle(pose[2] + side.frame_angle() - ck.contact_angle);
        assert!(d.abs() < 1e-14, "{side:?} contact angle");
    }
}

// ---------------------------------------------------------------------------------------
// Scenario 2: the DEXMART-like hand manipulating a sphere / an ellipsoid.

mod hand_scenario {
    use super::*;
    use clik_scenarios::ScenarioError;
    use clik_scenarios::hand_object::{
        HandObject, HandScenario, HandScenarioParams, HandScenarioRun, ObjectRotation,
        run_hand_scenario,
    };
    use grasp_core::{UnitQuaternion, Vector3};

    fn sphere_run() -> &'static HandScenarioRun {
        static RUN: OnceLock<HandScenarioRun> = OnceLock::new();
        RUN.get_or_init(|| run_hand_scenario(&HandScenarioParams::sphere(3)).expect("runs"))
    }

    fn ellipsoid_run() -> &'static HandScenarioRun {
        static RUN: OnceLock<HandScenarioRun> = OnceLock::new();
        RUN.get_or_init(|| run_hand_scenario(&HandScenarioParams::ellipsoid(4)).expect("runs"))
    }

    /// Measured (sphere, 3 fingers, and ellipsoid, 4 fingers; translation 1.4 cm then 20°
    /// about x and 20° about y, 2 s quintics): max pose error 2.5e-6, final 2.4e-7, closure
    /// residual < 2e-11, limits held with the tasks (margins 0.011 and 0.050 rad), violated
    /// without them (−0.21 and −0.14 rad).
    fn check_claims(run: &HandScenarioRun, min_margin: f64) {
        let s = &run.summary;
        eprintln!("{s:?}");
        assert!(s.max_pose_error < 5e-6, "{}", s.max_pose_error);
        assert!(s.final_pose_error < 1e-6, "{}", s.final_pose_error);
        assert!(s.max_closure_residual < 1e-6, "{}", s.max_closure_residual);
        assert!(s.with_tasks.max_closure_residual < 1e-9);
        assert!(s.without_tasks.max_closure_residual < 1e-9);
        // The tasks act in the null space: same pose error with and without them.
        assert!(
            s.max_pose_error_difference < 1e-9,
            "{}",
            s.max_pose_error_difference
        );
        assert!(s.joint_limits_held && s.min_limit_margin >= min_margin);
        assert!(
            s.with_tasks.max_limit_activation > 0.5,
            "a limit task engaged"
        );
        assert!(!s.without_tasks.joint_limits_held);
        assert!(s.without_tasks.min_limit_margin < -0.1);
        assert_eq!(s.with_tasks.steps, 6600);
    }

    #[test]
    fn sphere_three_fingers_tracks_and_holds_limits() {
        check_claims(sphere_run(), 0.005);
    }

    #[test]
    fn ellipsoid_four_fingers_tracks_and_holds_limits() {
        check_claims(ellipsoid_run(), 0.02);
    }

    #[test]
    fn other_presets_track_and_hold_limits() {
        for p in [
            HandScenarioParams::sphere(4),
            HandScenarioParams::ellipsoid(3),
        ] {
            check_claims(&run_hand_scenario(&p).unwrap(), 0.005);
        }
    }

    /// All five fingers of the DEXMART-like hand (35 variables: 20 joints and 15 contact
    /// angles) hold the sphere through the default motion: the object pose is tracked, the
    /// chains stay closed, and the tasks keep the joints inside limits that the run without
    /// them passes (measured: margin +0.011 rad with them, −0.205 rad without).
    #[test]
    fn five_fingers_track_and_hold_limits() {
        let run = run_hand_scenario(&HandScenarioParams::sphere(5)).unwrap();
        assert_eq!(run.with_tasks.rows[0].x.len(), 35);
        check_claims(&run, 0.01);
    }

    #[test]
    fn history_csv_and_summary_json() {
        let run = sphere_run();
        let h = &run.with_tasks;
        let mut buf = Vec::new();
        h.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(&header[..3], &["t", "pose_error", "thumb_abd"]);
        assert!(header.contains(&"theta_little_3"));
        assert!(header.contains(&"h_upper_index_pip"));
        assert!(header.contains(&"h_manipulability"));
        assert_eq!(*header.last().unwrap(), "closure_residual");
        assert_eq!(header.len(), 2 + 21 + h.task_names.len() + 2);
        assert_eq!(lines.count(), h.rows.len());
        let fields = summary_fields(&run.summary);
        for key in [
            "max_pose_error",
            "final_pose_error",
            "joint_limits_held",
            "without_tasks",
        ] {
            assert!(fields.contains(key), "{key}");
        }
    }

    /// The summary's field names (no `serde_json` dev-dependency here: the `Debug` output of
    /// the serialisable type carries the same names; `Serialize` is checked at compile time).
    fn summary_fields<T: serde::Serialize + std::fmt::Debug>(v: &T) -> String {
        format!("{v:?}")
    }

    #[test]
    fn initial_grasp_is_closed_and_on_the_surface() {
        for p in [
            HandScenarioParams::sphere(3),
            HandScenarioParams::ellipsoid(4),
        ] {
            let centre = Vector3::from(p.object_position);
            let sc = HandScenario::new(p).unwrap();
            let x = sc.initial_configuration();
            assert_eq!(sc.n_variables(), 7 * sc.n_rows() / 6);
            for pose in sc.object_poses(x).unwrap() {
                assert!((pose.translation.vector - centre).norm() < 1e-9);
                assert!(pose.rotation.angle() < 1e-9);
            }
            assert!(sc.closure_residual(x).unwrap() < 1e-9);
            assert!(sc.min_limit_margin(x) > 0.0);
        }
    }

    /// Central differences of the object pose seen by each finger along a direction `d`
    /// against the stacked `J̃ d = Gᵀ v_o` (eq. (4.9)).
    fn check_jacobian(sc: &HandScenario, x: &DVector<f64>) -> f64 {
        let n = sc.n_variables();
        let d = DVector::from_fn(n, |k, _| (k as f64 * 1.7 + 0.3).sin());
        let h = 1e-6;
        let plus = sc.object_poses(&(x + &d * h)).unwrap();
        let minus = sc.object_poses(&(x - &d * h)).unwrap();
        let (j, gt) = sc.stacked_jacobian(x).unwrap();
        let mut v = DVector::zeros(gt.ncols());
        for i in 0..plus.len() {
            let dp = (plus[i].translation.vector - minus[i].translation.vector) / (2.0 * h);
            let w = (plus[i].rotation * minus[i].rotation.inverse()).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                v[6 * i + k] = dp[k];
                v[6 * i + 3 + k] = w[k];
            }
        }
        let lhs = &j * &d;
        let rhs = &gt * &v;
        (lhs - &rhs).amax() / rhs.amax()
    }

    #[test]
    fn stacked_jacobian_matches_finite_differences() {
        for p in [
            HandScenarioParams::sphere(3),
            HandScenarioParams::ellipsoid(4),
        ] {
            let sc = HandScenario::new(p).unwrap();
            let x0 = sc.initial_configuration().clone();
            assert!(check_jacobian(&sc, &x0) < 1e-7);
            // And off the initial grasp (mid-run, joints and θ moved).
            let mut x = x0.clone();
            let mut ws = sc.workspace();
            for k in 0..1500 {
                sc.step(&mut x, k as f64 * 1e-3, true, &mut ws).unwrap();
            }
            assert!((&x - &x0).amax() > 1e-3);
            assert!(check_jacobian(&sc, &x) < 1e-7);
        }
    }

    #[test]
    fn desired_motion_ends_at_the_composed_pose_and_twist_is_its_derivative() {
        let p = HandScenarioParams::sphere(3);
        let sc = HandScenario::new(p.clone()).unwrap();
        let (end, v_end) = sc.desired(sc.duration());
        let a = 20f64.to_radians();
        let expected = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a);
        assert!(end.rotation.angle_to(&expected) < 1e-12);
        let t_end = Vector3::from(p.object_position) + Vector3::from(p.translation);
        assert!((end.translation.vector - t_end).norm() < 1e-15);
        assert!(v_end.norm() < 1e-12);
        for t in [1.0, 3.3, 5.9] {
            let h = 1e-5;
            let (a, v) = sc.desired(t);
            let (pp, _) = sc.desired(t + h);
            let (pm, _) = sc.desired(t - h);
            let lin = (pp.translation.vector - pm.translation.vector) / (2.0 * h);
            let ang = (pp.rotation * pm.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!((lin - v.fixed_rows::<3>(0)).norm() < 1e-8);
            assert!((ang - v.fixed_rows::<3>(3)).norm() < 1e-8);
            let _ = a;
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let bad = |f: &dyn Fn(&mut HandScenarioParams)| {
            let mut p = HandScenarioParams::sphere(3);
            f(&mut p);
            HandScenario::new(p).err().expect("must fail")
        };
        let invalid = |e: ScenarioError| matches!(e, ScenarioError::InvalidParameter { .. });
        assert!(invalid(bad(&|p| p.clik.dt = 0.0)));
        assert!(invalid(bad(&|p| p.clik.gain = f64::NAN)));
        assert!(invalid(bad(&|p| p.fingers.truncate(2))));
        let finger = |e: ScenarioError| matches!(e, ScenarioError::Finger { .. });
        assert!(finger(bad(&|p| p.fingers[1] = "sixth".into())));
        assert!(finger(bad(&|p| p.fingers[1] = "thumb".into())));
        assert!(invalid(bad(
            &|p| p.object = HandObject::Sphere { radius: -0.01 }
        )));
        assert!(invalid(bad(&|p| p.object = HandObject::Ellipsoid {
            semi_axes: [0.03, 0.0, 0.02]
        })));
        assert!(invalid(bad(
            &|p| p.clik.joint_limit_full = p.clik.joint_limit_activation
        )));
        assert!(invalid(bad(&|p| p.rotations[0] = ObjectRotation {
            axis: [0.0; 3],
            angle: 0.1
        })));
        assert!(matches!(
            bad(&|p| p.translation[0] = f64::NAN),
            ScenarioError::NonFinite { .. }
        ));
        // Out of reach.
        assert!(invalid(bad(&|p| p.object_position = [0.0, 0.5, 0.5])));
        // A wrong-sized state.
        let sc = HandScenario::new(HandScenarioParams::sphere(3)).unwrap();
        assert!(matches!(
            sc.object_poses(&DVector::zeros(5)),
            Err(ScenarioError::DimensionMismatch { .. })
        ));
    }
}

/// Scenario 2 takes any hand: a DEXMART-like hand whose index finger has 3 joints (its DIP
/// fixed) sets up with that finger's 3 columns and tracks the translation; a hand with
/// coupled (mimic) finger joints is refused naming the finger and the joint.
#[test]
fn the_hand_scenario_takes_any_hand_and_any_number_of_joints_per_finger() {
    use clik_scenarios::ScenarioError;
    use clik_scenarios::hand_object::{HandScenario, HandScenarioParams, summarize_hand};
    use hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};

    let urdf = DEXMART_LIKE_URDF.replace(
        r#"<joint name="index_dip" type="revolute">"#,
        r#"<joint name="index_dip" type="fixed">"#,
    );
    assert_ne!(urdf, DEXMART_LIKE_URDF);
    let hand = Hand::from_urdf_str(&urdf, &HandOptions::default()).unwrap();
    let mut params = HandScenarioParams::sphere(3);
    params.rotations.clear();
    params.segment_duration = 0.3;
    params.pause = 0.05;
    let columns: usize = params
        .fingers
        .iter()
        .map(|f| {
            hand.finger(hand.finger_index(f).unwrap())
                .unwrap()
                .joints
                .len()
                + 3
        })
        .sum();
    let index = hand.finger(hand.finger_index("index").unwrap()).unwrap();
    assert_eq!(index.joints.len(), 3);
    let scenario = HandScenario::with_hand(hand, params).unwrap();
    assert_eq!(scenario.n_variables(), columns);
    assert!(!scenario.variable_names().iter().any(|n| n == "index_dip"));
    let history = scenario.run(true).unwrap();
    let summary = summarize_hand(&history, scenario.joint_columns().len() * 2);
    assert!(summary.max_pose_error < 1e-4, "{summary:?}");
    assert!(summary.max_closure_residual < 1e-9, "{summary:?}");

    let coupled =
        std::fs::read_to_string(repo_fixtures::bundled_hand("dexmart_like_coupled.urdf")).unwrap();
    let hand = Hand::from_urdf_str(&coupled, &HandOptions::default()).unwrap();
    match HandScenario::with_hand(hand, HandScenarioParams::sphere(3)) {
        Err(ScenarioError::Finger { finger, reason }) => {
            assert!(reason.contains("mimic"), "{finger}: {reason}");
        }
        other => panic!("expected a Finger error, got {:?}", other.map(|_| ())),
    }
}

/// The motion is the CLIK law's: the Newton re-closure after each Euler step corrects the
/// state by a small fraction of the step (under 1 %), in both runs; each row carries both.
#[test]
fn scenario_reclosure_corrects_a_small_fraction_of_each_step() {
    let r = scenario_run();
    for s in [&r.summary.with_tasks, &r.summary.without_tasks] {
        assert!(s.max_step_size > 1e-4, "{s:?}");
        assert!(s.max_closure_correction > 0.0, "{s:?}");
        assert!(s.max_closure_correction < 1e-2 * s.max_step_size, "{s:?}");
    }
    let row = &r.with_tasks.rows[1000];
    assert!(row.closure_correction <= row.step_size);
}

#[test]
fn without_the_reclosure_the_chain_drifts_and_the_tasks_reach_the_pose_error() {
    // Fig. 4.5 from the CLIK law alone (Euler steps of eq. (4.10), no Newton projection).
    let newton = &scenario_run().summary;
    let law = run_planar_bimanual(&PlanarBimanualParams {
        reclosure: clik_scenarios::planar_bimanual::Reclosure::Off,
        ..PlanarBimanualParams::default()
    })
    .unwrap();
    let l = &law.summary;
    assert_eq!(l.with_tasks.max_closure_correction, 0.0);
    // The chain drifts far beyond the Newton tolerance...
    assert!(l.with_tasks.max_closure_residual > 1e-7, "{l:?}");
    assert!(newton.with_tasks.max_closure_residual < 1e-9, "{newton:?}");
    // ...but without the tasks the law's own error dynamics are the re-closed run's.
    assert_relative_eq!(
        l.without_tasks.max_pose_error,
        newton.without_tasks.max_pose_error,
        max_relative = 0.02
    );
    // With the tasks, their motion leaks into the pose error through the drift: the two
    // curves of Fig. 4.5 agree to round-off only with the re-closure.
    assert!(newton.max_pose_error_difference < 1e-10, "{newton:?}");
    assert!(
        l.max_pose_error_difference > l.without_tasks.max_pose_error,
        "{l:?}"
    );
}
