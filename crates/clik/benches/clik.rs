//! Benchmarks of the Sec. 4.5 case study: one CLIK step with the three prioritised tasks
//! (target ≤ 20 µs) and the whole 44 s scenario at 1 kHz (target ≤ 1 s).
//!
//! `cargo bench -p clik --bench clik -- --warm-up-time 1 --measurement-time 2`

use std::hint::black_box;

use clik::scenario::planar_bimanual::{PlanarBimanual, PlanarBimanualParams, StepWorkspace};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let sc = PlanarBimanual::new(PlanarBimanualParams::default()).expect("scenario");
    let mut x = sc
        .params
        .geometry
        .initial_configuration()
        .expect("initial configuration");
    let mut ws = StepWorkspace::default();
    // Advance to t = 16 s (mid-arc, tasks active) before timing single steps.
    let n = (16.0 / sc.params.dt) as usize;
    for k in 0..n {
        sc.step(&mut x, k as f64 * sc.params.dt, true, &mut ws)
            .expect("step");
    }
    let t = n as f64 * sc.params.dt;
    c.bench_function("planar_bimanual_step_3_tasks", |b| {
        b.iter(|| {
            let mut y = x.clone();
            black_box(sc.step(&mut y, t, true, &mut ws).expect("step"))
        })
    });
    c.bench_function("planar_bimanual_step_no_tasks", |b| {
        b.iter(|| {
            let mut y = x.clone();
            black_box(sc.step(&mut y, t, false, &mut ws).expect("step"))
        })
    });
    let mut g = c.benchmark_group("whole");
    g.sample_size(10);
    g.bench_function("planar_bimanual_44s_1khz_with_tasks", |b| {
        b.iter(|| black_box(sc.run(true).expect("run")))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
