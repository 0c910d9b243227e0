//! Benchmarks of the Sec. 4.5 case study: one CLIK step with the three prioritised tasks
//! (target ≤ 20 µs) and the whole 44 s scenario at 1 kHz (target ≤ 1 s); one step of
//! scenario 2 (the DEXMART-like hand and a sphere, 3 hard fingers; target ≤ 30 µs).
//!
//! `cargo bench -p clik-scenarios --bench scenarios -- --warm-up-time 1 --measurement-time 2`

use std::hint::black_box;

use clik_scenarios::hand_object::{HandScenario, HandScenarioParams};
use clik_scenarios::planar_bimanual::{PlanarBimanual, PlanarBimanualParams, StepWorkspace};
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
    // Scenario 2: advance to t = 3.3 s (first rotation, joint-limit tasks engaged).
    let hs = HandScenario::new(HandScenarioParams::sphere(3)).expect("hand scenario");
    let mut hx = hs.initial_configuration().clone();
    let mut hws = hs.workspace();
    let hn = (3.3 / hs.clik.dt) as usize;
    for k in 0..hn {
        hs.step(&mut hx, k as f64 * hs.clik.dt, true, &mut hws)
            .expect("step");
    }
    let ht = hn as f64 * hs.clik.dt;
    c.bench_function("hand_sphere_3_fingers_step_with_tasks", |b| {
        b.iter(|| {
            let mut y = hx.clone();
            black_box(hs.step(&mut y, ht, true, &mut hws).expect("step"))
        })
    });
    let mut lp = HandScenarioParams::sphere(3);
    lp.clik.manipulability_gain = 0.0;
    let ls = HandScenario::new(lp).expect("hand scenario");
    let mut lws = ls.workspace();
    c.bench_function("hand_sphere_3_fingers_step_limit_tasks_only", |b| {
        b.iter(|| {
            let mut y = hx.clone();
            black_box(ls.step(&mut y, ht, true, &mut lws).expect("step"))
        })
    });
    c.bench_function("hand_sphere_3_fingers_step_no_tasks", |b| {
        b.iter(|| {
            let mut y = hx.clone();
            black_box(hs.step(&mut y, ht, false, &mut hws).expect("step"))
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
