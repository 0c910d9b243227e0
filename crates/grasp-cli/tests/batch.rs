//! `grasp batch` through the binary: a manifest planned in two shards, one shard killed
//! mid-way and rerun (nothing lost, nothing planned twice, a torn line never counted),
//! the shards merged into one result per object with its Parquet table, the shard from a
//! Slurm array's environment, and bad manifests refused before any work.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use repo_fixtures::fixture;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grasp_batch_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn grasp(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .envs(env.iter().copied())
        .output()
        .expect("run grasp");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A manifest of five real meshes, one missing file and a repeated line, in `dir`.
fn manifest(dir: &Path) -> PathBuf {
    let meshes = [
        "ycb_006_mustard_bottle.obj",
        "koala_low_resolution.obj",
        "boat.obj",
        "cube.obj",
        "demosthenes-low-res.obj",
    ];
    let mut text = String::from("# five meshes and a missing one\n");
    for m in meshes {
        let path = fixture(&format!("third_party/{m}"));
        text.push_str(&format!(
            "{{\"mesh\": {:?}, \"fit_size\": 0.14, \"feed\": \"lock-step\"}}\n",
            path.display().to_string()
        ));
    }
    text.push_str("{\"mesh\": \"no_such_mesh.obj\", \"id\": \"missing\"}\n");
    // Object 6 repeats object 0: one object, planned once (by shard 0, object 0's).
    let first = text.lines().nth(1).unwrap().to_string();
    text.push_str(&first);
    text.push('\n');
    let path = dir.join("objects.jsonl");
    std::fs::write(&path, text).unwrap();
    path
}

/// The complete lines of a result log (a line being written has no newline yet).
fn lines(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let complete = text.rfind('\n').map_or(0, |p| p + 1);
    text[..complete]
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn shards_killed_and_resumed_then_merged() {
    let dir = scratch("resume");
    let manifest = manifest(&dir);
    let out = dir.join("out");
    let (m, o) = (manifest.to_str().unwrap(), out.to_str().unwrap());

    // Shard 0 of 2 (objects 0, 2, 4), killed as soon as its first result is written.
    let part0 = out.join("part-shard-0000-of-0002.jsonl");
    let mut child = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(["batch", "--manifest", m, "--out", o, "--shard", "0/2"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while lines(&part0).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no result written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = lines(&part0).len();
    assert!((1..=3).contains(&before));
    // What a writer killed inside a write leaves: a torn last line.
    std::fs::OpenOptions::new()
        .append(true)
        .open(&part0)
        .and_then(|mut f| std::io::Write::write_all(&mut f, b"{\"index\": 4, \"ke"))
        .unwrap();

    // Shard 1 from a Slurm array's environment (task ids 1..=2, this is the second).
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let (code, stdout, stderr) = grasp(&["batch", "--manifest", m, "--out", o], &slurm);
    assert_eq!(code, 0, "{stderr}");
    let s1: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(s1["shard"], "1/2");
    assert_eq!(s1["shard_objects"], 3);
    assert_eq!(s1["planned"], 3);
    assert_eq!(
        s1["errors"], 1,
        "the missing mesh is recorded, the run goes on"
    );

    // The killed shard resumes: only what it had not finished.
    let (code, stdout, stderr) = grasp(
        &["batch", "--manifest", m, "--out", o, "--shard", "0/2"],
        &[],
    );
    assert_eq!(code, 0, "{stderr}");
    let s0: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(s0["shard_objects"], 3);
    assert_eq!(s0["repeated_lines"], 1);
    assert_eq!(s0["already_done"], before);
    assert_eq!(s0["planned"], 3 - before);
    let shard0 = lines(&part0);
    assert_eq!(
        shard0.len(),
        3,
        "the torn line is gone and nothing was planned twice"
    );

    // Idempotent: a rerun plans nothing.
    let (code, stdout, _) = grasp(
        &["batch", "--manifest", m, "--out", o, "--shard", "0/2"],
        &[],
    );
    assert_eq!(code, 0);
    assert!(stdout.contains("\"planned\": 0"), "{stdout}");

    let (code, stdout, stderr) = grasp(&["batch", "merge", "--out", o, "--manifest", m], &[]);
    assert_eq!(code, 0, "{stderr}");
    let merged: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(merged["objects"], 6, "seven lines, six objects");
    assert_eq!(merged["duplicates"], 0);
    assert_eq!(merged["missing"], serde_json::json!([]));
    assert_eq!(merged["errors"], 1);
    let results = lines(&out.join("results.jsonl"));
    let indices: Vec<u64> = results
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    assert_eq!(indices, [0, 1, 2, 3, 4, 5]);
    for r in &results[..5] {
        let status = r["status"].as_str().unwrap();
        assert!(status == "ok" || status == "failed", "{r}");
        assert_eq!(r["fit_size"], 0.14);
        let folder = out.join(r["folder"].as_str().unwrap());
        assert!(folder.join("grasp.json").exists(), "{}", folder.display());
        assert_eq!(r["grasp"]["status"], r["status"]);
    }
    let ok = results.iter().filter(|r| r["status"] == "ok").count();
    assert!(ok >= 3, "{results:?}");
    assert_eq!(results[5]["status"], "error");
    assert!(
        results[5]["reasons"][0]["message"]
            .as_str()
            .unwrap()
            .contains("no_such_mesh.obj")
    );
    // The Parquet table: a Parquet file (magic bytes at both ends); its rows are read back
    // by the Python tests (pyarrow).
    let table = std::fs::read(out.join("results.parquet")).unwrap();
    assert!(table.starts_with(b"PAR1") && table.ends_with(b"PAR1"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_manifests_and_shards_are_refused_before_any_work() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let bad = dir.join("bad.jsonl");
    std::fs::write(
        &bad,
        "{\"mesh\": \"a.obj\"}\n{\"mesh\": \"b.obj\", \"finger\": 3}\n",
    )
    .unwrap();
    let (code, _, err) = grasp(
        &["batch", "--manifest", bad.to_str().unwrap(), "--out", o],
        &[],
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.jsonl:2") && err.contains("finger"),
        "{err}"
    );
    assert!(!out.join("objects").exists(), "nothing was planned");
    let good = dir.join("good.jsonl");
    std::fs::write(&good, "{\"mesh\": \"a.obj\"}\n").unwrap();
    let g = good.to_str().unwrap();
    let (code, _, err) = grasp(
        &["batch", "--manifest", g, "--out", o, "--shard", "2/2"],
        &[],
    );
    assert_eq!(code, 2);
    assert!(err.contains("from 0"), "{err}");
    let (code, _, err) = grasp(
        &["batch", "--manifest", g, "--out", o],
        &[("JOB_COMPLETION_INDEX", "1")],
    );
    assert_eq!(code, 2);
    assert!(err.contains("FLOATGRASP_SHARD_COUNT"), "{err}");
    let (code, _, err) = grasp(&["batch", "--out", o], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("--manifest"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
