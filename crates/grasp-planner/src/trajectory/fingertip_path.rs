//! One finger's Cartesian fingertip path (thesis Sec. 3.5), in the targets' frame
//! (`world`, or `object` if the targets are given there), metres.
//!
//! 1. The targets `(p_i, n_i)` (surface points, outward unit normals, in visiting order, the
//!    last one the final contact) are low-pass filtered ([`SpatialFilter`](super::SpatialFilter)).
//! 2. Via points are picked by arc length ([`via_point_indices`]) and lifted off the
//!    surface along their filtered normals: `v_k = p̄_k + (δ_f + r) n̄_k` (`r` =
//!    [`TrajectoryParams::tip_radius`]).
//! 3. **Transfer phase**: a C² [`PathSpline`] from the fingertip's start position through
//!    the lifted via points (leading via points within half a spacing of the start are
//!    dropped), timed by a [`QuinticTimeLaw`] along its parameter. It ends at the
//!    pre-contact point `p_c + (δ_f + r) n_c` above the final contact, at rest.
//! 4. **Approach phase**: the straight segment from the pre-contact point to
//!    `p_c + r n_c`, i.e. along `−n_c`, perpendicular to the surface, timed by a second
//!    quintic law: δ_f shrinks to zero and the fingertip arrives at rest.
//!
//! Both phases start and end at rest, so position, velocity and acceleration are continuous
//! over the whole motion and vanish at both ends.

use grasp_core::{Point3, Vector3};

use super::params::TrajectoryParams;
use super::path_spline::PathSpline;
use super::via_points::via_point_indices;
use crate::error::PlannerError;
use grasp_core::{QUINTIC_PEAK_VELOCITY, QuinticTimeLaw};

/// A point the planner visited: a surface point and its outward unit normal (targets'
/// frame, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceTarget {
    /// The surface point.
    pub position: Point3,
    /// The outward normal (normalised on use; must be non-zero).
    pub normal: Vector3,
}

impl SurfaceTarget {
    /// A target from a point and an outward normal.
    pub fn new(position: Point3, normal: Vector3) -> Self {
        Self { position, normal }
    }
}

/// The Cartesian path of one fingertip (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FingertipPath {
    filtered: Vec<Point3>,
    filtered_normals: Vec<Vector3>,
    via_points: Vec<Point3>,
    spline: PathSpline,
    pre_contact: Point3,
    contact: Point3,
    normal: Vector3,
}

/// The times of the two phases, common to every finger of a hand trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTiming {
    /// The transfer phase, `t ∈ [0, T_transfer]`.
    pub transfer: QuinticTimeLaw,
    /// The approach phase, `t ∈ [T_transfer, T_transfer + T_approach]`.
    pub approach: QuinticTimeLaw,
}

impl PhaseTiming {
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.transfer.duration() + self.approach.duration()
    }
}

impl FingertipPath {
    /// The path from the fingertip's current position `start` through `targets` (same
    /// frame). Errors on an empty target list, non-finite values, zero normals or bad
    /// parameters.
    pub fn new(
        start: Point3,
        targets: &[SurfaceTarget],
        params: &TrajectoryParams,
    ) -> Result<Self, PlannerError> {
        params.validate()?;
        if targets.is_empty() {
            return Err(PlannerError::InvalidParameter {
                name: "targets",
                value: 0.0,
                expected: "at least one target (the final contact)",
            });
        }
        if start.iter().any(|v| !v.is_finite()) {
            return Err(PlannerError::InvalidParameter {
                name: "start fingertip position",
                value: f64::NAN,
                expected: "finite coordinates",
            });
        }
        let points: Vec<Point3> = targets.iter().map(|t| t.position).collect();
        let normals: Vec<Vector3> = targets.iter().map(|t| t.normal).collect();
        let (mut filtered, mut filtered_normals) = (Vec::new(), Vec::new());
        params
            .filter
            .apply(&points, &normals, &mut filtered, &mut filtered_normals)?;
        let mut idx = Vec::new();
        via_point_indices(&filtered, params.via_spacing, &mut idx)?;
        let lift = params.delta_f + params.tip_radius;
        let via_points: Vec<Point3> = idx
            .iter()
            .map(|&i| filtered[i] + lift * filtered_normals[i])
            .collect();
        let last = via_points.len() - 1;
        let first_kept = via_points[..last]
            .iter()
            .position(|v| (v - start).norm() >= 0.5 * params.via_spacing)
            .unwrap_or(last);
        let mut knots = Vec::with_capacity(via_points.len() + 1);
        knots.push(start);
        knots.extend_from_slice(&via_points[first_kept..]);
        let spline = PathSpline::new(&knots)?;
        let normal = *filtered_normals.last().expect("non-empty");
        let contact_surface = *filtered.last().expect("non-empty");
        Ok(Self {
            pre_contact: via_points[last],
            contact: contact_surface + params.tip_radius * normal,
            normal,
            filtered,
            filtered_normals,
            via_points,
            spline,
        })
    }

    /// The filtered target points (on the surface).
    pub fn filtered_points(&self) -> &[Point3] {
        &self.filtered
    }

    /// The filtered, renormalised outward normals.
    pub fn filtered_normals(&self) -> &[Vector3] {
        &self.filtered_normals
    }

    /// The via points, lifted by δ_f (+ tip radius) along their normals; the last one is
    /// the pre-contact point.
    pub fn via_points(&self) -> &[Point3] {
        &self.via_points
    }

    /// Where the fingertip frame ends: the final contact (+ tip radius along the normal).
    pub fn contact(&self) -> Point3 {
        self.contact
    }

    /// The final outward normal `n_c`; the approach direction is `−n_c`.
    pub fn final_normal(&self) -> Vector3 {
        self.normal
    }

    /// The pre-contact point, δ_f above the contact along `n_c`.
    pub fn pre_contact(&self) -> Point3 {
        self.pre_contact
    }

    /// The transfer spline.
    pub fn spline(&self) -> &PathSpline {
        &self.spline
    }

    /// Shortest transfer duration (s) keeping the peak speed ≤ `max_speed`.
    pub fn min_transfer_duration(&self, max_speed: f64) -> f64 {
        QUINTIC_PEAK_VELOCITY * self.spline.length() * self.spline.max_parametric_speed()
            / max_speed
    }

    /// Shortest approach duration (s) keeping the peak speed ≤ `max_speed`.
    pub fn min_approach_duration(&self, max_speed: f64) -> f64 {
        QUINTIC_PEAK_VELOCITY * (self.pre_contact - self.contact).norm() / max_speed
    }

    /// Fingertip position and velocity (m, m/s, the targets' frame) at time `t` (s).
    pub fn sample(&self, t: f64, timing: &PhaseTiming) -> (Point3, Vector3) {
        let t_tr = timing.transfer.duration();
        if t < t_tr {
            let length = self.spline.length();
            let (p, dp, _) = self.spline.evaluate(length * timing.transfer.position(t));
            (p, dp * (length * timing.transfer.velocity(t)))
        } else {
            let ta = t - t_tr;
            let d = self.contact - self.pre_contact;
            (
                self.pre_contact + d * timing.approach.position(ta),
                d * timing.approach.velocity(ta),
            )
        }
    }
}
