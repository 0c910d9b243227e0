//! Integration tests of `clik`: CLIK convergence, null-space invariance, priorities, time
//! laws and paths. (The Sec. 4.5 case-study claims and the task Jacobians at the case
//! study's indices are tested in clik-scenarios.)

use approx::assert_relative_eq;
use clik::{
    Damping, Gain, PriorityWorkspace, RightInverse, Segment, SequencedPath, TaskOutput,
    augmented_projection, pseudo_inverse, pseudo_inverse_clik,
};
use grasp_core::{QuinticTimeLaw, Vector3};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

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
    // A zero duration is a step already complete; a path refuses such a segment.
    assert_eq!(
        QuinticTimeLaw::new(0.0).unwrap().sample(0.0),
        (1.0, 0.0, 0.0)
    );
    assert!(QuinticTimeLaw::new(-1.0).is_err());
    let line = Segment::Line {
        from: Vector3::zeros(),
        to: Vector3::x(),
    };
    assert!(SequencedPath::new(vec![(line, 0.0)]).is_err());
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
