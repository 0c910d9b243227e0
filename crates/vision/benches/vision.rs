//! Vision stage timings on the YCB mustard bottle, 13 views at 640×480:
//! rendering, silhouettes, centre triangulation, and hull membership of 1500 points.
//!
//! Run: `cargo bench -p vision --bench vision`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Camera, Point3, VisualHull};
use triangle_mesh::TriangleMesh;
use vision::{
    CameraModel, SceneParams, Shadow, SilhouetteHull, SilhouetteParams, StationParams,
    acquisition_stations, centroid_ray, extract_silhouette, render_views, triangulate_rays,
};

fn bench(c: &mut Criterion) {
    let path = repo_fixtures::fixture("third_party/ycb_006_mustard_bottle.obj");
    let mesh = TriangleMesh::load(&path).unwrap();
    let (lo, hi) = mesh.bounds();
    let center = nalgebra::center(&lo, &hi);
    let cameras: Vec<CameraModel> = acquisition_stations(&center, &StationParams::default())
        .unwrap()
        .iter()
        .map(|s| {
            CameraModel::pinhole(
                Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, s.camera_pose).unwrap(),
            )
        })
        .collect();
    let scene = SceneParams {
        shadow: Shadow::OnPlane {
            height: lo.z,
            darkening: 30.0,
        },
        ..SceneParams::default()
    };
    c.bench_function("render_13_views_640x480_ycb_bottle", |b| {
        b.iter(|| black_box(render_views(&mesh, &cameras, &scene).unwrap()))
    });
    let views = render_views(&mesh, &cameras, &scene).unwrap();
    let params = SilhouetteParams::default();
    c.bench_function("silhouettes_13_views_640x480", |b| {
        b.iter(|| {
            for (i, v) in views.iter().enumerate() {
                black_box(extract_silhouette(&v.image, i, &params).unwrap());
            }
        })
    });
    let sils: Vec<_> = views
        .iter()
        .enumerate()
        .map(|(i, v)| extract_silhouette(&v.image, i, &params).unwrap())
        .collect();
    c.bench_function("triangulate_centre_13_views", |b| {
        b.iter(|| {
            let rays: Vec<_> = cameras
                .iter()
                .zip(&sils)
                .map(|(cam, s)| centroid_ray(cam, s))
                .collect();
            black_box(triangulate_rays(&rays).unwrap())
        })
    });
    c.bench_function("hull_build_13_views_640x480", |b| {
        b.iter(|| black_box(SilhouetteHull::new(&cameras, black_box(&sils)).unwrap()))
    });
    let hull = SilhouetteHull::new(&cameras, &sils).unwrap();
    let points: Vec<Point3> = (0..1500)
        .map(|i| {
            let t = i as f64 / 1500.0;
            Point3::new(
                lo.x + (hi.x - lo.x) * (t * 7.3).fract(),
                lo.y + (hi.y - lo.y) * (t * 3.1).fract(),
                lo.z + (hi.z - lo.z) * t,
            )
        })
        .collect();
    let mut inside = vec![false; points.len()];
    c.bench_function("hull_membership_1500_points_13_views", |b| {
        b.iter(|| hull.contains_batch(black_box(&points), &mut inside))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
