//! The reconstruction of the YCB bottle from its 13 silhouettes, n_s = 1500, to equilibrium,
//! against the per-point ray-bisection lower bound on the same hull in the same run.
//!
//! Run: `cargo bench -p grasp-pipeline --bench reconstruction`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_pipeline::recon::{self, Observers, ReconParams, Reconstruction, Reticulum};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::vision::SilhouetteHull;
use grasp_pipeline::{VisualPreshapeParams, visual_preshape, wrapped_reconstruction};

fn bench(c: &mut Criterion) {
    let path = repo_fixtures::fixture("third_party/ycb_006_mustard_bottle.obj");
    let mesh = TriangleMesh::load(&path).unwrap();
    let (lo, _) = mesh.bounds();
    let pre = visual_preshape(&mesh, lo.z, &VisualPreshapeParams::default()).unwrap();
    let hull = SilhouetteHull::new(&pre.cameras, &pre.silhouettes).unwrap();
    // The same wrapping the pipeline applies.
    let params = ReconParams::default();
    let (_, factor) =
        wrapped_reconstruction(&pre.preshape.ellipsoid, pre.centroid.point, &hull, &params)
            .unwrap();
    let ellipsoid = pre.preshape.ellipsoid.scaled(factor).unwrap();
    let centroid = pre.centroid.point;
    let mut g = c.benchmark_group("recon_ycb_bottle_13_views_ns1500");
    g.bench_function("reticulum_to_equilibrium", |b| {
        b.iter(|| {
            let mut r = Reconstruction::new(&ellipsoid, centroid, &hull, params.clone()).unwrap();
            black_box(r.run(&hull, Observers::default()))
        })
    });
    let start = Reticulum::new(params.n_points)
        .unwrap()
        .initial_positions(&ellipsoid);
    g.bench_function("ray_bisection_lower_bound_0.1mm", |b| {
        b.iter(|| black_box(recon::bisect_to_hull(&start, &centroid, &hull, 1e-4).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
