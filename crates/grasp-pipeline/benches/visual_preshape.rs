//! Vision + preshape for 13 views at 640×480 of the YCB bottle, rendering excluded (the
//! design's ≤ 15 ms target), split into its parts in the same run.
//!
//! Run: `cargo bench -p grasp-pipeline --bench visual_preshape`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::vision::{self, SilhouetteParams};
use grasp_pipeline::{VisualPreshapeParams, preshape_from_silhouettes, visual_preshape};

fn bench(c: &mut Criterion) {
    let path = repo_fixtures::fixture("third_party/ycb_006_mustard_bottle.obj");
    let mesh = TriangleMesh::load(&path).unwrap();
    let (lo, _) = mesh.bounds();
    let r = visual_preshape(&mesh, lo.z, &VisualPreshapeParams::default()).unwrap();
    let (cameras, views) = (&r.cameras, &r.views);
    let sp = SilhouetteParams::default();
    let params = VisualPreshapeParams::default();
    let mut g = c.benchmark_group("visual_preshape_13_views_640x480_ycb_bottle");
    g.bench_function("vision_plus_preshape", |b| {
        b.iter(|| {
            let sils: Vec<_> = views
                .iter()
                .enumerate()
                .map(|(i, v)| vision::extract_silhouette(&v.image, i, &sp).unwrap())
                .collect();
            let rays: Vec<_> = cameras
                .iter()
                .zip(&sils)
                .map(|(c, s)| vision::centroid_ray(c, s))
                .collect();
            black_box(vision::triangulate_rays(&rays).unwrap());
            black_box(preshape_from_silhouettes(cameras, &sils, &params).unwrap())
        })
    });
    g.bench_function("silhouettes", |b| {
        b.iter(|| {
            for (i, v) in views.iter().enumerate() {
                black_box(vision::extract_silhouette(&v.image, i, &sp).unwrap());
            }
        })
    });
    g.bench_function("preshape_from_silhouettes", |b| {
        b.iter(|| black_box(preshape_from_silhouettes(cameras, &r.silhouettes, &params).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
