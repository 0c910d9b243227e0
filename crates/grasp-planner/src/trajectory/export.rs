//! Exports of a [`HandTrajectory`]: JSON shaped like a ROS 2 `trajectory_msgs/msg/JointTrajectory`
//! (as rosbridge / `ros2 topic pub` YAML would spell it) and CSV time histories.
//!
//! **JSON** ([`JointTrajectoryMsg`]): `header.{stamp.{sec, nanosec}, frame_id}` (the palm
//! link, the hand's `base` frame; stamp 0 = "start now"), `joint_names` (hand-model's full
//! configuration order), and `points[]` with `positions` (rad or m), `velocities` (rad/s or
//! m/s), `accelerations` (rad/s² or m/s²), `effort` (empty: not specified, as ROS allows) and
//! `time_from_start` as ROS 2's `builtin_interfaces/Duration` `{sec, nanosec}` (ROS 1
//! spelled it `{secs, nsecs}`; we follow ROS 2).
//!
//! **CSV** (comma-separated, `#` comment lines naming the frame and units, a header line,
//! one row per sample): [`HandTrajectory::write_joint_csv`] writes `t` then one column per
//! joint name; [`HandTrajectory::write_fingertip_csv`] writes `t` then, per moving finger
//! `<f>`, `<f>_x,<f>_y,<f>_z,<f>_vx,<f>_vy,<f>_vz` (planned fingertip position and velocity,
//! `world` frame, m and m/s).
//!
//! **Numbers** in both: 10 significant digits ([`SIGNIFICANT_DIGITS`]; 0.1 nm at 1 m, far
//! below the IK tolerance), the shortest text of that rounded value (in the CSV, scientific
//! notation below 1e-4), and no negative zero.

use std::io::Write;

use serde::{Deserialize, Serialize};

use super::joint_trajectory::HandTrajectory;
use crate::error::PlannerError;

/// Significant digits of every number the exports write.
pub const SIGNIFICANT_DIGITS: i32 = 10;

/// `x` rounded to [`SIGNIFICANT_DIGITS`] significant digits, `-0` as `0`.
pub fn significant(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { 0.0 } else { x };
    }
    let magnitude = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(SIGNIFICANT_DIGITS - 1 - magnitude);
    let r = (x * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

/// `x` to [`SIGNIFICANT_DIGITS`] as CSV text: plain decimals, scientific notation below 1e-4
/// and from 1e15 (so no number is a long run of zeros).
fn csv_number(x: f64) -> String {
    let r = significant(x);
    if r != 0.0 && (r.abs() < 1e-4 || r.abs() >= 1e15) {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

/// ROS 2 `builtin_interfaces/Time` (s + ns).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RosTime {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1e9`.
    pub nanosec: u32,
}

/// ROS 2 `builtin_interfaces/Duration` (s + ns, `nanosec ∈ [0, 1e9)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RosDuration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1e9`.
    pub nanosec: u32,
}

impl RosDuration {
    /// The duration of `seconds` (≥ 0), rounded to the nearest nanosecond.
    pub fn from_secs_f64(seconds: f64) -> Self {
        let total = (seconds.max(0.0) * 1e9).round() as u64;
        Self {
            sec: (total / 1_000_000_000) as i32,
            nanosec: (total % 1_000_000_000) as u32,
        }
    }

    /// The duration in seconds.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// ROS 2 `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RosHeader {
    /// Time stamp (0: start when received).
    pub stamp: RosTime,
    /// Frame of the data (the palm link).
    pub frame_id: String,
}

/// ROS 2 `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Joint positions, in `joint_names` order (rad or m).
    pub positions: Vec<f64>,
    /// Joint velocities (rad/s or m/s).
    pub velocities: Vec<f64>,
    /// Joint accelerations (rad/s² or m/s²).
    pub accelerations: Vec<f64>,
    /// Joint efforts (empty: not specified).
    pub effort: Vec<f64>,
    /// Time of this point from the trajectory's start.
    pub time_from_start: RosDuration,
}

/// ROS 2 `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryMsg {
    /// Header (frame = palm link).
    pub header: RosHeader,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Trajectory points.
    pub points: Vec<JointTrajectoryPoint>,
}

impl HandTrajectory {
    /// The trajectory as a ROS 2 `JointTrajectory` message.
    pub fn to_joint_trajectory_msg(&self) -> JointTrajectoryMsg {
        JointTrajectoryMsg {
            header: RosHeader {
                stamp: RosTime::default(),
                frame_id: self.base_frame.clone(),
            },
            joint_names: self.joint_names.clone(),
            points: self
                .times
                .iter()
                .zip(self.positions.iter().zip(&self.velocities))
                .zip(&self.accelerations)
                .map(|((&t, (p, v)), a)| JointTrajectoryPoint {
                    positions: p.iter().map(|&x| significant(x)).collect(),
                    velocities: v.iter().map(|&x| significant(x)).collect(),
                    accelerations: a.iter().map(|&x| significant(x)).collect(),
                    effort: Vec::new(),
                    time_from_start: RosDuration::from_secs_f64(t),
                })
                .collect(),
        }
    }

    /// Writes the ROS 2 `JointTrajectory` JSON (pretty-printed) to `w`.
    pub fn write_json<W: Write>(&self, mut w: W) -> Result<(), PlannerError> {
        serde_json::to_writer_pretty(&mut w, &self.to_joint_trajectory_msg())?;
        writeln!(w)?;
        Ok(())
    }

    /// Writes `t,<joint names…>` and one row of joint positions per sample.
    pub fn write_joint_csv<W: Write>(&self, mut w: W) -> Result<(), PlannerError> {
        writeln!(
            w,
            "# joint positions (rad; m for prismatic joints) over time t (s); hand-model's joint order"
        )?;
        write!(w, "t")?;
        for n in &self.joint_names {
            write!(w, ",{n}")?;
        }
        writeln!(w)?;
        for (t, q) in self.times.iter().zip(&self.positions) {
            write!(w, "{}", csv_number(*t))?;
            for v in q {
                write!(w, ",{}", csv_number(*v))?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// Writes `t` and, per moving finger, its planned fingertip position and velocity
    /// (`world`): `<f>_x,<f>_y,<f>_z,<f>_vx,<f>_vy,<f>_vz`.
    pub fn write_fingertip_csv<W: Write>(&self, mut w: W) -> Result<(), PlannerError> {
        writeln!(
            w,
            "# planned fingertip positions (m) and velocities (m/s) in world (the table frame, z up) over time t (s)"
        )?;
        write!(w, "t")?;
        for f in &self.fingertips {
            for c in ["x", "y", "z", "vx", "vy", "vz"] {
                write!(w, ",{}_{c}", f.name)?;
            }
        }
        writeln!(w)?;
        for (k, t) in self.times.iter().enumerate() {
            write!(w, "{}", csv_number(*t))?;
            for f in &self.fingertips {
                let (p, v) = (f.positions[k], f.velocities[k]);
                for x in [p.x, p.y, p.z, v.x, v.y, v.z] {
                    write!(w, ",{}", csv_number(x))?;
                }
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_ten_significant_digits_and_no_negative_zero() {
        assert_eq!(significant(0.1 + 0.2), 0.3);
        assert_eq!(significant(-1e-30 * 0.0), 0.0);
        assert!(significant(-0.0).is_sign_positive());
        assert_eq!(significant(123456.78901234), 123456.789);
        assert_eq!(significant(-2.718281828459045e-7), -2.718281828e-7);
        assert_eq!(format!("{}", significant(1.0 / 3.0)), "0.3333333333");
        assert_eq!(csv_number(1.234567890123e-17), "1.23456789e-17");
        assert_eq!(csv_number(-0.0), "0");
        assert_eq!(csv_number(0.25), "0.25");
    }

    #[test]
    fn durations() {
        let d = RosDuration::from_secs_f64(1.25);
        assert_eq!((d.sec, d.nanosec), (1, 250_000_000));
        assert!((RosDuration::from_secs_f64(0.07).as_secs_f64() - 0.07).abs() < 1e-12);
        assert_eq!(RosDuration::from_secs_f64(-1.0), RosDuration::default());
    }
}
