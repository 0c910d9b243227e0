//! The files of a held manipulation (`grasp manipulate --grasp`): `manipulation.json`,
//! `manipulation.csv`, `joint_trajectory.json`, the plots and the animated
//! `manipulation.glb` (crate docs of [`crate::manipulate_planned_grasp`]).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use grasp_core::Isometry3;
use grasp_pipeline::PipelineError;
use grasp_pipeline::grasp_planner::trajectory::{
    JointTrajectoryMsg, JointTrajectoryPoint, RosDuration, RosHeader, RosTime,
};
use hand_model::Hand;

use crate::grasp_scene::{GraspScene, SceneFinger, SceneMotion, write_scene_glb};
use crate::held_manipulation::{HeldManipulation, ManipulationSample};
use crate::manipulation_report::{io_err, write_summary};
use crate::plots::{BLUE_RGB, GREEN_RGB, LineDash, LinePlot, ORANGE_RGB, PlotSeries, RED_RGB};

fn pose_columns(w: &mut impl Write, p: &Isometry3) -> std::io::Result<()> {
    let t = p.translation.vector;
    let r = p.rotation;
    write!(
        w,
        ",{},{},{},{},{},{},{}",
        t.x, t.y, t.z, r.w, r.i, r.j, r.k
    )
}

fn write_samples_csv(run: &HeldManipulation, path: &Path) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(fs::File::create(path)?);
    writeln!(
        w,
        "# world frame (m; quaternions w,x,y,z); object = reached through the first finger's chain"
    )?;
    write!(
        w,
        "t,pose_error,closure_residual,min_limit_margin,table_clearance,\
         object_x,object_y,object_z,object_qw,object_qx,object_qy,object_qz,\
         desired_x,desired_y,desired_z,desired_qw,desired_qx,desired_qy,desired_qz"
    )?;
    for f in &run.file.fingers {
        write!(w, ",contact_{f}_x,contact_{f}_y,contact_{f}_z")?;
    }
    writeln!(w)?;
    for s in &run.samples {
        write!(
            w,
            "{},{:e},{:e},{},{}",
            s.t, s.pose_error, s.closure_residual, s.min_limit_margin, s.table_clearance
        )?;
        pose_columns(&mut w, &s.object)?;
        pose_columns(&mut w, &s.desired)?;
        for c in &s.contacts {
            write!(w, ",{},{},{}", c.x, c.y, c.z)?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// The sampled configurations as a ROS 2 `JointTrajectory` (velocities by central
/// differences, zero at both ends).
pub fn manipulation_joint_trajectory(run: &HeldManipulation) -> JointTrajectoryMsg {
    let n = run.samples.len();
    let points = (0..n)
        .map(|k| {
            let s = &run.samples[k];
            let velocities = if k == 0 || k + 1 == n {
                vec![0.0; s.q.len()]
            } else {
                let (a, b) = (&run.samples[k - 1], &run.samples[k + 1]);
                a.q.iter()
                    .zip(&b.q)
                    .map(|(qa, qb)| (qb - qa) / (b.t - a.t))
                    .collect()
            };
            JointTrajectoryPoint {
                positions: s.q.clone(),
                velocities,
                accelerations: Vec::new(),
                effort: Vec::new(),
                time_from_start: RosDuration::from_secs_f64(s.t),
            }
        })
        .collect();
    JointTrajectoryMsg {
        header: RosHeader {
            stamp: RosTime::default(),
            frame_id: run.base_frame.clone(),
        },
        joint_names: run.joint_names.clone(),
        points,
    }
}

const PLOT_SIZE: (u32, u32) = (900, 500);
const COLOURS: [(u8, u8, u8); 4] = [BLUE_RGB, ORANGE_RGB, GREEN_RGB, RED_RGB];

/// Writes `manipulation.json` and, when the hand ran, `manipulation.csv`,
/// `joint_trajectory.json`, the plots and `manipulation.glb` into `out` (module docs);
/// returns the files. `hand` is the hand that ran.
pub fn write_held_manipulation(
    run: &HeldManipulation,
    hand: &Hand,
    out: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = Vec::new();
    let path = out.join("manipulation.json");
    write_summary(&run.file, &path)?;
    files.push(path);
    if run.samples.is_empty() {
        return Ok(files);
    }
    let path = out.join("manipulation.csv");
    write_samples_csv(run, &path).map_err(io_err(&path))?;
    files.push(path);
    let path = out.join("joint_trajectory.json");
    write_summary(&manipulation_joint_trajectory(run), &path)?;
    files.push(path);
    let series = |label: &str, rgb, f: &dyn Fn(&ManipulationSample) -> f64| PlotSeries {
        label: label.into(),
        points: run.samples.iter().map(|s| (s.t, f(s))).collect(),
        rgb,
        dash: LineDash::Solid,
    };
    let title = &run.file.label;
    let plots = [
        (
            "pose_error.png",
            LinePlot {
                title: format!("{title}: object pose error"),
                x_label: "t (s)".into(),
                y_label: "max ‖e_oi‖ (m, rad)".into(),
                series: vec![series("pose error", BLUE_RGB, &|s| s.pose_error)],
                reference_lines: vec![],
            },
        ),
        (
            "limit_margin.png",
            LinePlot {
                title: format!("{title}: smallest joint-limit margin"),
                x_label: "t (s)".into(),
                y_label: "margin (rad)".into(),
                series: vec![series("with tasks", BLUE_RGB, &|s| s.min_limit_margin)],
                reference_lines: vec![(0.0, "limit".into())],
            },
        ),
        (
            "contact_heights.png",
            LinePlot {
                title: format!("{title}: contact heights"),
                x_label: "t (s)".into(),
                y_label: "z (m, world)".into(),
                series: run
                    .file
                    .fingers
                    .iter()
                    .enumerate()
                    .map(|(i, f)| series(f, COLOURS[i % COLOURS.len()], &|s| s.contacts[i].z))
                    .collect(),
                reference_lines: vec![],
            },
        ),
    ];
    for (name, plot) in plots {
        let path = out.join(name);
        plot.write_png(&path, PLOT_SIZE.0, PLOT_SIZE.1)?;
        files.push(path);
    }
    let path = out.join("manipulation.glb");
    write_manipulation_scene(run, hand, &path)?;
    files.push(path);
    Ok(files)
}

/// `manipulation.glb`: the surface, the contacts and the hand at the start, animated
/// (`crate::grasp_scene`, Motion).
fn write_manipulation_scene(
    run: &HeldManipulation,
    hand: &Hand,
    path: &Path,
) -> Result<(), PipelineError> {
    let start = run.samples[0].object.inverse();
    let motion = SceneMotion {
        times: run.samples.iter().map(|s| s.t).collect(),
        q: run.samples.iter().map(|s| s.q.clone()).collect(),
        object: run.samples.iter().map(|s| s.object * start).collect(),
    };
    let sc = &run.scene;
    let fingers: Vec<SceneFinger> = sc
        .contacts
        .iter()
        .map(|(f, p, n)| SceneFinger {
            name: f.as_str(),
            visits: &[],
            contact: (*p, *n),
            path: &[],
        })
        .collect();
    write_scene_glb(
        &GraspScene {
            surface_points: &sc.points,
            surface_normals: &sc.normals,
            surface_triangles: &sc.triangles,
            fingers: &fingers,
            delta_f: 0.0,
            hand,
            q: &run.samples[0].q,
            palm_pose: sc.palm_pose,
            motion: Some(&motion),
        },
        path,
    )
    .map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}
