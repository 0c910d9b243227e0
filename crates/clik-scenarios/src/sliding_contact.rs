//! Sliding contacts on a reconstructed surface: the chart of a contact that moves over the
//! object, re-fitted from the surface when the contact nears the edge of its patch.
//!
//! **Model** (thesis Sec. 4.2, point contact without friction; Sec. 4.5 c, the sliding-contact
//! task). A sliding contact leaves all of its contact variables `η_i = [ξ_i; θ_i]` free as
//! passive joints of the extended finger (eq. (4.9)): the tip centre moves over the chart
//! (ξ_i) and turns about it (θ_i). The extra freedom is redundancy of the closed chain, which
//! the null space of the object task uses — the joint-limit and manipulability tasks can now
//! move a contact — and which the lowest-priority sliding-contact task takes up: it drives
//! `ξ_i` towards the chart coordinates of a target point of the object (by default where the
//! contact started), so a contact slides only as far as the tasks above it need.
//!
//! **Charts.** A closed-form object has one chart for the whole motion
//! ([`ContactChart::Global`]). A reconstructed one has a local [`QuadricPatch`] per contact
//! ([`ContactChart::Patch`]), valid on a disc around its centre only. When a sliding contact
//! passes `refit_fraction` of that disc's radius, a new patch is fitted from the
//! [`PatchAtlas`]'s surface grid around the contact point (the k nearest grid points), the
//! contact variables are re-expressed on it by the contact closure (ξ the foot point of the
//! tip centre on the new patch, θ from the frames; the object pose is unchanged), and the
//! re-closure absorbs the fit difference between the two patches. A contact farther than
//! `surface_tolerance` from the patch fitted where it now is has left the reconstructed
//! surface: [`crate::ScenarioError::ContactLeftSurface`].

use std::sync::Arc;

use contact_kinematics::{
    ClosureParams, ContactVariables, QuadricPatch, QuadricPatchParams, SurfaceChart,
    contact_closure,
};
use grasp_core::{Isometry3, Point3, SurfaceGrid, Translation3};
use nalgebra::Vector2;

use crate::error::{ScenarioError, check_positive};

/// The surface a sliding contact's patches are fitted to (object frame, m), and when to
/// re-fit.
#[derive(Debug, Clone)]
pub struct PatchAtlas {
    /// The surface grid (object frame; for a fingertip of radius r, the reconstructed
    /// surface offset outwards by r, on which the tip centre moves).
    pub grid: Arc<SurfaceGrid>,
    /// The fit of each patch.
    pub params: QuadricPatchParams,
    /// A contact whose `‖ξ‖` exceeds this fraction of its patch's valid radius gets a new
    /// patch (in (0, 1]). Default 0.5.
    pub refit_fraction: f64,
    /// Largest distance (m) of a contact from the patch fitted where it is; beyond it the
    /// contact has left the surface. Default 1 mm.
    pub surface_tolerance: f64,
}

impl PatchAtlas {
    /// The atlas of `grid` with the default fit and thresholds.
    pub fn new(grid: Arc<SurfaceGrid>) -> Self {
        Self {
            grid,
            params: QuadricPatchParams::default(),
            refit_fraction: 0.5,
            surface_tolerance: 1e-3,
        }
    }

    /// Checks the thresholds.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        check_positive("refit_fraction", self.refit_fraction)?;
        if self.refit_fraction > 1.0 {
            return Err(ScenarioError::InvalidParameter {
                name: "refit_fraction",
                value: self.refit_fraction,
                expected: "in (0, 1]: a fraction of the patch's valid radius",
            });
        }
        check_positive("surface_tolerance", self.surface_tolerance)
    }

    /// The patch fitted around `at` (object frame).
    pub fn fit(&self, at: &Point3) -> Result<QuadricPatch, ScenarioError> {
        Ok(QuadricPatch::fit(&self.grid, at, &self.params)?)
    }
}

/// The surface at one contact of a held grasp (object frame).
#[derive(Debug)]
pub enum ContactChart {
    /// One chart valid wherever the contact goes (a closed-form surface).
    Global(Box<dyn SurfaceChart>),
    /// A patch of a reconstructed surface; a sliding contact gets new patches from `atlas`
    /// as it moves (module docs). A hard finger keeps `patch`.
    Patch {
        /// The patch around the contact.
        patch: QuadricPatch,
        /// Where new patches come from.
        atlas: PatchAtlas,
    },
}

/// A contact that slides (module docs): point contact without friction, every contact
/// variable passive, with the sliding-contact task towards `target`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sliding {
    /// The point of the object (object frame, m; on the surface the chart describes) the
    /// sliding-contact task drives the contact towards. `None`: where the contact starts.
    pub target: Option<Point3>,
}

/// A sliding contact of the closed-form scenario: its finger and its target.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SlidingContact {
    /// The finger's `hand-model` name (one of the scenario's fingers).
    pub finger: String,
    /// The target of the sliding-contact task (object frame, m), projected onto the surface.
    /// `None`: where the contact starts.
    #[serde(default)]
    pub target: Option<[f64; 3]>,
}

/// One patch re-fit of a sliding contact.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PatchRefit {
    /// Time (s).
    pub t: f64,
    /// The finger's name.
    pub finger: String,
    /// The contact point on the old patch (object frame, m).
    pub contact: [f64; 3],
    /// Centre of the new patch (object frame, m).
    pub centre: [f64; 3],
    /// Distance of the contact from the new patch (m): the fit difference the re-closure
    /// absorbs.
    pub jump_m: f64,
    /// RMS residual of the new patch's fit (m).
    pub rms_residual_m: f64,
}

/// How one contact of the scenario slides.
#[derive(Debug, Clone)]
pub(crate) struct ContactSlide {
    /// The sliding-contact task's target (object frame, m); `None`: where the contact starts.
    pub(crate) target: Option<Point3>,
    /// The patch the contact starts on and where new ones come from (`None`: a global chart,
    /// never re-fitted).
    pub(crate) patches: Option<SlidePatches>,
}

/// A sliding contact's first patch and its atlas.
#[derive(Debug, Clone)]
pub(crate) struct SlidePatches {
    /// The patch at the grasp.
    pub(crate) first: QuadricPatch,
    /// Where new patches come from.
    pub(crate) atlas: PatchAtlas,
}

/// Contact-closure tolerances for a point up to a few millimetres off a patch (the foot point
/// of a target, or of a tip on the patch it is leaving).
fn loose_closure() -> ClosureParams {
    ClosureParams {
        surface_tolerance: 1.0,
        stationarity_tolerance: 1e-12,
        ..ClosureParams::default()
    }
}

impl ContactSlide {
    /// The chart coordinates of `target` (object frame) on `chart`: on a patch, its in-plane coordinates
    /// (exact for a point of the patch, and defined beyond the patch's disc); on a global
    /// chart, its foot point.
    pub(crate) fn target_coordinates(
        target: &Point3,
        chart: &dyn SurfaceChart,
        patch: Option<&QuadricPatch>,
    ) -> Result<Vector2<f64>, ScenarioError> {
        if let Some(p) = patch {
            let d = target - p.origin;
            return Ok(Vector2::new(d.dot(&p.e1), d.dot(&p.e2)));
        }
        let at = Isometry3::from_parts(Translation3::from(target.coords), Default::default());
        let (eta, _) = contact_closure(chart, &Isometry3::identity(), &at, None, &loose_closure())?;
        Ok(eta.xi)
    }

    /// The atlas to re-fit from when a contact at `xi` on `patch` needs a new patch.
    pub(crate) fn refit_atlas(
        &self,
        patch: &QuadricPatch,
        xi: &Vector2<f64>,
    ) -> Option<&PatchAtlas> {
        self.patches
            .as_ref()
            .map(|p| &p.atlas)
            .filter(|a| xi.norm() > a.refit_fraction * patch.domain_radius)
    }
}

impl PatchAtlas {
    /// A new patch around the contact point `point` (object frame) of `finger` at time `t`,
    /// and the contact variables on it for a tip at `tip` with the object at `object` (both
    /// base frame), `guess` the variables on the old patch. Returns the patch, the variables
    /// and the contact's distance from the new patch (m); errors when that distance exceeds
    /// the surface tolerance.
    pub(crate) fn refit(
        &self,
        finger: &str,
        t: f64,
        point: &Point3,
        object: &Isometry3,
        tip: &Isometry3,
        guess: &ContactVariables,
    ) -> Result<(QuadricPatch, ContactVariables, f64), ScenarioError> {
        let left = |distance| ScenarioError::ContactLeftSurface {
            finger: finger.to_string(),
            t,
            distance,
        };
        let patch = self.fit(point)?;
        let d = point - patch.origin;
        let start = ContactVariables {
            xi: Vector2::new(d.dot(&patch.e1), d.dot(&patch.e2)),
            theta: guess.theta,
        };
        let (eta, info) = contact_closure(&patch, object, tip, Some(&start), &loose_closure())
            .map_err(|_| left(f64::INFINITY))?;
        if info.distance > self.surface_tolerance {
            return Err(left(info.distance));
        }
        Ok((patch, eta, info.distance))
    }
}
