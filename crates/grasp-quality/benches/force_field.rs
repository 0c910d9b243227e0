//! Force-field and Mirtich–Canny benchmarks: one evaluation of eq. (3.2) for four
//! fingers into a reused buffer (target ≤ 2 µs), with and without a 4-point contour per
//! finger, and one discretised Mirtich–Canny evaluation of three contacts.

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Point3, Unit, Vector3};
use grasp_quality::{
    BarrierMagnitudes, ContourPoint, ForceFieldInput, ForceFieldOutput, ForceFieldParams,
    KinematicBarrier, MirtichCannyParams, NoBarrier, evaluate_force_field, evaluate_mirtich_canny,
    hyperbolic_barrier,
};

/// A slightly perturbed ring of `n` contacts on a 5 cm sphere, with radial normals.
fn grasp(n: usize) -> (Vec<Point3>, Vec<Unit<Vector3>>) {
    (0..n)
        .map(|i| {
            let lon = i as f64 * TAU / n as f64 + 0.05 * (i as f64).sin();
            let lat = 0.03 * (i as f64 + 1.0).cos();
            let d = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
            (Point3::from(d * 0.05), Unit::new_normalize(d))
        })
        .unzip()
}

/// A ground plane at z = −4.8 cm: collision barrier within 5 mm.
struct Ground;
impl KinematicBarrier for Ground {
    fn barrier(&self, _: usize, p: &Point3, _: &Unit<Vector3>) -> BarrierMagnitudes {
        BarrierMagnitudes {
            collision: hyperbolic_barrier(p.z + 0.048, 0.005, 1e-3),
            ..BarrierMagnitudes::ZERO
        }
    }
}

fn force_field(c: &mut Criterion) {
    let (p, v) = grasp(4);
    let params = ForceFieldParams::default();
    let mut out = ForceFieldOutput::with_fingers(4);
    let input = ForceFieldInput {
        positions: &p,
        normals: &v,
        center_of_mass: Point3::new(0.001, -0.002, 0.003),
        contours: &[],
    };
    let mut g = c.benchmark_group("force_field");
    g.bench_function("4_fingers", |b| {
        b.iter(|| {
            black_box(
                evaluate_force_field(&params, black_box(&input), &NoBarrier, &mut out).unwrap(),
            )
        })
    });
    let contour: Vec<Vec<ContourPoint>> = p
        .iter()
        .zip(&v)
        .map(|(q, n)| {
            (0..4)
                .map(|k| {
                    let a = k as f64 * TAU / 4.0;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0) * 0.004;
                    let d = d - n.into_inner() * d.dot(n);
                    (q + d, *n)
                })
                .collect()
        })
        .collect();
    let contours: Vec<&[ContourPoint]> = contour.iter().map(Vec::as_slice).collect();
    let input = ForceFieldInput {
        contours: &contours,
        ..input
    };
    g.bench_function("4_fingers_4_point_contours_ground_barrier", |b| {
        b.iter(|| {
            black_box(evaluate_force_field(&params, black_box(&input), &Ground, &mut out).unwrap())
        })
    });
    g.finish();
}

fn mirtich_canny(c: &mut Criterion) {
    let (p, v) = grasp(3);
    let params = MirtichCannyParams::default();
    c.bench_function("mirtich_canny/3_contacts", |b| {
        b.iter(|| black_box(evaluate_mirtich_canny(&params, black_box(&p), black_box(&v)).unwrap()))
    });
}

criterion_group!(benches, force_field, mirtich_canny);
criterion_main!(benches);
