//! What a held object is to do (`grasp manipulate --task`): lift, rotate, lift and turn, or a
//! sampled path read from a file, in `world` axes about the object's centre of mass, and its
//! motion in the hand's base frame for the CLIK.

use std::fs;
use std::path::Path;

use clik_scenarios::hand_object::{ObjectMotion, ObjectPoseSample, ObjectRotation};
use grasp_core::{Isometry3, UnitQuaternion, Vector3};
use grasp_pipeline::PipelineError;
use serde::Serialize;

use crate::manipulation_report::io_err;

/// What the object is to do, in `world` (z up), about its centre of mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "task")]
pub enum ManipulationTask {
    /// Raise the object by `height` (m) along world z.
    Lift {
        /// Height (m).
        height: f64,
    },
    /// Turn it by `angle` (rad) about `axis` (world, through the centre of mass).
    Rotate {
        /// Axis (world; normalised on use).
        axis: [f64; 3],
        /// Angle (rad, right-hand rule).
        angle: f64,
    },
    /// Lift, then turn.
    LiftAndTurn {
        /// Height (m).
        height: f64,
        /// Axis (world).
        axis: [f64; 3],
        /// Angle (rad).
        angle: f64,
    },
    /// A sampled path: displacement of the centre and rotation, both in `world`, relative to
    /// the grasped pose (the first sample at t = 0 with none).
    Path {
        /// The samples.
        samples: Vec<ObjectPoseSample>,
    },
}

impl ManipulationTask {
    /// The task's name (`lift`, `rotate`, `lift-and-turn`, `path`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lift { .. } => "lift",
            Self::Rotate { .. } => "rotate",
            Self::LiftAndTurn { .. } => "lift-and-turn",
            Self::Path { .. } => "path",
        }
    }

    /// Reads a path file: CSV with the header `t,x,y,z,qw,qx,qy,qz` (s; the centre's
    /// displacement in m and the rotation as a unit quaternion, both in `world`, relative to
    /// the grasped pose; `#` lines are comments), or JSON, an array of
    /// `{"t": …, "displacement": [x, y, z], "rotation_wxyz": [w, x, y, z]}`. The samples'
    /// rules (first at 0 with no motion, increasing times, unit quaternions) are checked when
    /// the task runs.
    pub fn from_file(path: &Path) -> Result<Self, PipelineError> {
        let text = fs::read_to_string(path).map_err(io_err(path))?;
        let bad = |message: String| PipelineError::Usage {
            message: format!("--task {}: {message}", path.display()),
        };
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let samples: Vec<ObjectPoseSample> = if is_json {
            serde_json::from_str(&text).map_err(|e| PipelineError::Json {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?
        } else {
            let mut lines = text
                .lines()
                .enumerate()
                .map(|(i, l)| (i + 1, l.trim()))
                .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
            let header: Vec<String> = lines
                .next()
                .ok_or_else(|| bad("empty file".into()))?
                .1
                .split(',')
                .map(|s| s.trim().to_ascii_lowercase())
                .collect();
            if header != ["t", "x", "y", "z", "qw", "qx", "qy", "qz"] {
                return Err(bad(format!(
                    "the header is `{}`; a path file starts `t,x,y,z,qw,qx,qy,qz`",
                    header.join(",")
                )));
            }
            lines
                .map(|(n, l)| {
                    let v: Vec<f64> = l
                        .split(',')
                        .map(|s| s.trim().parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(format!("line {n}: {e}")))?;
                    if v.len() != 8 {
                        return Err(bad(format!("line {n} has {} values, not 8", v.len())));
                    }
                    Ok(ObjectPoseSample {
                        t: v[0],
                        displacement: [v[1], v[2], v[3]],
                        rotation_wxyz: [v[4], v[5], v[6], v[7]],
                    })
                })
                .collect::<Result<_, _>>()?
        };
        Ok(Self::Path { samples })
    }

    /// The motion in the hand's base frame (`r_wb`: the base frame's orientation in world).
    fn motion(&self, r_wb: &UnitQuaternion, duration: f64, pause: f64) -> ObjectMotion {
        let to_base = |v: [f64; 3]| {
            let b = r_wb.inverse() * Vector3::from(v);
            [b.x, b.y, b.z]
        };
        let segments =
            |translation: [f64; 3], rotations: Vec<ObjectRotation>| ObjectMotion::Segments {
                translation,
                rotations,
                segment_duration: duration,
                pause,
            };
        match self {
            Self::Lift { height } => segments(to_base([0.0, 0.0, *height]), vec![]),
            Self::Rotate { axis, angle } => segments(
                [0.0; 3],
                vec![ObjectRotation {
                    axis: to_base(*axis),
                    angle: *angle,
                }],
            ),
            Self::LiftAndTurn {
                height,
                axis,
                angle,
            } => segments(
                to_base([0.0, 0.0, *height]),
                vec![ObjectRotation {
                    axis: to_base(*axis),
                    angle: *angle,
                }],
            ),
            Self::Path { samples } => ObjectMotion::Samples(
                samples
                    .iter()
                    .map(|s| {
                        let [w, x, y, z] = s.rotation_wxyz;
                        let q = nalgebra::Quaternion::new(w, x, y, z);
                        let n = q.norm();
                        // Conjugated into the base frame; a non-unit quaternion keeps its
                        // norm so that the motion's check reports it.
                        let b = if n > 0.0 {
                            let u = UnitQuaternion::from_quaternion(q);
                            let r = r_wb.inverse() * u * r_wb;
                            [r.w * n, r.i * n, r.j * n, r.k * n]
                        } else {
                            s.rotation_wxyz
                        };
                        ObjectPoseSample {
                            t: s.t,
                            displacement: to_base(s.displacement),
                            rotation_wxyz: b,
                        }
                    })
                    .collect(),
            ),
        }
    }
}

impl ManipulationTask {
    /// The task as an [`ObjectMotion`] of the hand's base frame (`base_in_world`: that frame
    /// in `world`), each segment `segment_duration` s after a `pause`.
    pub fn motion_in_base(
        &self,
        base_in_world: &Isometry3,
        segment_duration: f64,
        pause: f64,
    ) -> ObjectMotion {
        self.motion(&base_in_world.rotation, segment_duration, pause)
    }
}
