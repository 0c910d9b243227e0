//! `grasp reconstruct` end to end: the surface files, the report's numbers and the pictures.

use std::process::Command;

use repo_fixtures::fixture;
use serde_json::Value;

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
            "--view-count",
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
            "--view-count",
            "2",
        ])
        .output()
        .unwrap();
    assert!(
        !bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("at least 3 views")
    );
}

/// From photos (the committed photo set, no mesh): the surface and pictures are written,
/// and the report says there is no ground truth instead of reporting accuracy.
#[test]
fn reconstruct_from_photos_reports_no_accuracy() {
    let dir = std::env::temp_dir().join(format!("grasp_recon_photos_{}", std::process::id()));
    let views = fixture("views/ycb_mustard_bottle/cameras.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(["reconstruct", "--views", views.to_str().unwrap()])
        .args(["--out", dir.to_str().unwrap(), "--points", "800"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(v["views"], 13);
    assert_eq!(v["converged"], true);
    for key in ["chamfer_mm", "hausdorff_mm", "visual_hull"] {
        assert!(v[key].is_null(), "{key}: {}", v[key]);
    }
    assert!(
        v["accuracy_sampling"]
            .as_str()
            .unwrap()
            .starts_with("no ground truth")
    );
    // The surface stands on the table at z = 0 around the bottle's axis (about 19 cm tall).
    let c = &v["centroid"];
    let z = c[2].as_f64().unwrap();
    assert!(z > 0.05 && z < 0.14, "{c}");
    let ply = std::fs::read_to_string(dir.join("surface.ply")).unwrap();
    assert!(ply.starts_with("ply"));
    assert!(!v["pictures"].as_array().unwrap().is_empty());
    for p in v["pictures"].as_array().unwrap() {
        assert!(dir.join(p.as_str().unwrap()).is_file(), "{p}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
