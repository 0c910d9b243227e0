//! How the quality measures' cost grows (docs/scaling.md): Q1 + Q2, Q3 (pruned nearest-facet
//! search) and exact force closure of hard-finger grasps, against the number of contacts
//! (3 … 20, 8 cone edges) and the number of cone edges (4 … 64, 4 contacts).
//!
//! Contacts: 3 on the equator 120° apart, else a Fibonacci lattice on a 5 cm sphere; normals
//! towards the centre, μ = 0.5 (every grasp measured is force closure).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_core::{Contact, ContactModel, Point3, Vector3};
use grasp_quality::{
    GraspGeometry, QualityWorkspace, WrenchSpace, ferrari_canny, force_closure, li_sastry_measures,
};

fn sphere_grasp(n: usize) -> Vec<Contact> {
    let model = ContactModel::HardFinger { friction: 0.5 };
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let d = if n == 3 {
                let a = std::f64::consts::TAU * i as f64 / 3.0;
                Vector3::new(a.cos(), a.sin(), 0.0)
            } else {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = golden * i as f64;
                Vector3::new(r * a.cos(), r * a.sin(), z)
            };
            Contact::new(Point3::from(d * 0.05), -d, model).expect("contact")
        })
        .collect()
}

fn measure(
    c: &mut Criterion,
    group: &str,
    cases: &[(usize, usize)],
    label: fn(usize, usize) -> String,
) {
    let mut g = c.benchmark_group(group);
    let mut ws = QualityWorkspace::new();
    for &(n, edges) in cases {
        let contacts = sphere_grasp(n);
        let geometry =
            GraspGeometry::new(&contacts, Point3::origin(), None, None, None).expect("geometry");
        let space = WrenchSpace {
            cone_edges: edges,
            ..WrenchSpace::default()
        };
        let q3 = ferrari_canny(&contacts, &geometry, &space, &mut ws).expect("q3");
        assert!(
            q3.epsilon > 0.0,
            "{n} contacts, {edges} edges: not force closure"
        );
        let id = label(n, edges);
        g.bench_function(BenchmarkId::new("q1_q2", &id), |b| {
            b.iter(|| {
                black_box(
                    li_sastry_measures(black_box(&contacts), &geometry, None, &mut ws).expect("q1"),
                )
            })
        });
        g.bench_function(BenchmarkId::new("q3", &id), |b| {
            b.iter(|| {
                black_box(
                    ferrari_canny(black_box(&contacts), &geometry, &space, &mut ws).expect("q3"),
                )
            })
        });
        g.bench_function(BenchmarkId::new("force_closure", &id), |b| {
            b.iter(|| {
                black_box(
                    force_closure(black_box(&contacts), &geometry, None, edges, &mut ws)
                        .expect("fc"),
                )
            })
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let contacts: Vec<(usize, usize)> = [3, 4, 6, 10, 20].iter().map(|&n| (n, 8)).collect();
    measure(c, "contacts_8_edges", &contacts, |n, _| format!("{n}"));
    let edges: Vec<(usize, usize)> = [4, 8, 16, 32, 64].iter().map(|&m| (4, m)).collect();
    measure(c, "edges_4_contacts", &edges, |_, m| format!("{m}"));
}

criterion_group!(benches, bench);
criterion_main!(benches);
