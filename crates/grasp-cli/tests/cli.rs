//! End-to-end tests of the `grasp` binary.

use std::process::Command;

use repo_fixtures::fixture_arg as fixture;
use serde_json::Value;

fn grasp(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(args)
        .output()
        .expect("run grasp");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn hand_json_has_the_contract_fields_and_true_values() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let qfile = dir.join("q.json");
    std::fs::write(&qfile, r#"{"index_mcp": 0.5, "index_pip": 0.25}"#).unwrap();
    let (ok, stdout, stderr) = grasp(&[
        "hand",
        "--urdf",
        &repo_fixtures::bundled_hand("dexmart_like.urdf")
            .display()
            .to_string(),
        "--q",
        qfile.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let fingers = v["fingers"].as_array().unwrap();
    assert_eq!(fingers.len(), 5);
    let index = fingers.iter().find(|f| f["name"] == "index").unwrap();
    assert_eq!(
        index["joints"],
        serde_json::json!(["index_abd", "index_mcp", "index_pip", "index_dip"])
    );
    assert_eq!(index["q"], serde_json::json!([0.0, 0.5, 0.25, 0.0]));
    assert!((index["lower"][1].as_f64().unwrap() + 5f64.to_radians()).abs() < 1e-8);
    assert!((index["upper"][3].as_f64().unwrap() - 45f64.to_radians()).abs() < 1e-8);
    // Tip position: knuckle (0.027, 0.045, 0) rotated by the base yaw; planar flexion by hand.
    let (l0, l1, l2, l3) = (0.018, 0.038, 0.028, 0.0285);
    let (a1, a2) = (0.5f64, 0.75f64);
    let along = l0 + l1 * a1.cos() + (l2 + l3) * a2.cos();
    let up = l1 * a1.sin() + (l2 + l3) * a2.sin();
    let yaw = -0.08f64;
    let expect = [0.027 - along * yaw.sin(), 0.045 + along * yaw.cos(), up];
    let p = index["tip_position"].as_array().unwrap();
    for k in 0..3 {
        assert!(
            (p[k].as_f64().unwrap() - expect[k]).abs() < 1e-12,
            "{p:?} vs {expect:?}"
        );
    }
    let jac = index["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6);
    assert!(jac.iter().all(|row| row.as_array().unwrap().len() == 4));
    let rot = index["tip_rotation"].as_array().unwrap();
    assert_eq!(rot.len(), 3);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hand_defaults_to_the_bundled_hand_and_reads_real_files() {
    let (ok, stdout, _) = grasp(&["hand", "--mid"]);
    assert!(ok);
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["name"], "dexmart_like");
    assert_eq!(v["dof"], 20);
    let (ok, stdout, stderr) = grasp(&[
        "hand",
        "--urdf",
        &fixture("third_party/schunk_svh_hand_right.urdf"),
        "--zero",
    ]);
    assert!(ok, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["actuated_dof"], 9);
    assert!(
        !v["warnings"].as_array().unwrap().is_empty(),
        "missing meshes are reported"
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let (ok, stdout, stderr) = grasp(&["hand", "--urdf", "/no/such.urdf"]);
    assert!(!ok && stdout.is_empty());
    assert!(stderr.contains("cannot read /no/such.urdf"), "{stderr}");
    let dir = std::env::temp_dir().join(format!("grasp_cli_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let qfile = dir.join("q.json");
    std::fs::write(&qfile, r#"{"no_such_joint": 1.0}"#).unwrap();
    let (ok, _, stderr) = grasp(&["hand", "--q", qfile.to_str().unwrap()]);
    assert!(
        !ok && stderr.contains("unknown joint `no_such_joint`"),
        "{stderr}"
    );
    std::fs::write(&qfile, "not json").unwrap();
    let (ok, _, stderr) = grasp(&["hand", "--q", qfile.to_str().unwrap()]);
    assert!(!ok && stderr.contains("invalid JSON"), "{stderr}");
    let (ok, _, _) = grasp(&["hand", "--mid", "--zero"]);
    assert!(!ok, "conflicting flags are rejected");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn views_writes_pictures_and_the_preshape_json() {
    let dir = std::env::temp_dir().join(format!("grasp_views_{}", std::process::id()));
    let (ok, stdout, stderr) = grasp(&[
        "views",
        "--object",
        &fixture("third_party/ycb_006_mustard_bottle.obj"),
        "--out",
        dir.to_str().unwrap(),
        "--fingers",
        "4",
        "--save-views",
        dir.join("photos").to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["views"], 13);
    // The photo set loads back: 13 views with their cameras, the same intrinsics.
    let photos = grasp_pipeline::vision::load_views(&dir.join("photos/cameras.toml")).unwrap();
    assert_eq!(photos.len(), 13);
    assert!(dir.join("photos/camera_info.yaml").is_file());
    for p in &photos {
        assert_eq!((p.image.width(), p.image.height()), (640, 480));
        assert_eq!(p.camera.pinhole.fx, 525.0);
        assert!(
            p.camera.center().z > 0.1,
            "cameras above the table at z = 0"
        );
    }
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("preshape.json")).unwrap()).unwrap();
    for key in [
        "centroid",
        "ellipsoid",
        "enlargement",
        "polyhedron_vertices",
        "timing_ms",
        "initial_grasp",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["ellipsoid"]["axes"].as_array().unwrap().len(), 3);
    assert_eq!(v["initial_grasp"].as_array().unwrap().len(), 4);
    assert_eq!(v["ground_truth"]["mesh_vertices_inside_ellipsoid"], 1.0);
    // The bottle stands upright: its major axis is (nearly) vertical.
    let axes = &v["ellipsoid"]["axes"];
    let major_z = axes[2][0].as_f64().unwrap().abs();
    assert!(major_z > 0.95, "major axis z component {major_z}");
    for i in 0..13 {
        for kind in ["view", "silhouette", "ellipsoid"] {
            let p = dir.join(format!("{kind}_{i:02}.png"));
            let img = image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert_eq!((img.width(), img.height()), (640, 480));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    let (ok, _, stderr) = grasp(&["views", "--object", "/no/such.obj", "--out", "/tmp/x"]);
    assert!(!ok && stderr.contains("/no/such.obj"), "{stderr}");
}

#[test]
fn plan_with_an_index_rule_writes_a_reachable_grasp_and_rejects_unknown_rules() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_plan_{}", std::process::id()));
    let object = fixture("third_party/ycb_006_mustard_bottle.obj");
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = grasp(&[
        "plan",
        "--object",
        &object,
        "--fingers",
        "4",
        "--rule",
        "q3",
        "--feed",
        "lock-step",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("grasp.json")).unwrap()).unwrap();
    assert_eq!(report, written);
    assert_eq!(written["reachable"], Value::Bool(true));
    assert_eq!(written["contacts"].as_array().unwrap().len(), 4);
    // Only the force field's rest point is refined below the grid.
    assert!(written["sub_grid"].is_null(), "{}", written["sub_grid"]);
    // Steepest ascent on the planar epsilon, its wider final pass and the iterated local
    // search end well inside force closure, within 10 % of what the global search finds on
    // this bottle with 4 fingers or above it (0.616, Table 3.1 in docs/bench.md: the global
    // search only sees planes through the centre of mass at 24 directions; measured 0.698),
    // and below √(1 + μ²) ≈ 1.118, the largest force of a primitive wrench (ε is the
    // distance to the hull of those wrenches).
    let q3 = written["quality"]["q3_epsilon"].as_f64().unwrap();
    assert!(q3 > 0.9 * 0.616 && q3 < 1.118, "{q3}");
    // The iterated local search ran and its report is in grasp.json.
    let search = &written["iterated_search"];
    assert!(search["rounds"].as_u64().unwrap() >= 1, "{search}");
    let (from, to) = (
        search["initial_value"].as_f64().unwrap(),
        search["value"].as_f64().unwrap(),
    );
    assert!(to >= from, "{search}");
    // scene.glb: a valid glTF 2.0 binary with the grasp's nodes, one contact per finger.
    let glb = std::fs::read(dir.join("scene.glb")).unwrap();
    let doc = gltf::Gltf::from_slice(&glb).unwrap();
    let names: Vec<String> = doc
        .nodes()
        .filter_map(|n| n.name().map(str::to_string))
        .collect();
    for finger in written["fingers"].as_array().unwrap() {
        let finger = finger.as_str().unwrap();
        assert!(names.contains(&format!("contact_{finger}")), "{names:?}");
        assert!(names.contains(&format!("path_{finger}")), "{names:?}");
    }
    assert!(names.iter().any(|n| n == "surface") && names.iter().any(|n| n == "hand"));
    let (ok, _, stderr) = grasp(&["plan", "--object", &object, "--rule", "bogus", "--out", out]);
    assert!(
        !ok && stderr.contains("invalid value 'bogus' for '--rule")
            && stderr.contains("force-field, mirtich-canny, q1, q2, q3"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Four frictionless contacts on a box in 3-D can never be force closure (it needs seven):
/// `grasp quality` answers with the full report, `force_closure: false` and Q3 = 0 — alone
/// and as a `--batch` line beside the planar equilateral grasp, in input order.
#[test]
fn quality_reports_a_grasp_that_is_not_force_closure() {
    let boxed = fixture("quality/box_four_frictionless.json");
    let (ok, stdout, stderr) = grasp(&["quality", "--input", &boxed]);
    assert!(ok, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["force_closure"], Value::Bool(false));
    assert_eq!(report["q3_epsilon"].as_f64(), Some(0.0));
    assert!(report["q1_min_singular_value"].as_f64().unwrap() == 0.0);

    let dir = std::env::temp_dir().join(format!("grasp_cli_quality_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lines = dir.join("batch.jsonl");
    let one_line = |p: &str| {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        v.to_string()
    };
    let equilateral = fixture("quality/planar_equilateral.json");
    std::fs::write(
        &lines,
        format!("{}\n{}\n", one_line(&boxed), one_line(&equilateral)),
    )
    .unwrap();
    let (ok, stdout, stderr) = grasp(&["quality", "--batch", "--input", lines.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let rows: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["force_closure"], Value::Bool(false));
    assert_eq!(rows[1]["force_closure"], Value::Bool(true));
    assert!((rows[1]["q3_epsilon"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--measures`: the report holds exactly the fields named, with the full report's values,
/// in a single request and in a batch; an unknown name is refused with the list of names
/// before anything is read.
#[test]
fn quality_measures_select_the_reports_fields() {
    let equilateral = fixture("quality/planar_equilateral.json");
    let (ok, stdout, stderr) = grasp(&["quality", "--input", &equilateral]);
    assert!(ok, "{stderr}");
    let full: Value = serde_json::from_str(&stdout).unwrap();
    let (ok, stdout, stderr) = grasp(&[
        "quality",
        "--input",
        &equilateral,
        "--measures",
        "q3,force_closure",
    ]);
    assert!(ok, "{stderr}");
    let part: Value = serde_json::from_str(&stdout).unwrap();
    let keys: Vec<&String> = part.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["force_closure", "q3_epsilon"]); // (`Value` sorts its keys)
    assert_eq!(part["q3_epsilon"], full["q3_epsilon"]);
    assert!((part["q3_epsilon"].as_f64().unwrap() - 0.5).abs() < 1e-9);

    let dir = std::env::temp_dir().join(format!("grasp_cli_measures_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lines = dir.join("batch.jsonl");
    std::fs::write(
        &lines,
        format!(
            "{full_line}\n{full_line}\n",
            full_line = {
                let v: Value =
                    serde_json::from_str(&std::fs::read_to_string(&equilateral).unwrap()).unwrap();
                v.to_string()
            }
        ),
    )
    .unwrap();
    let lines = lines.to_str().unwrap();
    let (ok, stdout, stderr) = grasp(&[
        "quality",
        "--batch",
        "--input",
        lines,
        "--measures",
        "q1,q2",
    ]);
    assert!(ok, "{stderr}");
    for line in stdout.lines() {
        let v: Value = serde_json::from_str(line).unwrap();
        assert_eq!(v.as_object().unwrap().len(), 2, "{line}");
        assert_eq!(v["q1_min_singular_value"], full["q1_min_singular_value"]);
        assert_eq!(v["q2_ellipsoid_volume"], full["q2_ellipsoid_volume"]);
    }
    let (ok, _, stderr) = grasp(&[
        "quality",
        "--batch",
        "--input",
        lines,
        "--measures",
        "q1,volume",
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("unknown measure \"volume\"") && stderr.contains("gws_volume"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// An object the hand cannot grasp (a 14 cm cube: no palm placement reaches it with 3
/// fingers): exit 3, one line on stderr, `grasp.json` with `status: failed` and its reason.
#[test]
fn plan_on_an_ungraspable_object_exits_3_with_a_failed_status() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_fail_{}", std::process::id()));
    let cube = fixture("third_party/cube.obj");
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(["plan", "--object", &cube, "--fit-size", "0.14", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("failed: no accepted grasp"), "{stderr}");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("grasp.json")).unwrap()).unwrap();
    assert_eq!(written["status"], "failed");
    assert_eq!(written["reasons"][0]["code"], "no_grasp_planned");
    assert!(
        written["reasons"][0]["message"]
            .as_str()
            .unwrap()
            .contains("no reachable configuration")
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The checks before the work: each fails at once (exit 2, nothing rendered or written)
/// with a message that names the fix.
#[test]
fn plan_checks_its_input_before_the_work() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_checks_{}", std::process::id()));
    let bottle = fixture("third_party/ycb_006_mustard_bottle.obj");
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let d = dir.to_str().unwrap();
    let (code, err) = run(&["plan", "--object", &bottle, "--fit-size", "1.9", "--out", d]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("millimetres") && err.contains("--fit-size 0.15"),
        "{err}"
    );
    assert!(!dir.join("grasp.json").exists() && !dir.join("grasp.png").exists());
    let (code, err) = run(&["plan", "--object", &bottle, "--fingers", "2", "--out", d]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--fingers 2: expected 3 ..= 5"), "{err}");
    let (code, err) = run(&[
        "plan",
        "--object",
        &bottle,
        "--fingers",
        "4",
        "--rule",
        "mirtich-canny",
        "--out",
        d,
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("exactly 3 fingers") && err.lines().count() == 1,
        "{err}"
    );
    // An output folder under a regular file cannot be created.
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out");
    let (code, err) = run(&[
        "plan",
        "--object",
        &bottle,
        "--out",
        under.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("cannot write there") && err.contains("writable folder"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `grasp run`: both grasps accepted (exit 0), a human summary table on stdout, the whole
/// JSON in `report.json` with a `status` per grasp.
#[test]
fn run_prints_a_summary_and_exits_0_when_every_grasp_is_accepted() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_run_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(["run", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(
        lines[0].contains("Q3") && lines[0].contains("status"),
        "{stdout}"
    );
    assert!(
        lines[1].starts_with("3f") && lines[1].contains(" ok "),
        "{stdout}"
    );
    assert!(
        lines[2].starts_with("4f") && lines[2].contains(" ok "),
        "{stdout}"
    );
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    for g in report["grasps"].as_array().unwrap() {
        assert_eq!(g["status"], "ok");
        assert!(g["reasons"].as_array().unwrap().is_empty());
        assert_eq!(g["acceptance"]["force_closure_3d"], true);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The photo path: `grasp plan --views` on the committed photo set (cameras.toml, a ROS
/// camera_info, 13 JPEGs; no mesh) plans an accepted grasp and writes its scene; a missing
/// camera file and `--object` beside `--views` are usage errors.
#[test]
fn plan_from_photos_gets_an_accepted_grasp() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_photos_{}", std::process::id()));
    let views = fixture("views/ycb_mustard_bottle/cameras.toml");
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = grasp(&[
        "plan",
        "--views",
        &views,
        "--feed",
        "lock-step",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["status"], "ok", "{report}");
    assert_eq!(report["label"], Value::String(views.clone()));
    assert_eq!(report["contacts"].as_array().unwrap().len(), 3);
    let q3 = report["quality"]["q3_epsilon"].as_f64().unwrap();
    assert!(q3 > 0.3, "{q3}");
    // The contacts are on the object that stands on the table at z = 0 (about 19 cm tall).
    for c in report["contacts"].as_array().unwrap() {
        let z = c["position"][2].as_f64().unwrap();
        assert!(z > 0.0 && z < 0.2, "{c}");
    }
    for f in [
        "grasp.json",
        "grasp.png",
        "scene.glb",
        "trajectory.json",
        "surface.ply",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // With the user's own masks (here the renders' exact masks) instead of segmenting.
    let masks = fixture("views/ycb_mustard_bottle/masks");
    let (ok, stdout, stderr) = grasp(&[
        "plan",
        "--views",
        &views,
        "--mask-dir",
        &masks,
        "--feed",
        "lock-step",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["status"], "ok", "{report}");
    let (ok, _, stderr) = grasp(&[
        "plan",
        "--views",
        &views,
        "--mask-dir",
        "/nonexistent",
        "--out",
        out,
    ]);
    assert!(
        !ok && stderr.contains("/nonexistent/view_00.png"),
        "{stderr}"
    );
    let (ok, _, stderr) = grasp(&["plan", "--views", "/nonexistent/cameras.toml", "--out", out]);
    assert!(
        !ok && stderr.contains("/nonexistent/cameras.toml"),
        "{stderr}"
    );
    let object = fixture("third_party/ycb_006_mustard_bottle.obj");
    let (ok, _, stderr) = grasp(&["plan", "--views", &views, "--object", &object, "--out", out]);
    assert!(!ok && stderr.contains("cannot be used with"), "{stderr}");
    let (ok, _, stderr) = grasp(&[
        "plan",
        "--object",
        &object,
        "--mask-dir",
        &masks,
        "--out",
        out,
    ]);
    assert!(
        !ok && stderr.contains("--mask-dir goes with --views"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The parallel approach's own grasp on the bust (16 cm, lock-step) fails the acceptance
/// test (no collision-free trajectory to it); the default fallback, the global search for Q3
/// on the same final surface, gives an accepted one and says so in grasp.json; `--fallback
/// none` reports the failure (exit 3).
#[test]
fn a_failed_parallel_grasp_falls_back_to_the_global_search() {
    let dir = std::env::temp_dir().join(format!("grasp_cli_fallback_{}", std::process::id()));
    let bust = fixture("third_party/demosthenes-low-res.obj");
    let out = dir.to_str().unwrap();
    let common = [
        "--object",
        &bust,
        "--fit-size",
        "0.16",
        "--feed",
        "lock-step",
    ];
    let (ok, stdout, stderr) = grasp(&[&["plan"][..], &common, &["--out", out]].concat());
    assert!(ok, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["status"], "ok", "{report}");
    let fallback = &report["fallback"];
    assert!(fallback["ms"].as_f64().unwrap() > 0.0, "{fallback}");
    assert!(
        fallback["rejected_q3"].as_f64().unwrap() >= 0.0,
        "{fallback}"
    );
    assert!(
        fallback["rejected"]
            .as_array()
            .unwrap()
            .contains(&Value::from("no_trajectory")),
        "{fallback}"
    );
    assert!(report["quality"]["q3_epsilon"].as_f64().unwrap() >= 0.1);
    let (ok, stdout, _) = grasp(
        &[
            &["plan"][..],
            &common,
            &["--fallback", "none", "--out", out],
        ]
        .concat(),
    );
    assert!(!ok);
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["status"], "failed");
    assert!(report["fallback"].is_null());
    std::fs::remove_dir_all(&dir).ok();
}
