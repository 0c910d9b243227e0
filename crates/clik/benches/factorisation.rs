//! nalgebra beside faer on the prioritised CLIK's factorisations, in one run.
//!
//! Each priority level of eq. (4.13) factors `M = J W⁻¹ Jᵀ` (m × m) of an m × n Jacobian:
//! the damping law needs λ_min(M) (first the cheap bound `1/tr(M⁻¹)`, the eigenvalues when
//! it fails), then a Cholesky solve. The sizes are those the hand scenarios factor each
//! step (3 fingers: 18…21 × 21; 4 fingers: 24…27 × 28), a 5-finger hand with 20 joints
//! (30…33 × 35, the Schunk SVH's joint count) and a larger 60 × 70 for the trend.
//!
//! Groups: `right_inverse` (the whole factor-and-solve: the shipped `RightInverse`, which
//! mixes the two by these measurements, the same algorithm all in nalgebra and all in
//! faer), `right_inverse_near_singular` (the same with a last row within 1e-4 of the
//! first, so the trace bound fails and the eigenvalues are needed, as on the augmented
//! levels), and the parts alone: `gram` (M = J Jᵀ), `cholesky`, `eigenvalues`.

use std::hint::black_box;

use clik::{Damping, RightInverse};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use faer::Side;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SIZES: [(usize, usize); 7] = [
    (18, 21),
    (21, 21),
    (24, 28),
    (27, 28),
    (30, 35),
    (33, 35),
    (60, 70),
];

fn jacobian(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    DMatrix::from_fn(m, n, |_, _| r.random_range(-1.0..1.0))
}

/// The task levels' damping (ε = 1e-3, λ_max = 0.05).
fn damping() -> Damping {
    Damping {
        epsilon: 1e-3,
        lambda_max: 0.05,
    }
}

/// `RightInverse::factor` + `solve_into` in faer: the same steps (M, the trace bound, the
/// eigenvalues when it fails, the damped Cholesky, `x = Jᵀ M⁻¹ y`).
fn faer_right_inverse(
    j: faer::MatRef<'_, f64>,
    y: faer::MatRef<'_, f64>,
    d: &Damping,
) -> faer::Mat<f64> {
    let m = j.transpose().to_owned();
    let mut mm = j * m.as_ref();
    let llt = mm.llt(Side::Lower).expect("positive definite");
    let bound = 1.0 / llt.inverse().diagonal().column_vector().sum();
    let llt = if bound >= d.epsilon * d.epsilon {
        llt
    } else {
        let eig = mm
            .self_adjoint_eigenvalues(Side::Lower)
            .expect("eigenvalues");
        let l2 = d.lambda_squared(eig[0].max(0.0).sqrt());
        for r in 0..mm.nrows() {
            mm[(r, r)] += l2;
        }
        mm.llt(Side::Lower).expect("positive definite")
    };
    j.transpose() * llt.solve(y)
}

/// The same steps all in nalgebra (`gemm` for M, `L⁻¹` for the bound).
fn nalgebra_right_inverse(j: &DMatrix<f64>, y: &DVector<f64>, d: &Damping) -> DVector<f64> {
    let m = j.nrows();
    let mut mm = DMatrix::zeros(m, m);
    mm.gemm(1.0, j, &j.transpose(), 0.0);
    let c = nalgebra::Cholesky::new(mm.clone()).expect("positive definite");
    let mut l_inv = DMatrix::identity(m, m);
    c.l_dirty().solve_lower_triangular_mut(&mut l_inv);
    let c = if 1.0 / l_inv.norm_squared() >= d.epsilon * d.epsilon {
        c
    } else {
        let l2 = d.lambda_squared(mm.clone().symmetric_eigenvalues().min().max(0.0).sqrt());
        for r in 0..m {
            mm[(r, r)] += l2;
        }
        nalgebra::Cholesky::new(mm).expect("positive definite")
    };
    j.transpose() * c.solve(y)
}

/// A Jacobian whose last row is within 1e-4 of its first (σ_min ≈ 1e-4 < ε = 1e-3).
fn near_singular(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
    let mut j = jacobian(m, n, seed);
    let mut r = ChaCha8Rng::seed_from_u64(seed + 1);
    for c in 0..n {
        j[(m - 1, c)] = j[(0, c)] + 1e-4 * r.random_range(-1.0..1.0);
    }
    j
}

fn bench(c: &mut Criterion) {
    let d = damping();
    for (group, make) in [
        (
            "right_inverse",
            jacobian as fn(usize, usize, u64) -> DMatrix<f64>,
        ),
        ("right_inverse_near_singular", near_singular),
    ] {
        right_inverse_group(c, &d, group, make);
    }
    parts(c);
}

fn right_inverse_group(
    c: &mut Criterion,
    d: &Damping,
    group: &str,
    make: fn(usize, usize, u64) -> DMatrix<f64>,
) {
    let d = *d;
    let mut g = c.benchmark_group(group);
    for (m, n) in SIZES {
        let j = make(m, n, (m * 100 + n) as u64);
        let y = DVector::from_fn(m, |i, _| (i as f64).sin());
        let mut inv = RightInverse::new(m, n);
        let mut out = DVector::zeros(n);
        let id = format!("{m}x{n}");
        g.bench_with_input(BenchmarkId::new("shipped", &id), &j, |b, j| {
            b.iter(|| {
                inv.factor(black_box(j), None, &d).expect("factor");
                inv.solve_into(&y, &mut out).expect("solve");
                black_box(out[0])
            })
        });
        g.bench_with_input(BenchmarkId::new("nalgebra", &id), &j, |b, j| {
            b.iter(|| black_box(nalgebra_right_inverse(black_box(j), &y, &d)[0]))
        });
        let jf = faer::Mat::from_fn(m, n, |r, s| j[(r, s)]);
        let yf = faer::Mat::from_fn(m, 1, |r, _| y[r]);
        g.bench_with_input(BenchmarkId::new("faer", &id), &jf, |b, jf| {
            b.iter(|| {
                black_box(faer_right_inverse(black_box(jf.as_ref()), yf.as_ref(), &d)[(0, 0)])
            })
        });
        // Same answer (the two libraries round differently).
        inv.factor(&j, None, &d).expect("factor");
        inv.solve_into(&y, &mut out).expect("solve");
        let xf = faer_right_inverse(jf.as_ref(), yf.as_ref(), &d);
        let xn = nalgebra_right_inverse(&j, &y, &d);
        let diff = (0..n)
            .map(|k| (out[k] - xf[(k, 0)]).abs().max((out[k] - xn[k]).abs()))
            .fold(0.0, f64::max);
        assert!(
            diff <= 1e-8 * out.amax().max(1.0),
            "{id}: the three differ by {diff}"
        );
    }
    g.finish();
}

fn parts(c: &mut Criterion) {
    let mut g = c.benchmark_group("gram");
    for (m, n) in SIZES {
        let j = jacobian(m, n, (m * 100 + n) as u64);
        let jf = faer::Mat::from_fn(m, n, |r, s| j[(r, s)]);
        let id = format!("{m}x{n}");
        g.bench_with_input(BenchmarkId::new("nalgebra_gemm", &id), &j, |b, j| {
            let mut mm = DMatrix::zeros(m, m);
            b.iter(|| {
                mm.gemm(1.0, black_box(j), &j.transpose(), 0.0);
                black_box(mm[(0, 0)])
            })
        });
        g.bench_with_input(BenchmarkId::new("faer", &id), &jf, |b, jf| {
            let mut mm = faer::Mat::<f64>::zeros(m, m);
            b.iter(|| {
                faer::linalg::matmul::matmul(
                    mm.as_mut(),
                    faer::Accum::Replace,
                    black_box(jf.as_ref()),
                    jf.transpose(),
                    1.0,
                    faer::Par::Seq,
                );
                black_box(mm[(0, 0)])
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("cholesky");
    for (m, n) in SIZES {
        let j = jacobian(m, n, (m * 100 + n) as u64);
        let mm = &j * j.transpose();
        let mf = faer::Mat::from_fn(m, m, |r, s| mm[(r, s)]);
        let id = format!("{m}x{m}");
        g.bench_with_input(BenchmarkId::new("nalgebra", &id), &mm, |b, mm| {
            b.iter(|| {
                black_box(
                    nalgebra::Cholesky::new(black_box(mm).clone())
                        .expect("spd")
                        .l_dirty()[(0, 0)],
                )
            })
        });
        g.bench_with_input(BenchmarkId::new("faer", &id), &mf, |b, mf| {
            b.iter(|| black_box(black_box(mf).llt(Side::Lower).expect("spd").L()[(0, 0)]))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("eigenvalues");
    for (m, n) in SIZES {
        let j = jacobian(m, n, (m * 100 + n) as u64);
        let mm = &j * j.transpose();
        let mf = faer::Mat::from_fn(m, m, |r, s| mm[(r, s)]);
        let id = format!("{m}x{m}");
        g.bench_with_input(BenchmarkId::new("nalgebra", &id), &mm, |b, mm| {
            b.iter(|| black_box(black_box(mm).clone().symmetric_eigenvalues().min()))
        });
        g.bench_with_input(BenchmarkId::new("faer", &id), &mf, |b, mf| {
            b.iter(|| {
                black_box(
                    black_box(mf)
                        .self_adjoint_eigenvalues(Side::Lower)
                        .expect("evd")[0],
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
