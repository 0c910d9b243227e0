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

/// The hull is cut by the table plane (cameras above a table never see an object's
/// underside, so the silhouettes' hull reaches below it): no reconstructed point lies below
/// the table (beyond the boundary search's 0.01 mm), the bottom of the surface lies on it,
/// and the surface is closer to the object than on the uncut hull — on the YCB bottle the
/// Chamfer distance halves (measured 1.24 → 0.64 mm; the uncut surface reached 15 mm below
/// the table with 228 of its 1,523 points).
#[test]
fn the_reconstruction_stays_above_the_table_and_rests_on_it() {
    let sphere = TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.05), 0.05, 64, 128);
    let bottle = TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let mut koala = TriangleMesh::load(&fixture("third_party/koala_low_resolution.obj")).unwrap();
    koala.fit_size(0.15).unwrap();
    for (name, mesh, gain) in [
        ("sphere", sphere, 1.0),
        ("bottle", bottle, 0.7),
        ("koala", koala, 1.0),
    ] {
        let (lo, _) = mesh.bounds();
        let run = |table_height| {
            let p = VisualReconstructionParams {
                table_height,
                ..Default::default()
            };
            let r = visual_reconstruction(&mesh, lo.z, &p).unwrap();
            let chamfer = r.accuracy_against(&mesh, 10_000).unwrap().chamfer;
            (r, chamfer)
        };
        // The default cuts at the table the job knows; an infinitely low table does not cut.
        let (cut, c_cut) = run(None);
        let (_, c_open) = run(Some(f64::NEG_INFINITY));
        let heights: Vec<f64> = cut.surface.points.iter().map(|q| q.z - lo.z).collect();
        let lowest = heights.iter().copied().fold(f64::INFINITY, f64::min);
        let on_table = heights.iter().filter(|&&h| h.abs() < 1e-4).count();
        eprintln!(
            "{name}: Chamfer {:.3} mm cut, {:.3} mm uncut; lowest point {:.4} mm; {on_table} \
             points on the table",
            c_cut * 1e3,
            c_open * 1e3,
            lowest * 1e3
        );
        assert!(cut.info.converged, "{name}");
        assert!(lowest > -1e-5, "{name}: a point {lowest} m below the table");
        assert!(
            on_table >= 1,
            "{name}: the surface does not reach the table"
        );
        assert!(
            c_cut <= gain * c_open + 1e-5,
            "{name}: Chamfer {c_cut} cut against {c_open} uncut"
        );
    }
}
