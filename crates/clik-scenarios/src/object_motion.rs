//! How a held object is to move: its desired pose and twist over time, relative to the pose
//! it was grasped in (palm frame).

use grasp_core::{Isometry3, QuinticTimeLaw, Translation3, UnitQuaternion, Vector3, Vector6};
use nalgebra::Unit;

use crate::error::{ScenarioError, check_non_negative, check_positive};

/// A rotation of the object about an axis through its centre (palm-frame axis, rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectRotation {
    /// Axis (palm frame; normalised on use, must be non-zero).
    pub axis: [f64; 3],
    /// Angle (rad, right-hand rule about `axis`).
    pub angle: f64,
}

/// One sample of a sampled object path: at time `t` (s from the start) the object's centre
/// is displaced by `displacement` (palm frame, m) from where it was grasped and the object
/// is turned by `rotation_wxyz` (a unit quaternion, palm frame, applied about the centre:
/// `R(t) = ΔR(t) R₀`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectPoseSample {
    /// Time (s, ≥ 0, strictly increasing along the path; the first sample at 0).
    pub t: f64,
    /// Displacement of the centre (palm frame, m).
    pub displacement: [f64; 3],
    /// Rotation `ΔR` as (w, x, y, z); normalised on use (its norm must be 1 ± 1e-3).
    pub rotation_wxyz: [f64; 4],
}

/// The object's motion relative to its grasped pose.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ObjectMotion {
    /// Quintic segments (zero velocity and acceleration at both ends of each), each preceded
    /// by a pause of `pause` s: the translation (skipped when it is exactly zero), then each
    /// rotation in turn, each lasting `segment_duration` s.
    Segments {
        /// Translation of the centre (palm frame, m).
        translation: [f64; 3],
        /// The rotations that follow (palm-frame axes through the centre).
        rotations: Vec<ObjectRotation>,
        /// Duration of each segment (s, > 0).
        segment_duration: f64,
        /// Pause before each segment (s, ≥ 0).
        pause: f64,
    },
    /// A sampled path: displacement interpolated linearly and rotation along the shortest
    /// arc between consecutive samples (the desired twist piecewise constant); held at the
    /// last sample. At least 2 samples; the first at `t = 0` with no displacement and the
    /// identity rotation (within 1e-6), so the path starts where the object was grasped.
    Samples(Vec<ObjectPoseSample>),
}

#[derive(Debug, Clone, Copy)]
enum Segment {
    Translate(Vector3),
    Rotate(Unit<Vector3>, f64),
}

/// A validated [`ObjectMotion`] from a start pose: `desired(t)` gives the pose and twist.
#[derive(Debug, Clone)]
pub(crate) struct ObjectPath {
    start: Isometry3,
    kind: PathKind,
}

#[derive(Debug, Clone)]
enum PathKind {
    Segments {
        pause: f64,
        segments: Vec<(Segment, QuinticTimeLaw)>,
    },
    Samples {
        t: Vec<f64>,
        displacement: Vec<Vector3>,
        rotation: Vec<UnitQuaternion>,
    },
}

impl ObjectPath {
    /// Checks `motion` and starts it at `start` (the object's grasped pose, palm frame).
    pub(crate) fn new(start: Isometry3, motion: &ObjectMotion) -> Result<Self, ScenarioError> {
        let kind = match motion {
            ObjectMotion::Segments {
                translation,
                rotations,
                segment_duration,
                pause,
            } => {
                check_positive("segment_duration", *segment_duration)?;
                check_non_negative("pause", *pause)?;
                if !translation.iter().all(|v| v.is_finite()) {
                    return Err(ScenarioError::NonFinite {
                        what: "object translation",
                    });
                }
                let law = QuinticTimeLaw::new(*segment_duration)?;
                let mut segments = Vec::new();
                let dp = Vector3::from(*translation);
                if dp != Vector3::zeros() {
                    segments.push((Segment::Translate(dp), law));
                }
                for r in rotations {
                    let a = Vector3::from(r.axis);
                    if !(a.iter().all(|v| v.is_finite()) && r.angle.is_finite()) {
                        return Err(ScenarioError::NonFinite {
                            what: "rotation axis or angle",
                        });
                    }
                    let n = a.norm();
                    if n < 1e-12 {
                        return Err(ScenarioError::InvalidParameter {
                            name: "rotation axis norm",
                            value: n,
                            expected: "non-zero",
                        });
                    }
                    segments.push((Segment::Rotate(Unit::new_normalize(a), r.angle), law));
                }
                PathKind::Segments {
                    pause: *pause,
                    segments,
                }
            }
            ObjectMotion::Samples(samples) => sampled(samples)?,
        };
        Ok(Self { start, kind })
    }

    /// The grasped pose the path starts from (palm frame).
    pub(crate) fn start(&self) -> &Isometry3 {
        &self.start
    }

    /// Duration (s): every pause and segment, or the last sample's time.
    pub(crate) fn duration(&self) -> f64 {
        match &self.kind {
            PathKind::Segments { pause, segments } => {
                segments.iter().map(|(_, law)| law.duration() + pause).sum()
            }
            PathKind::Samples { t, .. } => t.last().copied().unwrap_or(0.0),
        }
    }

    /// The desired object pose and twist `[ȯ; ω]` at `t` (palm frame).
    pub(crate) fn desired(&self, t: f64) -> (Isometry3, Vector6) {
        let mut p = self.start.translation.vector;
        let mut v = Vector6::zeros();
        let turn = match &self.kind {
            PathKind::Segments { pause, segments } => {
                let mut r = UnitQuaternion::identity();
                let mut t0 = 0.0;
                for (m, law) in segments {
                    t0 += pause;
                    let (s, sd, _) = law.sample(t - t0);
                    match m {
                        Segment::Translate(dp) => {
                            p += dp * s;
                            v.fixed_rows_mut::<3>(0).axpy(sd, dp, 1.0);
                        }
                        Segment::Rotate(axis, angle) => {
                            r = UnitQuaternion::from_axis_angle(axis, angle * s) * r;
                            v.fixed_rows_mut::<3>(3)
                                .axpy(sd * angle, &axis.into_inner(), 1.0);
                        }
                    }
                    t0 += law.duration();
                }
                r
            }
            PathKind::Samples {
                t: times,
                displacement,
                rotation,
            } => {
                let last = times.len() - 1;
                if t >= times[last] {
                    p += displacement[last];
                    rotation[last]
                } else {
                    let k = times.partition_point(|&tk| tk <= t).saturating_sub(1);
                    let h = times[k + 1] - times[k];
                    let a = ((t - times[k]) / h).clamp(0.0, 1.0);
                    let dv = (displacement[k + 1] - displacement[k]) / h;
                    let w = (rotation[k + 1] * rotation[k].inverse()).scaled_axis() / h;
                    p += displacement[k] + dv * (a * h);
                    v.fixed_rows_mut::<3>(0).copy_from(&dv);
                    v.fixed_rows_mut::<3>(3).copy_from(&w);
                    UnitQuaternion::from_scaled_axis(w * (a * h)) * rotation[k]
                }
            }
        };
        (
            Isometry3::from_parts(Translation3::from(p), turn * self.start.rotation),
            v,
        )
    }
}

fn sampled(samples: &[ObjectPoseSample]) -> Result<PathKind, ScenarioError> {
    if samples.len() < 2 {
        return Err(ScenarioError::InvalidParameter {
            name: "object path samples",
            value: samples.len() as f64,
            expected: "at least 2 samples",
        });
    }
    let mut t = Vec::with_capacity(samples.len());
    let mut displacement = Vec::with_capacity(samples.len());
    let mut rotation = Vec::with_capacity(samples.len());
    for (k, s) in samples.iter().enumerate() {
        let finite = std::iter::once(s.t)
            .chain(s.displacement)
            .chain(s.rotation_wxyz)
            .all(f64::is_finite);
        if !finite {
            return Err(ScenarioError::NonFinite {
                what: "object path sample",
            });
        }
        if let Some(&before) = t.last()
            && s.t <= before
        {
            return Err(ScenarioError::InvalidParameter {
                name: "object path sample time (not after the previous sample)",
                value: s.t,
                expected: "strictly increasing times",
            });
        }
        let [w, x, y, z] = s.rotation_wxyz;
        let q = nalgebra::Quaternion::new(w, x, y, z);
        if (q.norm() - 1.0).abs() > 1e-3 {
            return Err(ScenarioError::InvalidParameter {
                name: "object path sample quaternion norm",
                value: q.norm(),
                expected: "a unit quaternion (norm 1 +- 1e-3), written w, x, y, z",
            });
        }
        let q = UnitQuaternion::from_quaternion(q);
        let d = Vector3::from(s.displacement);
        if k == 0 {
            if s.t != 0.0 {
                return Err(ScenarioError::InvalidParameter {
                    name: "first object path sample time",
                    value: s.t,
                    expected: "0 (the path starts where the object was grasped)",
                });
            }
            let off = d.norm().max(q.angle());
            if off > 1e-6 {
                return Err(ScenarioError::InvalidParameter {
                    name: "first object path sample's displacement or rotation angle",
                    value: off,
                    expected: "0: displacement (0, 0, 0) and rotation (1, 0, 0, 0), the grasped pose",
                });
            }
        }
        t.push(s.t);
        displacement.push(d);
        rotation.push(q);
    }
    Ok(PathKind::Samples {
        t,
        displacement,
        rotation,
    })
}
