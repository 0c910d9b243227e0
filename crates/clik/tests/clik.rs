//! Integration tests of `clik`: CLIK convergence, null-space invariance, priorities, time
//! laws, task Jacobians against finite differences, and the Sec. 4.5 case-study claims.

use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

use approx::assert_relative_eq;
use clik::scenario::planar_bimanual::{
    N_VARIABLES, PlanarBimanual, PlanarBimanualParams, Q3, ScenarioRun, XI1, XI3, dof_counts,
    run_planar_bimanual,
};
use clik::{
    BoundSide, ContactSeparationTask, Damping, Gain, JointLimitTask, ManipulabilityTask,
    PriorityWorkspace, QuinticTimeLaw, RightInverse, SecondaryTask, Segment, SequencedPath,
    SlidingContactTask, TaskOutput, Threshold, augmented_projection, pseudo_inverse,
    pseudo_inverse_clik,
};
use grasp_core::Vector3;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn scenario_run() -> &'static ScenarioRun {
    static RUN: OnceLock<ScenarioRun> = OnceLock::new();
    RUN.get_or_init(|| {
        run_planar_bimanual(&PlanarBimanualParams::default()).expect("scenario runs")
    })
}

/// A deterministic "random" matrix.
fn test_matrix(m: usize, n: usize, seed: f64) -> DMatrix<f64> {
    DMatrix::from_fn(m, n, |r, c| {
        let v = ((r * 31 + c * 17) as f64 * 12.9898 + seed * 78.233).sin() * 43758.5453;
        v - v.floor() - 0.5
    })
}

#[test]
fn pseudo_inverse_is_right_inverse_and_matches_svd() {
    let j = test_matrix(4, 7, 0.3);
    let w = DVector::from_fn(7, |k, _| 1.0 + k as f64 * 0.5);
    let mut inv = RightInverse::new(4, 7);
    inv.factor(&j, Some(&w), &Damping::none()).unwrap();
    let (p, _) = pseudo_inverse(&j, Some(&w), &Damping::none(), 1e-12).unwrap();
    let y = DVector::from_vec(vec![0.3, -1.0, 2.0, 0.5]);
    let a = inv.solve(&y).unwrap();
    assert_relative_eq!((&j * &a - &y).norm(), 0.0, epsilon = 1e-12);
    assert_relative_eq!((&p * &y - &a).norm(), 0.0, epsilon = 1e-10);
    // The projector annihilates J and is idempotent.
    let n = inv.projector().unwrap();
    assert!((&j * &n).norm() < 1e-12);
    assert!((&n * &n - &n).norm() < 1e-11);
}

#[test]
fn damping_grows_near_singularity_and_singular_is_an_error() {
    // Two nearly parallel rows.
    let mut j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 1.0, 1e-4, 0.0]);
    let mut inv = RightInverse::new(2, 3);
    let d = Damping {
        epsilon: 0.01,
        lambda_max: 0.05,
    };
    let info = inv.factor(&j, None, &d).unwrap();
    assert!(info.sigma_min < 1e-4 && info.lambda > 0.049, "{info:?}");
    let x = inv.solve(&DVector::from_vec(vec![1.0, -1.0])).unwrap();
    assert!(x.norm() < 100.0, "damped solution stays bounded: {x}");
    j[(1, 1)] = 0.0;
    assert!(matches!(
        inv.factor(&j, None, &Damping::none()),
        Err(clik::ClikError::Singular { .. })
    ));
    j[(0, 0)] = f64::NAN;
    assert!(matches!(
        inv.factor(&j, None, &d),
        Err(clik::ClikError::NonFinite { .. })
    ));
}

#[test]
fn gains_must_be_spd() {
    assert!(Gain::new(DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0])).is_ok());
    assert!(Gain::new(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])).is_err()); // indefinite
    assert!(Gain::new(DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0])).is_err()); // asymmetric
    assert!(Gain::scalar(f64::NAN, 3).is_err());
}

/// CLIK on a constant target: e(t) = e0 exp(−k t) for J̃ = linear map; we use a nonlinear
/// 2-link planar arm (positions only) with G = I and check the measured decay rate.
#[test]
fn clik_converges_at_the_rate_set_by_k() {
    let l = 1.0;
    let fk = |q: &DVector<f64>| {
        DVector::from_vec(vec![
            l * q[0].cos() + l * (q[0] + q[1]).cos() + l * (q[0] + q[1] + q[2]).cos(),
            l * q[0].sin() + l * (q[0] + q[1]).sin() + l * (q[0] + q[1] + q[2]).sin(),
        ])
    };
    let jac = |q: &DVector<f64>| {
        let mut j: DMatrix<f64> = DMatrix::zeros(2, 3);
        let a = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        for c in 0..3 {
            for ak in a.iter().skip(c) {
                j[(0, c)] -= l * ak.sin();
                j[(1, c)] += l * ak.cos();
            }
        }
        j
    };
    let k = 20.0;
    let gain = Gain::scalar(k, 2).unwrap();
    let gt = DMatrix::identity(2, 2);
    let target = DVector::from_vec(vec![1.2, 1.5]);
    let mut q = DVector::from_vec(vec![0.3, 0.5, 0.4]);
    let dt = 1e-4;
    let e0 = (&target - fk(&q)).norm();
    let t_end = 0.2;
    let steps = (t_end / dt) as usize;
    for _ in 0..steps {
        let e = &target - fk(&q);
        let (qd, _) = pseudo_inverse_clik(
            &jac(&q),
            &gt,
            &DVector::zeros(2),
            &e,
            &gain,
            None,
            &Damping::none(),
            None,
        )
        .unwrap();
        q += qd * dt;
    }
    let e1 = (&target - fk(&q)).norm();
    let rate = -(e1 / e0).ln() / t_end;
    assert!(
        (rate - k).abs() < 0.02 * k,
        "measured decay rate {rate} vs K = {k}"
    );
}

#[test]
fn null_space_term_leaves_primary_unchanged() {
    let j = test_matrix(3, 8, 1.1);
    let gt = DMatrix::identity(3, 3);
    let k = Gain::scalar(5.0, 3).unwrap();
    let e = DVector::from_vec(vec![0.1, -0.2, 0.05]);
    let vd = DVector::from_vec(vec![1.0, 0.0, -0.5]);
    let sigma = DVector::from_fn(8, |i, _| (i as f64).cos() * 3.0);
    let (a, _) = pseudo_inverse_clik(&j, &gt, &vd, &e, &k, None, &Damping::none(), None).unwrap();
    let (b, _) =
        pseudo_inverse_clik(&j, &gt, &vd, &e, &k, None, &Damping::none(), Some(&sigma)).unwrap();
    assert!((&j * (&b - &a)).norm() < 1e-9);
    assert!(
        (&b - &a).norm() > 1.0,
        "the null-space term does move the joints"
    );
    let ta = clik::transpose_clik(&j, &gt, &e, &k, None).unwrap();
    let tb = clik::transpose_clik(&j, &gt, &e, &k, Some(&sigma)).unwrap();
    assert!((&j * (&tb - &ta)).norm() < 1e-9);
    // Transpose law: descends e (eᵀ J Jᵀ K e > 0).
    assert!(e.dot(&(&j * &ta)) > 0.0);
}

fn task(jac: DMatrix<f64>, err: Vec<f64>, h: f64) -> TaskOutput {
    let m = jac.nrows();
    TaskOutput {
        value: DVector::zeros(m),
        jacobian: jac,
        error: DVector::from_vec(err),
        activation: h,
        gain: 3.0,
    }
}

#[test]
fn augmented_projection_respects_priorities() {
    let n = 8;
    let j = test_matrix(3, n, 0.7);
    let rhs = DVector::from_vec(vec![0.5, -0.3, 0.2]);
    let ta = task(test_matrix(1, n, 2.1), vec![0.4], 1.0);
    let tb = task(test_matrix(2, n, 3.3), vec![1.0, -2.0], 1.0);
    let mut ws = PriorityWorkspace::new();
    let mut only_a = DVector::zeros(n);
    augmented_projection(
        &j,
        &rhs,
        &[&ta],
        None,
        &Damping::none(),
        &mut ws,
        &mut only_a,
    )
    .unwrap();
    let mut both = DVector::zeros(n);
    augmented_projection(
        &j,
        &rhs,
        &[&ta, &tb],
        None,
        &Damping::none(),
        &mut ws,
        &mut both,
    )
    .unwrap();
    let mut none = DVector::zeros(n);
    augmented_projection(&j, &rhs, &[], None, &Damping::none(), &mut ws, &mut none).unwrap();
    // Primary untouched by any task; task a untouched by task b.
    assert!((&j * &both - &rhs).norm() < 1e-9);
    assert!((&j * &only_a - &rhs).norm() < 1e-9);
    assert!((&ta.jacobian * (&both - &only_a)).norm() < 1e-9);
    // Task b does act.
    assert!((&tb.jacobian * (&both - &only_a)).norm() > 1e-3);
    // Task a moves its value towards its error.
    assert!((&ta.jacobian * (&only_a - &none))[0] > 0.0);
    // Inactive task: no effect at all, and the lower task is not blocked by it.
    let ta0 = task(ta.jacobian.clone(), vec![0.4], 0.0);
    let mut b_only = DVector::zeros(n);
    augmented_projection(
        &j,
        &rhs,
        &[&ta0, &tb],
        None,
        &Damping::none(),
        &mut ws,
        &mut b_only,
    )
    .unwrap();
    let mut b_alone = DVector::zeros(n);
    augmented_projection(
        &j,
        &rhs,
        &[&tb],
        None,
        &Damping::none(),
        &mut ws,
        &mut b_alone,
    )
    .unwrap();
    assert!((&b_only - &b_alone).norm() < 1e-12);
}

#[test]
fn activation_blend_is_continuous() {
    let n = 6;
    let j = test_matrix(2, n, 0.1);
    let rhs = DVector::from_vec(vec![0.1, 0.2]);
    let tb = task(test_matrix(1, n, 1.9), vec![1.0], 1.0);
    let mut ws = PriorityWorkspace::new();
    let mut prev: Option<DVector<f64>> = None;
    for s in 0..=200 {
        let h = s as f64 / 200.0;
        let ta = task(test_matrix(1, n, 2.7), vec![0.5], h);
        let mut out = DVector::zeros(n);
        augmented_projection(
            &j,
            &rhs,
            &[&ta, &tb],
            None,
            &Damping::none(),
            &mut ws,
            &mut out,
        )
        .unwrap();
        if let Some(p) = prev {
            assert!((&out - &p).norm() < 0.05, "jump at h = {h}");
        }
        prev = Some(out);
    }
}

#[test]
fn quintic_boundary_conditions_and_derivatives() {
    let law = QuinticTimeLaw::new(10.0).unwrap();
    let (s0, v0, a0) = law.sample(0.0);
    let (s1, v1, a1) = law.sample(10.0);
    assert_eq!((s0, v0, a0), (0.0, 0.0, 0.0));
    assert_relative_eq!(s1, 1.0, epsilon = 1e-15);
    assert!(v1.abs() < 1e-15 && a1.abs() < 1e-15);
    let h = 1e-5;
    for &t in &[1.0, 3.3, 5.0, 8.7] {
        let (_, v, a) = law.sample(t);
        let (sp, vp, _) = law.sample(t + h);
        let (sm, vm, _) = law.sample(t - h);
        assert_relative_eq!(v, (sp - sm) / (2.0 * h), epsilon = 1e-8);
        assert_relative_eq!(a, (vp - vm) / (2.0 * h), epsilon = 1e-8);
    }
    assert!(QuinticTimeLaw::new(0.0).is_err());
}

#[test]
fn path_velocity_matches_finite_differences_and_gaps_are_rejected() {
    let p2 = Vector3::new(1.0, 0.0, 0.0);
    let arc = Segment::Arc {
        center: Vector3::new(1.0, 1.0, 0.0),
        from: p2,
        axis: Vector3::z_axis(),
        angle: 1.2,
    };
    let path = SequencedPath::new(vec![
        (
            Segment::Pause {
                at: Vector3::zeros(),
            },
            1.0,
        ),
        (
            Segment::Line {
                from: Vector3::zeros(),
                to: p2,
            },
            10.0,
        ),
        (arc.clone(), 10.0),
    ])
    .unwrap();
    let h = 1e-5;
    for &t in &[0.5, 4.0, 11.0, 15.5, 19.0] {
        let s = path.sample(t);
        let fd = (path.sample(t + h).position - path.sample(t - h).position) / (2.0 * h);
        assert!((s.velocity - fd).norm() < 1e-8, "t = {t}");
        let fa = (path.sample(t + h).velocity - path.sample(t - h).velocity) / (2.0 * h);
        assert!((s.acceleration - fa).norm() < 1e-6, "t = {t}");
    }
    // Radius preserved along the arc.
    assert_relative_eq!(
        (path.sample(16.0).position - Vector3::new(1.0, 1.0, 0.0)).norm(),
        1.0,
        epsilon = 1e-12
    );
    assert!(
        SequencedPath::new(vec![
            (
                Segment::Line {
                    from: Vector3::zeros(),
                    to: p2
                },
                1.0
            ),
            (arc, 1.0)
        ])
        .is_ok()
    );
    assert!(
        SequencedPath::new(vec![
            (
                Segment::Line {
                    from: Vector3::zeros(),
                    to: p2
                },
                1.0
            ),
            (
                Segment::Pause {
                    at: Vector3::zeros()
                },
                1.0
            )
        ])
        .is_err()
    );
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The projected secondary velocity never changes the primary task, for any weights and
    /// any task error.
    #[test]
    fn prop_tasks_never_disturb_primary(seed in 0.0f64..10.0, e in -5.0f64..5.0, h in 0.0f64..1.0, w0 in 0.1f64..10.0) {
        let n = 7;
        let j = test_matrix(3, n, seed);
        let rhs = DVector::from_vec(vec![0.2, -0.1, 0.3]);
        let w = DVector::from_fn(n, |k, _| if k == 0 { w0 } else { 1.0 + 0.1 * k as f64 });
        let ta = task(test_matrix(1, n, seed + 1.0), vec![e], h);
        let tb = task(test_matrix(2, n, seed + 2.0), vec![e, -e], 1.0);
        let mut ws = PriorityWorkspace::new();
        let mut out = DVector::zeros(n);
        augmented_projection(&j, &rhs, &[&ta, &tb], Some(&w), &Damping::none(), &mut ws, &mut out).unwrap();
        prop_assert!((&j * &out - &rhs).norm() < 1e-9);
    }
}

/// The scenario's local planar contact kinematics agree with `contact-kinematics`' planar
/// specialisation (Gᵀ, J_ξ, contact frame angle) on both sides of the bar.
#[test]
fn scenario_planar_contact_matches_contact_kinematics() {
    use clik::scenario::planar_contact::{BarSide, grasp_transpose, j_xi, rotate};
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
    use clik::ClikError;
    use clik::scenario::hand_object::{
        HandObject, HandScenario, HandScenarioParams, HandScenarioRun, ObjectRotation,
        run_hand_scenario,
    };
    use grasp_core::UnitQuaternion;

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
        let invalid = |e: ClikError| matches!(e, ClikError::InvalidParameter { .. });
        assert!(invalid(bad(&|p| p.dt = 0.0)));
        assert!(invalid(bad(&|p| p.gain = f64::NAN)));
        assert!(invalid(bad(&|p| p.fingers.truncate(2))));
        assert!(invalid(bad(&|p| p.fingers[1] = "sixth".into())));
        assert!(invalid(bad(&|p| p.fingers[1] = "thumb".into())));
        assert!(invalid(bad(
            &|p| p.object = HandObject::Sphere { radius: -0.01 }
        )));
        assert!(invalid(bad(&|p| p.object = HandObject::Ellipsoid {
            semi_axes: [0.03, 0.0, 0.02]
        })));
        assert!(invalid(bad(
            &|p| p.joint_limit_full = p.joint_limit_activation
        )));
        assert!(invalid(bad(&|p| p.rotations[0] = ObjectRotation {
            axis: [0.0; 3],
            angle: 0.1
        })));
        assert!(matches!(
            bad(&|p| p.translation[0] = f64::NAN),
            ClikError::NonFinite { .. }
        ));
        // Out of reach.
        assert!(invalid(bad(&|p| p.object_position = [0.0, 0.5, 0.5])));
        // A wrong-sized state.
        let sc = HandScenario::new(HandScenarioParams::sphere(3)).unwrap();
        assert!(matches!(
            sc.object_poses(&DVector::zeros(5)),
            Err(ClikError::DimensionMismatch { .. })
        ));
    }
}
