//! The reconstruction through the real vision path: the accuracy bars of the thesis-level
//! bars (sphere ≤ 1 mm, YCB bottle ≤ 3 mm, koala at 15 cm ≤ 5 mm Chamfer) and determinism.

use grasp_pipeline::grasp_core::Point3;
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::{VisualReconstructionParams, visual_reconstruction};
use repo_fixtures::fixture;

fn chamfer_mm(mesh: &TriangleMesh) -> (f64, bool) {
    let (lo, _) = mesh.bounds();
    let r = visual_reconstruction(mesh, lo.z, &VisualReconstructionParams::default()).unwrap();
    let acc = r.accuracy_against(mesh, 10_000).unwrap();
    (acc.chamfer * 1e3, r.info.converged)
}

#[test]
fn the_reconstruction_reaches_the_accuracy_bars() {
    let sphere = TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.05), 0.05, 64, 128);
    let bottle = TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let mut koala = TriangleMesh::load(&fixture("third_party/koala_low_resolution.obj")).unwrap();
    koala.fit_size(0.15).unwrap();
    for (name, mesh, bar) in [
        ("sphere", sphere, 1.0),
        ("bottle", bottle, 3.0),
        ("koala", koala, 5.0),
    ] {
        let (c, converged) = chamfer_mm(&mesh);
        assert!(converged, "{name} did not converge");
        assert!(c <= bar, "{name}: Chamfer {c:.3} mm > {bar} mm");
    }
}

#[test]
fn the_reconstruction_is_deterministic() {
    let mesh = TriangleMesh::uv_sphere(Point3::new(0.01, 0.0, 0.04), 0.04, 32, 64);
    let p = VisualReconstructionParams::default();
    let a = visual_reconstruction(&mesh, 0.0, &p).unwrap();
    let b = visual_reconstruction(&mesh, 0.0, &p).unwrap();
    assert_eq!(a.surface.points, b.surface.points);
    assert_eq!(a.info.iterations, b.info.iterations);
}
