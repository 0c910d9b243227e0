//! Bad input through the `grasp` binary: every case gives a clear error with exit code 2
//! (or the documented behaviour), never a panic, an abort, a hang or unbounded memory.

use repo_fixtures::fixture_arg as fixture;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Runs `grasp` and returns (exit code, stdout, stderr).
fn grasp(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(args)
        .output()
        .expect("run grasp");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Exit code 2, no panic, and stderr containing every one of `words`.
fn refused(args: &[&str], words: &[&str]) {
    let (code, _, stderr) = grasp(args);
    assert_eq!(code, 2, "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    for w in words {
        assert!(stderr.contains(w), "{args:?}: `{w}` not in {stderr}");
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grasp_bad_input_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the YCB bottle (metres) scaled by `factor`, as a mesh in another unit would be.
fn scaled_bottle(dir: &Path, factor: f64) -> String {
    let text = std::fs::read_to_string(fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let scaled: String = text
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let v: Vec<f64> = rest
                    .split_whitespace()
                    .take(3)
                    .map(|t| t.parse::<f64>().unwrap() * factor)
                    .collect();
                format!("v {} {} {}\n", v[0], v[1], v[2])
            }
            None => format!("{l}\n"),
        })
        .collect();
    let path = dir.join(format!("bottle_x{factor}.obj"));
    std::fs::write(&path, scaled).unwrap();
    path.display().to_string()
}

#[test]
fn objects_in_millimetres_or_far_too_big_are_refused_before_rendering() {
    let dir = scratch("scale");
    let out = dir.join("out").display().to_string();
    for factor in [100.0, 1000.0] {
        let mesh = scaled_bottle(&dir, factor);
        for command in ["views", "reconstruct", "plan"] {
            refused(
                &[command, "--object", &mesh, "--out", &out],
                &["millimetres", "--fit-size 0.15"],
            );
        }
    }
    let cube = fixture("third_party/cube.obj");
    for size in ["1e6", "1e12"] {
        refused(
            &[
                "reconstruct",
                "--object",
                &cube,
                "--fit-size",
                size,
                "--out",
                &out,
            ],
            &["too big"],
        );
    }
}

#[test]
fn counts_a_flag_can_make_large_are_bounded_before_any_work() {
    let dir = scratch("counts");
    let out = dir.join("out").display().to_string();
    let cube = fixture("third_party/cube.obj");
    let started = std::time::Instant::now();
    refused(
        &[
            "reconstruct",
            "--object",
            &cube,
            "--fit-size",
            "0.1",
            "--view-count",
            "100000",
            "--out",
            &out,
        ],
        &["--view-count 100000", "at most 64"],
    );
    // `--views` is a camera file; a count there is told where it goes.
    refused(
        &["reconstruct", "--views", "9", "--out", &out],
        &["--views takes a camera file", "--view-count 9"],
    );
    refused(
        &[
            "plan",
            "--object",
            &cube,
            "--fit-size",
            "0.1",
            "--points",
            "100000000",
            "--out",
            &out,
        ],
        &["--points 100000000", "250000"],
    );
    for voxel in ["1e-6", "0", "-1", "NaN"] {
        let flag = format!("--hull-voxel={voxel}");
        refused(
            &[
                "reconstruct",
                "--object",
                &cube,
                "--fit-size",
                "0.1",
                &flag,
                "--out",
                &out,
            ],
            &["--hull-voxel", "MAX_HULL_CORNERS"],
        );
    }
    // Refused up front, not after a long computation.
    assert!(started.elapsed().as_secs() < 30);
}

#[test]
fn a_closed_output_pipe_ends_quietly() {
    let dir = scratch("pipe");
    // `grasp hand | true`: the reader is gone before anything is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .arg("hand")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // `grasp quality --batch big.jsonl | head -1`: the batch stops at the closed pipe.
    let request = std::fs::read_to_string(fixture("quality/planar_equilateral.json"))
        .unwrap()
        .replace('\n', "");
    let big = dir.join("big.jsonl");
    let mut f = std::fs::File::create(&big).unwrap();
    for _ in 0..20_000 {
        writeln!(f, "{request}").unwrap();
    }
    drop(f);
    let mut child = Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(["quality", "--batch", "--input", big.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 64];
    std::io::Read::read_exact(&mut stdout, &mut first).unwrap();
    assert!(first.starts_with(b"{\"q1_min_singular_value\""));
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn hostile_urdfs_are_clear_errors() {
    let dir = scratch("urdf");
    let deep = dir.join("deep.urdf");
    std::fs::write(
        &deep,
        format!(
            "<robot name=\"x\">{}{}</robot>",
            "<a>".repeat(100_000),
            "</a>".repeat(100_000)
        ),
    )
    .unwrap();
    refused(
        &["hand", "--urdf", deep.to_str().unwrap()],
        &["MAX_URDF_DEPTH"],
    );
    let no_limit = dir.join("no_limit.urdf");
    std::fs::write(
        &no_limit,
        r#"<robot name="r"><link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/></joint></robot>"#,
    )
    .unwrap();
    refused(
        &["hand", "--urdf", no_limit.to_str().unwrap()],
        &["`j`", "<limit"],
    );
    let mimic = dir.join("mimic.urdf");
    std::fs::write(
        &mimic,
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c_tip"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c_tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1" multiplier="1e308" offset="1e308"/></joint></robot>"#,
    )
    .unwrap();
    refused(
        &["hand", "--urdf", mimic.to_str().unwrap()],
        &["MAX_MIMIC_COEFFICIENT"],
    );
    refused(
        &["hand", "--tips", "index_tip,index_tip"],
        &["index_tip", "twice"],
    );
    refused(&["hand", "--urdf", dir.to_str().unwrap()], &["directory"]);
}

#[test]
fn joint_values_outside_their_limits_are_reported() {
    let dir = scratch("q");
    let q = dir.join("q.json");
    std::fs::write(&q, r#"{"index_mcp": 9.0, "index_pip": 100.0}"#).unwrap();
    let (code, stdout, stderr) = grasp(&["hand", "--q", q.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    for joint in ["`index_mcp` = 9", "`index_pip` = 100"] {
        assert!(
            warnings
                .iter()
                .any(|w| w.contains(joint) && w.contains("outside its limits")),
            "{joint}: {warnings:?}"
        );
    }
    assert!(!stdout.contains("null"), "{stdout}");
}

#[test]
fn quality_requests_beyond_the_limits_are_refused_and_batches_answer_every_line() {
    let dir = scratch("quality");
    let contact = |i: usize| {
        let a = i as f64;
        format!(
            r#"{{"position":[{},{},{}],"normal":[1,0,0]}}"#,
            a.cos(),
            a.sin(),
            a * 1e-3
        )
    };
    let six: Vec<String> = (0..6).map(contact).collect();
    let edges = dir.join("edges.json");
    std::fs::write(
        &edges,
        format!(r#"{{"contacts":[{}],"cone_edges":1000000}}"#, six.join(",")),
    )
    .unwrap();
    refused(
        &["quality", "--input", edges.to_str().unwrap()],
        &["MAX_CONE_EDGES"],
    );
    let friction = dir.join("friction.json");
    std::fs::write(
        &friction,
        format!(r#"{{"contacts":[{}],"friction":1e12}}"#, six.join(",")),
    )
    .unwrap();
    refused(
        &["quality", "--input", friction.to_str().unwrap()],
        &["MAX_FRICTION"],
    );
    // A batch: a good line (after a BOM), a 200 000-contact line (12 MB: over the line
    // limit), a blank line, a good line, a 65-contact line; one answer per input line.
    let many: Vec<String> = (0..200_000).map(contact).collect();
    let more: Vec<String> = (0..65).map(contact).collect();
    let good = std::fs::read_to_string(fixture("quality/planar_equilateral.json"))
        .unwrap()
        .replace('\n', "");
    let batch = dir.join("batch.jsonl");
    std::fs::write(
        &batch,
        format!(
            "\u{feff}{good}\n{{\"contacts\":[{}]}}\n\n{good}\n{{\"contacts\":[{}]}}\n",
            many.join(","),
            more.join(",")
        ),
    )
    .unwrap();
    let (code, stdout, stderr) = grasp(&["quality", "--batch", "--input", batch.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 5, "{stdout}");
    assert!(lines[0].contains("q3_epsilon") && lines[3].contains("q3_epsilon"));
    assert!(lines[1].contains("\"line\":2") && lines[1].contains("MAX_BATCH_LINE_BYTES"));
    assert!(lines[2].contains("\"line\":3") && lines[2].contains("blank line"));
    assert!(lines[4].contains("\"line\":5") && lines[4].contains("MAX_CONTACTS"));
}

#[test]
fn broken_mesh_files_name_the_file_and_the_problem() {
    let dir = scratch("mesh");
    let out = dir.join("out").display().to_string();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.display().to_string()
    };
    let empty = write("empty.stl", b"");
    refused(
        &["plan", "--object", &empty, "--out", &out],
        &["empty.stl", "empty"],
    );
    let mut cut = vec![0u8; 80];
    cut.extend_from_slice(&5u32.to_le_bytes());
    cut.extend_from_slice(&[0; 20]);
    let truncated = write("cut.stl", &cut);
    refused(
        &["plan", "--object", &truncated, "--out", &out],
        &["cut.stl", "truncated"],
    );
    let garbage: Vec<u8> = (0..=255u8).cycle().take(2560).collect();
    let garbage = write("garbage.obj", &garbage);
    refused(
        &["plan", "--object", &garbage, "--out", &out],
        &["garbage.obj", "text"],
    );
    let ply = write("scan.ply", b"ply\nformat ascii 1.0\nend_header\n");
    refused(
        &["plan", "--object", &ply, "--out", &out],
        &["scan.ply", "convert"],
    );
    let folder = dir.join("folder.obj");
    std::fs::create_dir_all(&folder).unwrap();
    refused(
        &["plan", "--object", folder.to_str().unwrap(), "--out", &out],
        &["folder.obj", "directory"],
    );
}
