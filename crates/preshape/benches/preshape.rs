//! Benchmark of the whole preshape stage (Sec. 3.2.3) on the thesis' 13-station setup: a
//! sphere of radius 5 cm at 0.6 m, 13 bounding-box cones and ~2000 silhouette boundary rays.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Ellipsoid, Point3};
use preshape::{PreshapeParams, preshape};
use std::hint::black_box;

fn bench_preshape(c: &mut Criterion) {
    let center = Point3::new(0.02, -0.01, 0.10);
    let sphere = Ellipsoid::sphere(center, 0.05).unwrap();
    let (views, rays) = common::ellipsoid_scene(&common::stations13(center, 0.6), &sphere, 154);
    let params = PreshapeParams::default();
    c.bench_function("preshape_13_views_2002_rays", |b| {
        b.iter(|| preshape(black_box(&views), black_box(&rays), &params).unwrap())
    });
}

criterion_group!(benches, bench_preshape);
criterion_main!(benches);
