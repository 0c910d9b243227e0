//! Reconstruction benchmarks (docs/conventions.md, Performance targets): n_s = 1500 on an analytic sphere hull to
//! equilibrium next to the per-point ray-bisection reference, and the cost of 20
//! iterations for n_s = n² + 2, n ∈ {20, 40, 80, 160, 320}, to show linear scaling; time to
//! equilibrium with explicit and implicit (faer sparse Cholesky) springs, n_s 1523 … 102 402.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use grasp_core::{Ellipsoid, Point3, VisualHull};
use recon::{Observers, ReconParams, Reconstruction, SpringIntegration, bisect_to_hull};

/// A 5 cm sphere hull with an exact membership test.
struct Sphere {
    c: Point3,
    r2: f64,
}

impl VisualHull for Sphere {
    fn contains(&self, p: &Point3) -> bool {
        (p - self.c).norm_squared() <= self.r2
    }
}

fn setup() -> (Sphere, Ellipsoid) {
    let c = Point3::new(0.01, -0.02, 0.3);
    (
        Sphere { c, r2: 0.05 * 0.05 },
        Ellipsoid::sphere(c, 0.07).unwrap(),
    )
}

fn equilibrium(cr: &mut Criterion) {
    let (hull, start) = setup();
    let mut g = cr.benchmark_group("recon_1500");
    g.bench_function("to_equilibrium", |b| {
        b.iter(|| {
            let mut r = Reconstruction::new(&start, hull.c, &hull, ReconParams::default()).unwrap();
            let info = r.run(&hull, Observers::default());
            assert!(info.converged);
            black_box(info.iterations)
        })
    });
    let init = Reconstruction::new(&start, hull.c, &hull, ReconParams::default())
        .unwrap()
        .positions()
        .to_vec();
    g.bench_function("bisection_reference_1um", |b| {
        b.iter(|| black_box(bisect_to_hull(&init, &hull.c, &hull, 1e-6).unwrap()))
    });
    g.finish();
}

fn scaling(cr: &mut Criterion) {
    let (hull, start) = setup();
    let mut g = cr.benchmark_group("recon_20_iterations");
    for n in [20usize, 40, 80, 160, 320] {
        let ns = n * n + 2;
        let params = ReconParams {
            n_points: ns,
            ..ReconParams::default()
        };
        let base = Reconstruction::new(&start, hull.c, &hull, params).unwrap();
        g.throughput(Throughput::Elements(ns as u64));
        g.bench_function(format!("n_s={ns}"), |b| {
            b.iter_batched(
                || base.clone(),
                |mut r| {
                    for _ in 0..20 {
                        r.step(&hull);
                    }
                    black_box(r)
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

/// Time to equilibrium with the springs explicit (the default) and implicit (faer's sparse
/// Cholesky of `(m + dt b) I + dt² k L`, factored once per run and counted in the time),
/// n_s = 1523 … 102 402, on the same sphere: the two take the same steps (the step is set
/// by the attraction and the displacement cap, not the springs), so the comparison is the
/// cost of a step plus the factorisation.
fn spring_integration(cr: &mut Criterion) {
    let (hull, start) = setup();
    let mut g = cr.benchmark_group("spring_integration");
    g.sample_size(10);
    for n in [39usize, 78, 159, 320] {
        let ns = n * n + 2;
        for (name, springs) in [
            ("explicit", SpringIntegration::Explicit),
            ("implicit_faer_sparse_cholesky", SpringIntegration::Implicit),
        ] {
            let params = ReconParams {
                n_points: ns,
                spring_integration: springs,
                max_time: None,
                ..ReconParams::default()
            };
            g.bench_function(format!("{name}/n_s={ns}"), |b| {
                b.iter(|| {
                    let mut r = Reconstruction::new(&start, hull.c, &hull, params.clone()).unwrap();
                    let info = r.run(&hull, Observers::default());
                    assert!(info.converged);
                    black_box(info.iterations)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, equilibrium, scaling, spring_integration);
criterion_main!(benches);
