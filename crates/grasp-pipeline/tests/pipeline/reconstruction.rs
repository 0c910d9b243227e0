//! The reconstruction through the real vision path: the accuracy bars of the thesis-level
//! issue (sphere ≤ 1 mm, YCB bottle ≤ 3 mm, koala at 15 cm ≤ 5 mm Chamfer), the CLI's files,
//! and determinism.

use std::path::PathBuf;
use std::process::Command;

use grasp_pipeline::grasp_core::Point3;
use grasp_pipeline::vision::TriangleMesh;
use grasp_pipeline::{VisualReconstructionParams, visual_reconstruction};
use serde_json::Value;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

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

#[test]
fn reconstruct_writes_the_surface_report_and_pictures() {
    let dir = std::env::temp_dir().join(format!("grasp_recon_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args([
            "reconstruct",
            "--object",
            fixture("third_party/ycb_006_mustard_bottle.obj")
                .to_str()
                .unwrap(),
        ])
        .args([
            "--out",
            dir.to_str().unwrap(),
            "--points",
            "1000",
            "--views",
            "9",
            "--hull-voxel",
            "0.002",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(v["requested_points"], 1000);
    assert_eq!(v["points"], 1026, "31² + 2: the real count is reported");
    assert_eq!(v["views"], 9);
    assert_eq!(v["converged"], true);
    for key in ["iterations", "chamfer_mm", "hausdorff_mm"] {
        assert!(v[key].as_f64().is_some(), "{key}");
    }
    for key in ["vision", "preshape", "recon", "total"] {
        assert!(
            v["timing_ms"][key].as_f64().unwrap() > 0.0,
            "timing_ms.{key}"
        );
    }
    // The visual hull bounds what any silhouette method can reach; recon sits on it.
    let hull = &v["visual_hull"];
    assert!(hull["recon_vs_hull_chamfer_mm"].as_f64().unwrap() < 2.0);
    let ply = std::fs::read_to_string(dir.join("surface.ply")).unwrap();
    assert!(ply.starts_with("ply") && ply.contains("element vertex 1026"));
    let obj = std::fs::read_to_string(dir.join("surface.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), 1026);
    let pics = v["pictures"].as_array().unwrap();
    assert!(pics.len() >= 2);
    for p in pics {
        assert!(image::open(dir.join(p.as_str().unwrap())).is_ok());
    }
    std::fs::remove_dir_all(&dir).ok();
    let bad = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args([
            "reconstruct",
            "--object",
            "x.obj",
            "--out",
            "/tmp/y",
            "--views",
            "2",
        ])
        .output()
        .unwrap();
    assert!(
        !bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("at least 3 views")
    );
}
