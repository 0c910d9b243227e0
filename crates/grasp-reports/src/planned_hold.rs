//! A planned grasp made ready for the CLIK: the configuration at the end of its trajectory,
//! the object frame (origin at the reconstruction's centre of mass, `world`'s axes) in the
//! hand's base frame, and one quadric patch per contact fitted to the reconstructed surface
//! offset by the finger's tip radius — the surface the tip centre moves on.

use std::sync::Arc;

use clik_scenarios::held_grasp::{HeldContact, HeldGrasp};
use clik_scenarios::sliding_contact::{ContactChart, PatchAtlas, Sliding};
use contact_kinematics::{QuadricPatch, QuadricPatchParams};
use grasp_core::{Isometry3, Point3, SurfaceGrid, Translation3, UnitQuaternion};
use grasp_pipeline::PipelineError;
use grasp_pipeline::grasp_planner::tip_radius;
use hand_model::Hand;

use crate::planned_grasp_folder::PlannedGraspFolder;

/// The surface in the object frame (origin at the centre of mass, `world` axes).
fn object_frame_grid(grid: &SurfaceGrid, com: &Point3) -> SurfaceGrid {
    SurfaceGrid {
        points: grid.points.iter().map(|p| Point3::from(p - com)).collect(),
        normals: grid.normals.clone(),
        neighbours: grid.neighbours.clone(),
    }
}

/// A planned grasp made ready for the CLIK: the [`HeldGrasp`] (configuration at the end of
/// the trajectory, object pose in the hand's base frame, one [`QuadricPatch`] per contact)
/// and the frames around it.
#[derive(Debug)]
pub struct PlannedHold {
    /// The grasp for [`clik_scenarios::hand_object::HandScenario::holding`].
    pub held: HeldGrasp,
    /// The hand's base frame in `world`.
    pub base_in_world: Isometry3,
    /// The object frame in `world` (origin at the centre of mass, `world`'s axes).
    pub object_in_world: Isometry3,
    /// Each contact's patch (object frame), `held.contacts` order: fitted to the
    /// reconstructed surface offset outward by the finger's tip radius, the surface its tip
    /// centre (the forward kinematics' tip point) moves on.
    pub patches: Vec<QuadricPatch>,
    /// Each finger's tip radius (m; grasp-planner's [`tip_radius`]).
    pub tip_radii: Vec<f64>,
    /// The reconstructed surface in the object frame.
    pub object_grid: SurfaceGrid,
}

/// How the fingertips hold the object during a manipulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HoldContacts {
    /// Hard fingers (point contacts with friction): each contact keeps its material point.
    #[default]
    HardFinger,
    /// Sliding contacts (point contacts without friction, thesis Sec. 4.5 c): each contact may
    /// slide over the reconstructed surface, re-fitted patch by patch, held near where it was
    /// seated (the planned touching point, or within 1 mm of it when a joint limit stopped
    /// the seating) by the lowest-priority sliding-contact task.
    Sliding,
}

/// Why a [`PlannedHold`] could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlannedHoldError {
    /// The folder and the hand do not fit together.
    #[error(transparent)]
    Input(PipelineError),
    /// No patch could be fitted at a contact (its message).
    #[error("{0}")]
    Patch(String),
}

impl PlannedHold {
    /// The hold of `folder`'s grasp by `hand` (the hand it was planned with; its joints
    /// named as in `trajectory.json`).
    pub fn new(
        folder: &PlannedGraspFolder,
        hand: &Hand,
        patch_params: &QuadricPatchParams,
        contacts: HoldContacts,
    ) -> Result<Self, PlannedHoldError> {
        let input = PlannedHoldError::Input;
        let names = hand.joint_names();
        let mut q = hand.mid_configuration();
        for (name, value) in &folder.joint_positions {
            let d = names.iter().position(|n| n == name).ok_or_else(|| {
                input(PipelineError::Usage {
                    message: format!(
                        "{}: trajectory joint `{name}` is not a joint of the hand `{}`",
                        folder.dir.display(),
                        hand.name()
                    ),
                })
            })?;
            q[d] = *value;
        }
        let com = folder.center_of_mass;
        let object_in_world =
            Isometry3::from_parts(Translation3::from(com.coords), UnitQuaternion::identity());
        let poses = hand
            .link_poses(&q)
            .map_err(|e| input(PipelineError::from(e)))?;
        let base_in_world = hand.base_in_world(&poses, &folder.palm_pose);
        let object_grid = object_frame_grid(&folder.surface.grid, &com);
        let mut patches = Vec::new();
        let mut tip_radii = Vec::new();
        let mut seats = Vec::new();
        let mut atlases: Vec<PatchAtlas> = Vec::new();
        for (finger, p, n) in &folder.contacts {
            // The tip centre moves on the surface offset by the tip radius (the planner's
            // touching point, Sec. 3.5): the patch is fitted to that offset reticulum.
            let f = hand.finger_index(finger).ok_or_else(|| {
                input(PipelineError::Usage {
                    message: format!(
                        "{}: finger `{finger}` is not a finger of the hand `{}`",
                        folder.dir.display(),
                        hand.name()
                    ),
                })
            })?;
            let r = tip_radius(hand, f);
            // Fingers of one tip radius share one offset surface.
            let same = atlases
                .iter()
                .zip(&tip_radii)
                .find(|&(_, &r0)| r0 == r)
                .map(|(a, _)| a.grid.clone());
            let offset = same.unwrap_or_else(|| {
                Arc::new(SurfaceGrid {
                    points: object_grid
                        .points
                        .iter()
                        .zip(&object_grid.normals)
                        .map(|(q, m)| q + m.into_inner() * r)
                        .collect(),
                    ..object_grid.clone()
                })
            });
            let seat = Point3::from(p - com) + n * r;
            let patch = QuadricPatch::fit(&offset, &seat, patch_params).map_err(|e| {
                PlannedHoldError::Patch(format!(
                    "no surface patch can be fitted at the {finger}'s contact: {e}"
                ))
            })?;
            patches.push(patch);
            tip_radii.push(r);
            seats.push(seat);
            atlases.push(PatchAtlas {
                params: *patch_params,
                ..PatchAtlas::new(offset)
            });
        }
        let held = HeldGrasp {
            q,
            object_pose: base_in_world.inverse() * object_in_world,
            contacts: folder
                .contacts
                .iter()
                .zip(&patches)
                .zip(&seats)
                .zip(atlases)
                .map(|((((f, _, _), p), seat), atlas)| HeldContact {
                    finger: f.clone(),
                    chart: ContactChart::Patch { patch: *p, atlas },
                    contact: Some(*seat),
                    sliding: match contacts {
                        HoldContacts::HardFinger => None,
                        HoldContacts::Sliding => Some(Sliding::default()),
                    },
                })
                .collect(),
        };
        Ok(Self {
            held,
            base_in_world,
            object_in_world,
            patches,
            tip_radii,
            object_grid,
        })
    }
}
