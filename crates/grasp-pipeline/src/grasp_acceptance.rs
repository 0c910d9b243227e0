//! Whether a planned grasp is one a user can execute: the acceptance test every visual
//! grasp passes before it is called a success ([`accept_grasp`]).
//!
//! A grasp is **accepted** only if every check holds:
//! - `unreachable`: every fingertip reaches its floating and touching points from the final
//!   palm pose ([`VisualGrasp::reachable`]);
//! - `no_trajectory`: the fingertip and joint trajectories were planned and, with
//!   [`TrajectoryParams::check_collisions`](grasp_planner::TrajectoryParams) on (the
//!   pipeline's default), checked free of link collisions at every sample;
//! - `contact_off_surface`: every contact lies within
//!   [`AcceptanceParams::surface_tolerance`] of the reconstructed surface (the triangulated
//!   reticulum);
//! - `weak_closure`: the planar Q3 of Table 3.1's conventions (`quality.q3_epsilon`) is at
//!   least [`AcceptanceParams::min_q3`] — force closure with margin;
//! - `not_force_closure_3d`: the contacts are force closure in 3-D as hard fingers with
//!   friction [`AcceptanceParams::friction`] ([`grasp_quality::force_closure`], decided
//!   exactly);
//! - `below_table`: no contact below the table plane, and no link of the hand (its collision
//!   bounds, palm included) below it at any trajectory sample (or at the final
//!   configuration when there is no trajectory), by more than
//!   [`AcceptanceParams::table_tolerance`].
//!
//! Frames: everything is in `world` (z up, the table at `table_height`), lengths in metres.

use grasp_core::{Point3, Vector3};
use grasp_quality::{QualityWorkspace, hard_finger_force_closure};
use hand_model::Hand;
use serde::Serialize;

use crate::error::PipelineError;
use crate::visual_grasp::VisualGrasp;
use recon::point_to_mesh_distances;

/// Thresholds of [`accept_grasp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptanceParams {
    /// Smallest accepted planar Q3 (default 0.1: a fifth of the 0.5 of an ideal equilateral
    /// planar grasp with μ = 0.5; the serial search reaches 0.4–0.6 on the development
    /// objects, a failed grasp is at or near 0).
    pub min_q3: f64,
    /// Friction coefficient of the 3-D hard-finger force-closure check (default 0.5, the
    /// value of Q3's convention).
    pub friction: f64,
    /// Largest accepted distance from a contact to the reconstructed surface (m, default
    /// 2 mm: sub-grid contacts lie on local quadric patches between the grid points).
    pub surface_tolerance: f64,
    /// How far a contact or a link bound may dip below the table plane (m, default 1 mm).
    pub table_tolerance: f64,
}

impl Default for AcceptanceParams {
    fn default() -> Self {
        Self {
            min_q3: 0.1,
            friction: 0.5,
            surface_tolerance: 0.002,
            table_tolerance: 0.001,
        }
    }
}

/// `ok` (accepted) or `failed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspStatus {
    /// Every check of [`accept_grasp`] holds.
    Ok,
    /// At least one check failed; the reasons say which.
    Failed,
}

impl GraspStatus {
    /// The name in `grasp.json` (`ok`, `failed`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Failed => "failed",
        }
    }
}

/// Machine-readable code of a failed check (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ReasonCode {
    /// A fingertip does not reach its floating or touching point from the palm.
    Unreachable,
    /// No trajectory (IK failure, or a link collision along it).
    NoTrajectory,
    /// A contact is farther than the tolerance from the reconstructed surface.
    ContactOffSurface,
    /// Planar Q3 below the threshold.
    WeakClosure,
    /// Not force closure in 3-D as hard fingers.
    NotForceClosure3d,
    /// A contact or a link below the table plane.
    BelowTable,
}

impl ReasonCode {
    /// The code as written in `grasp.json` (`below_table`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Unreachable => "unreachable",
            Self::NoTrajectory => "no_trajectory",
            Self::ContactOffSurface => "contact_off_surface",
            Self::WeakClosure => "weak_closure",
            Self::NotForceClosure3d => "not_force_closure3d",
            Self::BelowTable => "below_table",
        }
    }
}

/// One failed check: its code and a sentence with the numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RejectReason {
    /// The check.
    pub code: ReasonCode,
    /// What failed, with the measured value and the threshold.
    pub message: String,
}

/// The measured values behind the verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AcceptanceChecks {
    /// Planar Q3 (Table 3.1 conventions).
    pub q3_epsilon: f64,
    /// 3-D hard-finger force closure.
    pub force_closure_3d: bool,
    /// Largest contact-to-surface distance (m).
    pub max_contact_surface_distance_m: f64,
    /// Lowest contact height above the table (m).
    pub min_contact_height_m: f64,
    /// Lowest point of the hand's link bounds above the table over the trajectory (m).
    pub min_link_height_m: f64,
}

/// The verdict of [`accept_grasp`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspAcceptance {
    /// `ok` or `failed`.
    pub status: GraspStatus,
    /// Every failed check (empty when `ok`).
    pub reasons: Vec<RejectReason>,
    /// The measured values.
    pub checks: AcceptanceChecks,
}

impl GraspAcceptance {
    /// Whether the grasp was accepted.
    pub fn is_ok(&self) -> bool {
        self.status == GraspStatus::Ok
    }

    /// The reasons as one line (`code: message; …`).
    pub fn summary(&self) -> String {
        self.reasons
            .iter()
            .map(|r| format!("{}: {}", r.code.as_str(), r.message))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Judges `grasp` (planned with `hand` over a table at `z = table_height`) by every check of
/// the module doc. Errors only on invalid parameters or a grasp without contacts.
pub fn accept_grasp(
    grasp: &VisualGrasp,
    hand: &Hand,
    table_height: f64,
    params: &AcceptanceParams,
) -> Result<GraspAcceptance, PipelineError> {
    for (name, v) in [
        ("min_q3", params.min_q3),
        ("friction", params.friction),
        ("surface_tolerance", params.surface_tolerance),
        ("table_tolerance", params.table_tolerance),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(PipelineError::Usage {
                message: format!("acceptance parameter {name} = {v}: expected finite and >= 0"),
            });
        }
    }
    if grasp.contacts.is_empty() {
        return Err(PipelineError::Usage {
            message: "the grasp has no contacts".into(),
        });
    }
    let mut reasons = Vec::new();
    let mut fail = |code, message: String| reasons.push(RejectReason { code, message });

    if !grasp.reachable {
        fail(
            ReasonCode::Unreachable,
            "a fingertip does not reach its floating or touching point from the final palm pose"
                .into(),
        );
    }
    if let Err(e) = &grasp.trajectory {
        fail(ReasonCode::NoTrajectory, format!("no trajectory: {e}"));
    }

    // Contacts on the reconstructed surface.
    let points: Vec<Point3> = grasp.contacts.iter().map(|c| c.0).collect();
    let triangles: Vec<[u32; 3]> = grasp
        .triangles
        .iter()
        .map(|t| t.map(|i| i as u32))
        .collect();
    let off_surface = if triangles.is_empty() {
        f64::INFINITY
    } else {
        point_to_mesh_distances(&points, &grasp.surface.points, &triangles)?.1
    };
    if off_surface.is_nan() || off_surface > params.surface_tolerance {
        fail(
            ReasonCode::ContactOffSurface,
            format!(
                "a contact is {:.1} mm from the reconstructed surface (tolerance {:.1} mm)",
                off_surface * 1e3,
                params.surface_tolerance * 1e3
            ),
        );
    }

    let q3 = grasp.quality.q3_epsilon;
    if q3.is_nan() || q3 < params.min_q3 {
        fail(
            ReasonCode::WeakClosure,
            format!(
                "planar Q3 {q3:.3} is below the accepted {:.3} (not force closure with margin)",
                params.min_q3
            ),
        );
    }

    let fc3d = force_closure_3d(grasp, params.friction)?;
    if !fc3d {
        fail(
            ReasonCode::NotForceClosure3d,
            format!(
                "the {} contacts are not force closure in 3-D as hard fingers with mu = {}",
                grasp.contacts.len(),
                params.friction
            ),
        );
    }

    let min_contact = points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min) - table_height;
    let min_link = lowest_link_point(grasp, hand)? - table_height;
    if min_contact < -params.table_tolerance || min_link < -params.table_tolerance {
        fail(
            ReasonCode::BelowTable,
            format!(
                "below the table: lowest contact {:.1} mm, lowest point of the hand {:.1} mm \
                 from the table plane (tolerance {:.1} mm)",
                min_contact * 1e3,
                min_link * 1e3,
                params.table_tolerance * 1e3
            ),
        );
    }

    Ok(GraspAcceptance {
        status: if reasons.is_empty() {
            GraspStatus::Ok
        } else {
            GraspStatus::Failed
        },
        reasons,
        checks: AcceptanceChecks {
            q3_epsilon: q3,
            force_closure_3d: fc3d,
            max_contact_surface_distance_m: off_surface,
            min_contact_height_m: min_contact,
            min_link_height_m: min_link,
        },
    })
}

/// 3-D hard-finger force closure of the grasp's contacts about the surface's volume centroid.
fn force_closure_3d(grasp: &VisualGrasp, friction: f64) -> Result<bool, PipelineError> {
    let com = grasp
        .surface
        .centroid()
        .unwrap_or(grasp.preshape.ellipsoid.center);
    contacts_force_closure_3d(&grasp.contacts, com, friction)
}

/// Whether `contacts` (points and outward normals, `world`) are force closure in 3-D as
/// hard fingers with friction `friction`, torques about `com` (decided exactly,
/// [`grasp_quality::force_closure`] with 8-edge cones).
pub(crate) fn contacts_force_closure_3d(
    contacts: &[(Point3, grasp_core::Unit<Vector3>)],
    com: Point3,
    friction: f64,
) -> Result<bool, PipelineError> {
    let mut ws = QualityWorkspace::new();
    Ok(hard_finger_force_closure(contacts, com, friction, &mut ws)?)
}

/// The lowest world z of the hand's link bounds over the trajectory's samples (each sample
/// with its palm pose), or at the grasp's configuration when there is no trajectory.
fn lowest_link_point(grasp: &VisualGrasp, hand: &Hand) -> Result<f64, PipelineError> {
    let samples: Vec<&[f64]> = match &grasp.trajectory {
        Ok(t) if t.positions.first().is_some_and(|q| q.len() == hand.dof()) => {
            t.positions.iter().map(Vec::as_slice).collect()
        }
        _ => vec![grasp.q.as_slice()],
    };
    let mut lowest = f64::INFINITY;
    for q in samples {
        let mut poses = hand.link_poses(q)?;
        // Link poses are in the root link's frame; the palm pose places the palm link.
        let base = hand.base_in_world(&poses, &grasp.palm_pose);
        for p in &mut poses {
            *p = base * *p;
        }
        for bounds in hand.placed_bounds(&poses) {
            for b in bounds {
                let (p, radius) = b.lowest_along(&Vector3::z());
                let z = p.z - radius;
                lowest = lowest.min(z);
            }
        }
    }
    Ok(lowest)
}

#[cfg(test)]
mod tests {
    use super::ReasonCode;

    #[test]
    fn reason_codes_read_as_they_serialise() {
        for code in [
            ReasonCode::Unreachable,
            ReasonCode::NoTrajectory,
            ReasonCode::ContactOffSurface,
            ReasonCode::WeakClosure,
            ReasonCode::NotForceClosure3d,
            ReasonCode::BelowTable,
        ] {
            assert_eq!(serde_json::to_value(code).unwrap(), code.as_str());
        }
    }
}
