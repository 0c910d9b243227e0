//! Benchmarks of the Sec. 4.5 case study: one CLIK step with the three prioritised tasks
//! (target ≤ 20 µs) and the whole 44 s scenario at 1 kHz (target ≤ 1 s); one step of
//! scenario 2 (the DEXMART-like hand and a sphere, 3 hard fingers; target ≤ 30 µs); the same
//! step of a held grasp on quadric patches fitted to a sampled sphere (a reconstructed
//! surface's charts) beside it, and that held grasp's whole 6.6 s motion (a translation and
//! two 20° turns) at 1 kHz, observation included; one step with the tasks against the
//! hand's size (3, 4 and 5 fingers on the sphere, group `hand_step_vs_fingers`).
//!
//! `cargo bench -p clik-scenarios --bench scenarios -- --warm-up-time 1 --measurement-time 2`

use std::hint::black_box;

use clik_scenarios::hand_object::{
    HandScenario, HandScenarioParams, HandStepWorkspace, ObjectMotion,
};
use clik_scenarios::held_grasp::{HeldContact, HeldGrasp, HeldGraspParams};
use clik_scenarios::planar_bimanual::{PlanarBimanual, PlanarBimanualParams, StepWorkspace};
use clik_scenarios::sliding_contact::{ContactChart, PatchAtlas, Sliding};
use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Point3, SurfaceGrid, Unit, Vector3};
use hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};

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
    let (hx, mut hws, hn) = advanced(&hs, 3.3);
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
    // A whole step against the hand's size: 3 to 5 fingers on the sphere (the variables
    // are the hand's joints plus each hard finger's contact angle), with the tasks, at
    // t = 0.5 s of the default motion (`docs/scaling.md`).
    let mut sg = c.benchmark_group("hand_step_vs_fingers");
    for count in [3usize, 4, 5] {
        let sc = HandScenario::new(HandScenarioParams::sphere(count)).expect("hand scenario");
        let (x, mut ws, steps) = advanced(&sc, 0.5);
        let t = steps as f64 * sc.clik.dt;
        eprintln!("{count} fingers: {} variables", sc.n_variables());
        sg.bench_function(
            format!("fingers={count}/variables={}", sc.n_variables()),
            |b| {
                b.iter(|| {
                    let mut y = x.clone();
                    black_box(sc.step(&mut y, t, true, &mut ws).expect("step"))
                })
            },
        );
    }
    sg.finish();
    // The same grasp held on quadric patches of a 1500-point sampled sphere (the charts of a
    // reconstructed surface), the same motion: one step at the same state, side by side.
    let params = HandScenarioParams::sphere(3);
    let held = held_on_patches(&hs, &params, &params.motion(), None);
    let mut px = held.initial_configuration().clone();
    let mut pws = held.workspace();
    for k in 0..hn {
        held.step(&mut px, k as f64 * held.clik.dt, true, &mut pws)
            .expect("step");
    }
    c.bench_function("held_sphere_patches_3_fingers_step_with_tasks", |b| {
        b.iter(|| {
            let mut y = px.clone();
            black_box(held.step(&mut y, ht, true, &mut pws).expect("step"))
        })
    });
    // The same with sliding contacts (every contact variable passive, the sliding-contact
    // tasks, weighted inverses, patch re-fits).
    let sliding = held_on_patches(&hs, &params, &params.motion(), Some(Sliding::default()));
    let mut sx = sliding.initial_configuration().clone();
    let mut sws = sliding.workspace();
    for k in 0..hn {
        sliding
            .step(&mut sx, k as f64 * sliding.clik.dt, true, &mut sws)
            .expect("step");
    }
    // Every timed step starts from the same state and workspace: none may re-fit a patch
    // (which would change the workspace's charts for the next).
    let probe = sliding
        .step(&mut sx.clone(), ht, true, &mut sws.clone())
        .expect("step");
    assert!(probe.refits.is_empty(), "the timed step re-fits a patch");
    c.bench_function("held_sphere_patches_3_sliding_step_with_tasks", |b| {
        b.iter(|| {
            let mut y = sx.clone();
            black_box(sliding.step(&mut y, ht, true, &mut sws).expect("step"))
        })
    });
    let mut g = c.benchmark_group("whole");
    g.sample_size(10);
    g.bench_function("planar_bimanual_44s_1khz_with_tasks", |b| {
        b.iter(|| black_box(sc.run(true).expect("run")))
    });
    g.bench_function("held_sphere_patches_translate_and_turn_6_6s_1khz", |b| {
        b.iter(|| black_box(held.run(true).expect("run")))
    });
    g.finish();
}

/// `reference`'s grasp held on quadric patches fitted to 1500 points sampled on its sphere
/// (Fibonacci lattice, radial normals), moving along `motion`.
/// The scenario's state after the steps with the tasks up to `until` (s), its workspace,
/// and the number of steps taken.
fn advanced(sc: &HandScenario, until: f64) -> (nalgebra::DVector<f64>, HandStepWorkspace, usize) {
    let mut x = sc.initial_configuration().clone();
    let mut ws = sc.workspace();
    let steps = (until / sc.clik.dt) as usize;
    for k in 0..steps {
        sc.step(&mut x, k as f64 * sc.clik.dt, true, &mut ws)
            .expect("step");
    }
    (x, ws, steps)
}

fn held_on_patches(
    reference: &HandScenario,
    params: &HandScenarioParams,
    motion: &ObjectMotion,
    sliding: Option<Sliding>,
) -> HandScenario {
    let n = 1500;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let normals: Vec<Unit<Vector3>> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            Unit::new_normalize(Vector3::new(r * a.cos(), r * a.sin(), z))
        })
        .collect();
    let points = normals
        .iter()
        .map(|u| Point3::from(u.into_inner() * 0.025))
        .collect();
    let grid = SurfaceGrid::new(points, normals, vec![Vec::new(); n]).expect("grid");
    let atlas = PatchAtlas::new(std::sync::Arc::new(grid));
    let hand = Hand::from_urdf_str(DEXMART_LIKE_URDF, &HandOptions::default()).expect("hand");
    let object = reference.initial_object_pose();
    let contacts = params
        .fingers
        .iter()
        .zip(reference.finger_indices())
        .map(|(name, f)| {
            let tip = hand
                .fingertip_pose(f, reference.hand_configuration())
                .expect("tip");
            let at = object.inverse_transform_point(&Point3::from(tip.translation.vector));
            HeldContact {
                finger: name.clone(),
                chart: ContactChart::Patch {
                    patch: atlas.fit(&at).expect("patch"),
                    atlas: atlas.clone(),
                },
                contact: None,
                sliding,
            }
        })
        .collect();
    let held = HeldGrasp {
        q: reference.hand_configuration().to_vec(),
        object_pose: object,
        contacts,
    };
    let p = HeldGraspParams {
        clik: params.clik.clone(),
        ..HeldGraspParams::default()
    };
    HandScenario::holding(hand, held, motion, &p)
        .expect("held grasp")
        .0
}

criterion_group!(benches, bench);
criterion_main!(benches);
