//! Paths for the object position: line and arc segments driven by quintic time laws, pauses,
//! and a sequence of them (Sec. 4.5, Fig. 4.4).

use grasp_core::{Unit, UnitQuaternion, Vector3};

use crate::error::{ClikError, check_non_negative, check_positive};
use grasp_core::QuinticTimeLaw;

/// A geometric segment `p(s)`, `s ∈ [0, 1]`, in the frame its points are given in (`base`).
#[derive(Debug, Clone, PartialEq)]
pub enum Segment {
    /// Straight line from `from` to `to` (m).
    Line {
        /// Start point (m).
        from: Vector3,
        /// End point (m).
        to: Vector3,
    },
    /// Circular arc: `from` rotated about the line through `center` along `axis` by
    /// `s · angle` (rad, right-hand rule).
    Arc {
        /// Arc centre (m).
        center: Vector3,
        /// Start point (m); the radius is `‖from − center‖` projected off the axis.
        from: Vector3,
        /// Rotation axis (unit).
        axis: Unit<Vector3>,
        /// Swept angle (rad), sign by the right-hand rule about `axis`.
        angle: f64,
    },
    /// Stay at a point.
    Pause {
        /// The point (m).
        at: Vector3,
    },
}

impl Segment {
    /// `(p, dp/ds, d²p/ds²)`.
    pub fn eval(&self, s: f64) -> (Vector3, Vector3, Vector3) {
        match self {
            Segment::Line { from, to } => {
                let d = to - from;
                (from + d * s, d, Vector3::zeros())
            }
            Segment::Arc {
                center,
                from,
                axis,
                angle,
            } => {
                let r0 = from - center;
                let rot = UnitQuaternion::from_axis_angle(axis, s * angle);
                let r = rot * r0;
                let a = axis.into_inner();
                let dp = a.cross(&r) * *angle;
                let ddp = a.cross(&a.cross(&r)) * (angle * angle);
                (center + r, dp, ddp)
            }
            Segment::Pause { at } => (*at, Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// The end point.
    pub fn end(&self) -> Vector3 {
        self.eval(1.0).0
    }

    /// The start point.
    pub fn start(&self) -> Vector3 {
        self.eval(0.0).0
    }
}

/// A desired position, velocity and acceleration (m, m/s, m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Position.
    pub position: Vector3,
    /// Velocity.
    pub velocity: Vector3,
    /// Acceleration.
    pub acceleration: Vector3,
}

/// A sequence of segments, each over its own duration with a quintic time law (pauses are
/// constant). Continuity is checked at construction (each segment starts where the previous
/// one ended, to 1e-9 m).
#[derive(Debug, Clone, PartialEq)]
pub struct SequencedPath {
    items: Vec<(Segment, QuinticTimeLaw)>,
    starts: Vec<f64>,
    total: f64,
}

impl SequencedPath {
    /// Builds a path from `(segment, duration)` pairs (durations > 0).
    ///
    /// ```
    /// use grasp_core::Vector3;
    /// use clik::{Segment, SequencedPath};
    /// let a = Vector3::zeros();
    /// let b = Vector3::new(1.0, 0.0, 0.0);
    /// let path = SequencedPath::new(vec![
    ///     (Segment::Pause { at: a }, 1.0),
    ///     (Segment::Line { from: a, to: b }, 10.0),
    /// ])?;
    /// assert_eq!(path.duration(), 11.0);
    /// assert!((path.sample(11.0).position - b).norm() < 1e-15);
    /// assert!((path.sample(6.0).position.x - 0.5).abs() < 1e-15);
    /// # Ok::<(), clik::ClikError>(())
    /// ```
    pub fn new(items: Vec<(Segment, f64)>) -> Result<Self, ClikError> {
        if items.is_empty() {
            return Err(ClikError::InvalidParameter {
                name: "path",
                value: 0.0,
                expected: "at least one segment",
            });
        }
        let mut out = Vec::with_capacity(items.len());
        let mut starts = Vec::with_capacity(items.len());
        let mut t = 0.0;
        let mut prev_end: Option<Vector3> = None;
        for (seg, dur) in items {
            check_positive("segment duration", dur)?;
            if let Segment::Arc { angle, .. } = &seg {
                if !angle.is_finite() {
                    return Err(ClikError::NonFinite { what: "arc angle" });
                }
            }
            let start = seg.start();
            if start.iter().any(|v| !v.is_finite()) {
                return Err(ClikError::NonFinite {
                    what: "segment point",
                });
            }
            if let Some(p) = prev_end {
                let gap = (p - start).norm();
                check_non_negative("segment gap", gap)?;
                if gap > 1e-9 {
                    return Err(ClikError::InvalidParameter {
                        name: "segment gap (m)",
                        value: gap,
                        expected: "each segment starts where the previous ended",
                    });
                }
            }
            prev_end = Some(seg.end());
            starts.push(t);
            t += dur;
            out.push((seg, QuinticTimeLaw::new(dur)?));
        }
        Ok(Self {
            items: out,
            starts,
            total: t,
        })
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.total
    }

    /// The segments and their time laws.
    pub fn segments(&self) -> impl Iterator<Item = &(Segment, QuinticTimeLaw)> {
        self.items.iter()
    }

    /// Position, velocity and acceleration at time `t` (clamped to `[0, duration]`).
    pub fn sample(&self, t: f64) -> PathSample {
        let t = t.clamp(0.0, self.total);
        let idx: usize = self
            .starts
            .iter()
            .rposition(|&s| s <= t)
            .unwrap_or_default();
        let (seg, law) = &self.items[idx];
        let (s, sd, sdd) = law.sample(t - self.starts[idx]);
        let (p, dp, ddp) = seg.eval(s);
        PathSample {
            position: p,
            velocity: dp * sd,
            acceleration: ddp * (sd * sd) + dp * sdd,
        }
    }
}
