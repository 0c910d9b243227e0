//! How the planners' cost grows (`docs/scaling.md`), on analytic ellipsoid grids
//! (`SurfaceGrid::ellipsoid`) with the DEXMART-like hand, one core:
//!
//! - `global_search_candidates`: the serial search (Sec. 3.6) for Q3 with 6, 12, 24 and 48
//!   plane directions (the candidates grow with them), 3 fingers, n_s = 1523;
//! - `local_planner`: the force field (eq. (3.2)) from a lopsided start to its rest point
//!   on one surface, 3, 4 and 5 fingers at n_s = 1523, and 3 fingers at n_s = 402 … 6086.
//!
//! Each case prints its size (candidates, moves, evaluations) once before it is timed.
//! Run: `cargo bench -p grasp-planner --bench scaling`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{GraspQualityIndex, Point3, SurfaceGrid, Vector3};
use grasp_planner::{
    GlobalPlannerParams, LocalPlanner, LocalPlannerParams, LocalRule, TableIndex, global_search,
};
use hand_model::{Hand, HandOptions};

const FINGERS: [&str; 5] = ["thumb", "index", "middle", "ring", "little"];

fn hand() -> Hand {
    Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap()
}

fn fingers(hand: &Hand, count: usize) -> Vec<usize> {
    let names: &[&str] = match count {
        3 => &["thumb", "index", "little"],
        4 => &["thumb", "index", "ring", "little"],
        _ => &FINGERS,
    };
    names
        .iter()
        .map(|n| hand.finger_index(n).unwrap())
        .collect()
}

/// An upright ellipsoid 6 × 5 × 7 cm about `c`, `n` parallels and meridians.
fn object(c: Point3, n: usize) -> SurfaceGrid {
    SurfaceGrid::ellipsoid(c, Vector3::new(0.03, 0.025, 0.035), n).unwrap()
}

/// Points on the object's equator at the given azimuths (degrees), the first lifted 1 cm:
/// a lopsided start for the force field.
fn start(c: Point3, count: usize) -> Vec<Point3> {
    (0..count)
        .map(|k| {
            let a = (25.0 + 300.0 * k as f64 / count as f64).to_radians();
            let lift = if k == 1 { 0.01 } else { 0.0 };
            c + Vector3::new(0.03 * a.cos(), 0.025 * a.sin(), lift)
        })
        .collect()
}

fn global(cr: &mut Criterion) {
    let hand = hand();
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = object(c, 39);
    let f = fingers(&hand, 3);
    let q3 = TableIndex::Epsilon;
    let indices: [&dyn GraspQualityIndex; 1] = [&q3];
    let mut g = cr.benchmark_group("global_search_candidates");
    g.sample_size(10);
    for directions in [6usize, 12, 24, 48] {
        let params = GlobalPlannerParams {
            plane_directions: directions,
            ..GlobalPlannerParams::default()
        };
        let info = global_search(&hand, &f, &grid, &indices, &params, &|_, _| {}).unwrap();
        eprintln!(
            "global search, {directions} plane directions: {} candidates, best Q3 {:.3}",
            info.candidates,
            info.best.first().map_or(f64::NAN, |b| b.value)
        );
        g.bench_function(format!("directions={directions}"), |b| {
            b.iter(|| {
                black_box(global_search(&hand, &f, &grid, &indices, &params, &|_, _| {}).unwrap())
            })
        });
    }
    g.finish();
}

fn local(cr: &mut Criterion) {
    let hand = hand();
    let c = Point3::new(0.0, 0.0, 0.1);
    let mut g = cr.benchmark_group("local_planner");
    g.sample_size(20);
    let cases = [(3usize, 39usize), (4, 39), (5, 39), (3, 20), (3, 78)];
    for (count, n) in cases {
        let grid = object(c, n);
        let f = fingers(&hand, count);
        let s = start(c, count);
        let run = || {
            let mut p =
                LocalPlanner::new(&hand, &f, &grid, &s, LocalPlannerParams::default()).unwrap();
            let info = p.optimise(&grid, LocalRule::ForceField).unwrap();
            (p, info)
        };
        let (_, info) = run();
        eprintln!(
            "local planner, {count} fingers, n_s = {}: {} moves, {} evaluations, reachable {}",
            grid.len(),
            info.moves,
            info.iterations,
            info.reachable
        );
        g.bench_function(format!("fingers={count}/n_s={}", grid.len()), |b| {
            b.iter(|| black_box(run()))
        });
    }
    g.finish();
}

criterion_group!(benches, global, local);
criterion_main!(benches);
