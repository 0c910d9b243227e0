//! grasp-quality benchmarks (docs/conventions.md, Performance targets): Q1/Q2 for 4 contacts (target ≤ 1 µs), Q3 for
//! 4 contacts × 8 cone edges in 6-D (target ≤ 50 µs; pruned nearest-facet search, and the
//! full hull for reference), force closure LP, and batch JSON Lines
//! throughput (grasps/s).

use grasp_quality::WrenchSpace;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use grasp_core::{Contact, ContactModel, Point3, Vector3};
use grasp_quality::{
    GraspGeometry, QualityMeasures, QualityWorkspace, evaluate_batch, evaluate_batch_measures,
    ferrari_canny, ferrari_canny_full_hull, force_closure, force_closure_lp, li_sastry_measures,
};

fn four_contacts() -> Vec<Contact> {
    let model = ContactModel::HardFinger { friction: 0.5 };
    let pts = [
        ([0.05, 0.0, 0.01], [1.0, 0.1, 0.0]),
        ([-0.05, 0.01, 0.0], [-1.0, 0.0, 0.1]),
        ([0.0, 0.05, -0.01], [0.1, 1.0, 0.0]),
        ([0.01, -0.04, 0.03], [0.0, -0.8, 0.6]),
    ];
    pts.iter()
        .map(|(p, n)| Contact::new(Point3::from(*p), Vector3::from(*n), model).unwrap())
        .collect()
}

fn classic(c: &mut Criterion) {
    let contacts = four_contacts();
    let g = GraspGeometry::new(&contacts, Point3::origin(), None, None, None).unwrap();
    let mut ws = QualityWorkspace::new();
    let mut grp = c.benchmark_group("quality_4_contacts");
    grp.bench_function("q1_q2", |b| {
        b.iter(|| black_box(li_sastry_measures(black_box(&contacts), &g, None, &mut ws).unwrap()))
    });
    grp.bench_function("q3_6d_8_edges", |b| {
        b.iter(|| {
            black_box(
                ferrari_canny(black_box(&contacts), &g, &WrenchSpace::default(), &mut ws).unwrap(),
            )
        })
    });
    grp.bench_function("q3_6d_8_edges_full_hull", |b| {
        b.iter(|| {
            black_box(
                ferrari_canny_full_hull(black_box(&contacts), &g, &WrenchSpace::default(), &mut ws)
                    .unwrap(),
            )
        })
    });
    grp.bench_function("force_closure_lp_8_edges", |b| {
        b.iter(|| black_box(force_closure_lp(black_box(&contacts), &g, None, 8, &mut ws).unwrap()))
    });
    grp.bench_function("force_closure_hull_8_edges", |b| {
        b.iter(|| black_box(force_closure(black_box(&contacts), &g, None, 8, &mut ws).unwrap()))
    });
    grp.finish();
}

fn batch(c: &mut Criterion) {
    let contacts = four_contacts();
    let line = {
        let cs: Vec<String> = contacts
            .iter()
            .map(|c| {
                format!(
                    r#"{{"position":[{},{},{}],"normal":[{},{},{}]}}"#,
                    c.position.x, c.position.y, c.position.z, c.normal.x, c.normal.y, c.normal.z
                )
            })
            .collect();
        format!(
            r#"{{"contacts":[{}],"contact_model":"hard_finger","friction":0.5}}"#,
            cs.join(",")
        )
    };
    let n = 2000;
    let input = format!("{line}\n").repeat(n);
    let mut grp = c.benchmark_group("quality_batch");
    grp.throughput(Throughput::Elements(n as u64));
    grp.sample_size(10);
    grp.bench_function("jsonl_2000_grasps", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(n * 200);
            let s = evaluate_batch(input.as_bytes(), &mut out).unwrap();
            assert_eq!(s.ok, n);
            black_box(out.len())
        })
    });
    // The dataset selection: Q1–Q3 and force closure, no GWS volume (no whole hull).
    let measures: QualityMeasures = "q1,q2,q3,force_closure".parse().unwrap();
    grp.bench_function("jsonl_2000_grasps_q1_q2_q3_closure", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(n * 200);
            let s = evaluate_batch_measures(input.as_bytes(), &mut out, measures).unwrap();
            assert_eq!(s.ok, n);
            black_box(out.len())
        })
    });
    grp.finish();
}

criterion_group!(benches, classic, batch);
criterion_main!(benches);
