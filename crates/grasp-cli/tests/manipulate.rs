//! `grasp manipulate --grasp`: the hand of a planned grasp moves the reconstructed object.
//! A sphere planned through the real vision path is manipulated on its reconstructed
//! patches and on the closed-form sphere; the secondary tasks, a task out of reach and bad
//! input.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use clik_scenarios::hand_object::{HandHistory, HandScenario, summarize_hand};
use clik_scenarios::held_grasp::{HeldContact, HeldGrasp, HeldGraspParams};
use clik_scenarios::sliding_contact::ContactChart;
use contact_kinematics::{QuadricPatchParams, SphereChart};
use grasp_pipeline::grasp_core::Point3;
use grasp_pipeline::hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};
use grasp_reports::{HoldContacts, ManipulationTask, PlannedGraspFolder, PlannedHold};
use serde_json::Value;

/// The test sphere: radius (m), resting on the table at z = 0.
const RADIUS: f64 = 0.035;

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

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grasp_manip_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A planned grasp of a 7 cm sphere (`grasp plan`, 3 fingers, the defaults), once.
fn sphere_grasp() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = temp("sphere");
        let mesh =
            triangle_mesh::TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, RADIUS), RADIUS, 32, 48);
        let mut obj = String::new();
        for v in &mesh.vertices {
            obj += &format!("v {} {} {}\n", v.x, v.y, v.z);
        }
        for t in &mesh.triangles {
            obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        let path = dir.join("sphere.obj");
        std::fs::write(&path, obj).unwrap();
        let out = dir.join("grasp");
        let (code, _, stderr) = grasp(&[
            "plan",
            "--object",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        out
    })
}

/// The `manipulation.json` a run wrote into `out`.
fn manipulation_json(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("manipulation.json")).unwrap()).unwrap()
}

fn hand() -> Hand {
    Hand::from_urdf_str(DEXMART_LIKE_URDF, &HandOptions::default()).unwrap()
}

/// Runs `task` from the planned sphere grasp on its reconstructed patches, or (`exact`) on
/// the closed-form sphere, with or without the secondary tasks, with `contacts`.
fn run_on(
    task: &ManipulationTask,
    exact: bool,
    with_tasks: bool,
    contacts: HoldContacts,
) -> (HandScenario, HandHistory) {
    let folder = PlannedGraspFolder::load(sphere_grasp()).unwrap();
    let hold =
        PlannedHold::new(&folder, &hand(), &QuadricPatchParams::default(), contacts).unwrap();
    let held = if exact {
        let centre = Point3::new(0.0, 0.0, RADIUS) - folder.center_of_mass;
        // The tip centre moves on the sphere grown by the finger's tip radius.
        let radii = hold.tip_radii.clone();
        HeldGrasp {
            contacts: hold
                .held
                .contacts
                .iter()
                .zip(&radii)
                .map(|(c, r)| HeldContact {
                    finger: c.finger.clone(),
                    chart: ContactChart::Global(Box::new(
                        SphereChart::new(Point3::from(centre), RADIUS + r).unwrap(),
                    )),
                    contact: c.contact,
                    sliding: c.sliding,
                })
                .collect(),
            ..hold.held
        }
    } else {
        hold.held
    };
    let motion = task.motion_in_base(&hold.base_in_world, 2.0, 0.2);
    let (scenario, _) =
        HandScenario::holding(hand(), held, &motion, &HeldGraspParams::default()).unwrap();
    let history = scenario.run(with_tasks).unwrap();
    (scenario, history)
}

/// The loop on the reconstructed sphere agrees with the closed-form sphere (grown by the tip
/// radius, the surface the tip centres move on): both track the lift-and-turn to 1e-4, and
/// the joint paths differ by less than 0.03 rad (measured 0.006: the reconstruction is
/// within about a millimetre of the sphere, so the seated contacts are).
#[test]
fn the_reconstructed_sphere_moves_as_the_closed_form_one() {
    let task = ManipulationTask::LiftAndTurn {
        height: 0.015,
        axis: [0.0, 0.0, 1.0],
        angle: 10f64.to_radians(),
    };
    let (sa, a) = run_on(&task, false, true, HoldContacts::HardFinger);
    let (_, b) = run_on(&task, true, true, HoldContacts::HardFinger);
    assert_eq!(a.rows.len(), b.rows.len());
    let n_limits = sa.joint_columns().len() * 2;
    let (fa, fb) = (summarize_hand(&a, n_limits), summarize_hand(&b, n_limits));
    assert!(
        fa.max_pose_error < 1e-4 && fb.max_pose_error < 1e-4,
        "{fa:?} {fb:?}"
    );
    assert!(fa.max_closure_residual < 1e-9, "{fa:?}");
    let joints: Vec<usize> = sa.joint_columns().iter().map(|c| c.0).collect();
    let worst = a
        .rows
        .iter()
        .zip(&b.rows)
        .flat_map(|(r, s)| joints.iter().map(move |&j| (r.x[j] - s.x[j]).abs()))
        .fold(0.0, f64::max);
    eprintln!("largest joint difference, reconstructed vs closed-form sphere: {worst:.4} rad");
    assert!(worst < 0.03, "joint paths differ by {worst} rad");
}

/// `grasp manipulate --grasp DIR`: status ok, the files, a ROS trajectory with the hand's
/// joints at 10 ms; a path file does the same through a CSV.
#[test]
fn grasp_manipulate_writes_the_run_of_a_planned_grasp() {
    let dir = sphere_grasp();
    let out = temp("lift");
    let (code, stdout, stderr) = grasp(&[
        "manipulate",
        "--grasp",
        dir.to_str().unwrap(),
        "--task",
        "lift",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["status"], "ok");
    let m: Value = manipulation_json(&out);
    assert_eq!(m["status"], "ok");
    assert!(m["summary"]["max_pose_error"].as_f64().unwrap() < 1e-4);
    assert!(m["summary"]["min_table_clearance_m"].as_f64().unwrap() > -1e-3);
    for c in m["contacts"].as_array().unwrap() {
        assert_eq!(c["left_patch"], false);
        assert!(c["patch_rms_residual_m"].as_f64().unwrap() < 1e-3, "{c}");
    }
    let t: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("joint_trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(t["joint_names"].as_array().unwrap().len(), 20);
    assert_eq!(t["points"].as_array().unwrap().len(), 221); // 2.2 s at 10 ms, both ends
    let csv = std::fs::read_to_string(out.join("manipulation.csv")).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let first: Vec<f64> = csv
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    // object_z is column 7: lifted by 1 cm (the default height).
    assert!(
        (last[7] - first[7] - 0.01).abs() < 1e-4,
        "{} {}",
        first[7],
        last[7]
    );
    for png in [
        "pose_error.png",
        "limit_margin.png",
        "contact_heights.png",
        "manipulation.glb",
    ] {
        assert!(out.join(png).is_file(), "{png}");
    }

    // The same lift as a path file.
    let path = out.join("lift.csv");
    std::fs::write(
        &path,
        "# a 1 cm lift in 1 s, then a 10 degree turn about z\n\
         t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0.01,1,0,0,0\n\
         2,0,0,0.01,0.9961947,0,0,0.0871557\n",
    )
    .unwrap();
    let (code, stdout, stderr) = grasp(&[
        "manipulate",
        "--grasp",
        dir.to_str().unwrap(),
        "--task",
        path.to_str().unwrap(),
        "--out",
        out.join("path").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["task"], "path");
    assert!(
        v["summary"]["max_pose_error"].as_f64().unwrap() < 1e-3,
        "{v}"
    );
}

/// The secondary tasks (joint limits, then manipulability) act in the null space of the
/// object's motion: with and without them the object's pose error is the same to round-off
/// over a lift-and-turn, while the joints move differently.
#[test]
fn the_secondary_tasks_act_in_the_null_space() {
    let task = ManipulationTask::LiftAndTurn {
        height: 0.015,
        axis: [0.0, 0.0, 1.0],
        angle: 20f64.to_radians(),
    };
    let (sc, with) = run_on(&task, false, true, HoldContacts::HardFinger);
    let (_, without) = run_on(&task, false, false, HoldContacts::HardFinger);
    let n = sc.joint_columns().len() * 2;
    let (w, wo) = (summarize_hand(&with, n), summarize_hand(&without, n));
    eprintln!(
        "min limit margin with tasks {:.4}, without {:.4}",
        w.min_limit_margin, wo.min_limit_margin
    );
    let pose = with
        .rows
        .iter()
        .zip(&without.rows)
        .map(|(a, b)| (a.pose_error - b.pose_error).abs())
        .fold(0.0, f64::max);
    assert!(pose < 1e-9, "pose errors differ by {pose}");
    let joints = with
        .rows
        .iter()
        .zip(&without.rows)
        .flat_map(|(a, b)| a.x.iter().zip(&b.x).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    assert!(
        joints > 1e-4,
        "the tasks did not move the joints ({joints})"
    );
    assert!(w.max_pose_error < 1e-4);
}

/// Sliding contacts widen the null space (every contact variable passive): lifting the
/// reconstructed sphere by 2.4 cm drives a hard-finger grasp's joints past their limits
/// (by 0.052 rad, measured), while with sliding contacts the joint-limit tasks keep every
/// joint inside its range (margin +0.010 rad) by letting the contacts slide — which the same
/// run without the secondary tasks does not (its joints pass their limits by 0.041 rad).
/// The object follows the lift in all three runs.
#[test]
fn sliding_contacts_let_the_tasks_keep_the_joint_limits() {
    let task = ManipulationTask::Lift { height: 0.024 };
    let (sc, with) = run_on(&task, false, true, HoldContacts::Sliding);
    let (_, without) = run_on(&task, false, false, HoldContacts::Sliding);
    let (hs, hard) = run_on(&task, false, true, HoldContacts::HardFinger);
    let n = sc.joint_columns().len() * 2;
    let (w, wo) = (summarize_hand(&with, n), summarize_hand(&without, n));
    let h = summarize_hand(&hard, hs.joint_columns().len() * 2);
    eprintln!(
        "min limit margin: sliding with tasks {:.4}, without {:.4}; hard fingers with tasks \
         {:.4}",
        w.min_limit_margin, wo.min_limit_margin, h.min_limit_margin
    );
    assert!(w.min_limit_margin > 0.0, "{w:?}");
    assert!(wo.min_limit_margin < -1e-3, "{wo:?}");
    assert!(h.min_limit_margin < -1e-3, "{h:?}");
    for s in [&w, &wo, &h] {
        assert!(s.max_pose_error < 1e-4, "{s:?}");
        assert!(s.max_closure_residual < 1e-9, "{s:?}");
    }
    // The contacts slid, and stayed on the sphere (grown by the tip radius) to the
    // reconstruction's accuracy.
    let folder = PlannedGraspFolder::load(sphere_grasp()).unwrap();
    let centre = Point3::new(0.0, 0.0, RADIUS) - folder.center_of_mass;
    let radii = PlannedHold::new(
        &folder,
        &hand(),
        &QuadricPatchParams::default(),
        HoldContacts::Sliding,
    )
    .unwrap()
    .tip_radii;
    let first = &with.rows[0].contact_points;
    let mut slid: f64 = 0.0;
    for row in &with.rows {
        for (k, p) in row.contact_points.iter().enumerate() {
            let p = Point3::from(*p);
            slid = slid.max((p - Point3::from(first[k])).norm());
            let off = ((p - Point3::from(centre)).norm() - (RADIUS + radii[k])).abs();
            assert!(
                off < 2e-3,
                "a contact is {off} m off the sphere at t = {}",
                row.t
            );
        }
    }
    eprintln!("largest slide {:.2} mm", slid * 1e3);
    assert!(slid > 1e-4, "no contact slid ({slid} m)");
}

/// `grasp manipulate --contacts sliding`: the same 2 cm lift succeeds through the CLI, and
/// the report says how the contacts held and how far each slid.
#[test]
fn grasp_manipulate_with_sliding_contacts_reports_the_slides() {
    let out = temp("sliding");
    let (code, stdout, stderr) = grasp(&[
        "manipulate",
        "--grasp",
        sphere_grasp().to_str().unwrap(),
        "--task",
        "lift",
        "--height",
        "0.02",
        "--contacts",
        "sliding",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let m: Value = manipulation_json(&out);
    assert_eq!(m["status"], "ok", "{m}");
    assert_eq!(m["contact_model"], "sliding");
    let slides: Vec<f64> = m["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["max_slide_m"].as_f64().unwrap())
        .collect();
    assert!(slides.iter().any(|&s| s > 1e-4), "{slides:?}");
    assert!(m["patch_refits"].is_array());
    let (code, _, stderr) = grasp(&[
        "manipulate",
        "--grasp",
        sphere_grasp().to_str().unwrap(),
        "--contacts",
        "rolling",
    ]);
    assert_eq!(code, 2, "{stderr}");
}

/// A lift beyond the fingers' reach fails cleanly: exit 3, `status: failed`, its reasons.
#[test]
fn a_task_out_of_reach_fails_with_exit_3() {
    let out = temp("far");
    let (code, stdout, stderr) = grasp(&[
        "manipulate",
        "--grasp",
        sphere_grasp().to_str().unwrap(),
        "--task",
        "lift",
        "--height",
        "0.12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{stdout}{stderr}");
    assert!(stderr.contains("manipulation failed"), "{stderr}");
    let m: Value = manipulation_json(&out);
    assert_eq!(m["status"], "failed");
    let codes: Vec<&str> = m["reasons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["code"].as_str().unwrap())
        .collect();
    assert!(
        codes
            .iter()
            .any(|c| ["tracking_lost", "joint_limit", "clik_failed"].contains(c)),
        "{codes:?}"
    );
}

/// Bad input names the fix (exit 2): no such folder, a folder that is not a grasp, a
/// malformed path file, a bad axis.
#[test]
fn bad_manipulation_input_is_a_usage_error() {
    let dir = sphere_grasp().to_str().unwrap().to_string();
    let empty = temp("empty");
    let bad_csv = empty.join("bad.csv");
    std::fs::write(&bad_csv, "t,x,y\n0,0,0\n").unwrap();
    let not_first = empty.join("late.csv");
    std::fs::write(
        &not_first,
        "t,x,y,z,qw,qx,qy,qz\n0.5,0,0,0,1,0,0,0\n1,0,0,0.01,1,0,0,0\n",
    )
    .unwrap();
    for (args, needle) in [
        (vec!["--grasp", "/no/such/folder"], "not a folder"),
        (vec!["--grasp", empty.to_str().unwrap()], "grasp.json"),
        (
            vec!["--grasp", &dir, "--task", bad_csv.to_str().unwrap()],
            "t,x,y,z,qw,qx,qy,qz",
        ),
        (
            vec!["--grasp", &dir, "--task", not_first.to_str().unwrap()],
            "first object path sample time",
        ),
        (
            vec!["--grasp", &dir, "--task", "rotate", "--axis", "0,0,0"],
            "non-zero",
        ),
        (vec!["--grasp", &dir, "--task", "spin"], "neither lift"),
    ] {
        let mut full = vec!["manipulate"];
        full.extend(args.iter().copied());
        full.extend(["--out", empty.to_str().unwrap()]);
        let (code, _, stderr) = grasp(&full);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
