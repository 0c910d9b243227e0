//! Vision + preshape for 13 views at 640×480 of the YCB bottle, rendering excluded (the
//! design's ≤ 15 ms target), split into its parts in the same run.
//!
//! Run: `cargo bench -p grasp-pipeline --bench visual_preshape`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_pipeline::grasp_core::{Point3, Vector3};
use grasp_pipeline::preshape::{self, PreshapeParams, ViewCone};
use grasp_pipeline::vision::{self, SilhouetteParams, TriangleMesh};
use grasp_pipeline::{VisualPreshapeParams, visual_preshape};

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/third_party/ycb_006_mustard_bottle.obj");
    let mesh = TriangleMesh::load(&path).unwrap();
    let (lo, _) = mesh.bounds();
    let r = visual_preshape(&mesh, lo.z, &VisualPreshapeParams::default()).unwrap();
    let (cameras, views) = (&r.cameras, &r.views);
    let sp = SilhouetteParams::default();
    let pp = PreshapeParams::default();
    let run = || {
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
        let centre = vision::triangulate_rays(&rays).unwrap();
        let cones: Vec<ViewCone> = cameras
            .iter()
            .zip(&sils)
            .map(|(c, s)| {
                let (camera_center, corner_rays) = vision::bounding_box_rays(c, s, 1.5);
                ViewCone {
                    camera_center,
                    corner_rays,
                }
            })
            .collect();
        let boundary: Vec<(Point3, Vector3)> = cameras
            .iter()
            .zip(&sils)
            .flat_map(|(c, s)| vision::boundary_rays(c, s))
            .collect();
        (centre, preshape::preshape(&cones, &boundary, &pp).unwrap())
    };
    let mut g = c.benchmark_group("visual_preshape_13_views_640x480_ycb_bottle");
    g.bench_function("vision_plus_preshape", |b| b.iter(|| black_box(run())));
    g.bench_function("silhouettes", |b| {
        b.iter(|| {
            for (i, v) in views.iter().enumerate() {
                black_box(vision::extract_silhouette(&v.image, i, &sp).unwrap());
            }
        })
    });
    let sils = &r.silhouettes;
    g.bench_function("boundary_and_box_rays", |b| {
        b.iter(|| {
            for (c, s) in cameras.iter().zip(sils) {
                black_box(vision::boundary_rays(c, s));
                black_box(vision::bounding_box_rays(c, s, 1.5));
            }
        })
    });
    let cones: Vec<ViewCone> = cameras
        .iter()
        .zip(sils)
        .map(|(c, s)| {
            let (camera_center, corner_rays) = vision::bounding_box_rays(c, s, 1.5);
            ViewCone {
                camera_center,
                corner_rays,
            }
        })
        .collect();
    let boundary: Vec<(Point3, Vector3)> = cameras
        .iter()
        .zip(sils)
        .flat_map(|(c, s)| vision::boundary_rays(c, s))
        .collect();
    g.bench_function("preshape_only", |b| {
        b.iter(|| black_box(preshape::preshape(&cones, &boundary, &pp).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
