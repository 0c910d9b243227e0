//! Sub-grid refinement of the force field's rest point (beyond the thesis).
//!
//! The local planner of Sec. 3.4 moves targets from reticulum point to reticulum point, so
//! its rest point is only as fine as the reticulum: with n_s ≈ 1500 points a step is about
//! 9.5° of longitude on a sphere, and three fingers can end up to ~6° off the equilateral
//! layout of eq. (3.2) even with no kinematic barrier in the way. After the last snapshot
//! the targets therefore continue *between* the grid points: each finger's contact lives on
//! the local quadric patch ([`MongePatch`]) of its nearest grid point, fitted to that
//! point's two rings, and is moved along its tangential force f'_i of eq. (3.2) (without
//! the barrier term, whose contour samples are grid points).
//!
//! The rule: the rest point f'_i = 0 is solved by Levenberg–Marquardt. The unknowns are
//! the fingers' tangent displacements (two per finger, in a basis of the tangent plane at the
//! current contact), the residuals the 2 n_f tangential force components, the Jacobian comes
//! from forward differences (each perturbed contact projected onto its patch); a damped step
//! (at most half a grid step per finger) is kept when Σ_i ‖f'_i‖² decreases, and the damping
//! adapts (÷3 on success, ×4 on failure). A contact never leaves the *trust region* of
//! `trust_steps` grid steps around its discrete rest point, so it stays near where the
//! discrete planner's barriers vouched for the hand. The refinement stops at rest (every
//! ‖f'_i‖ ≤ σ_f), when no damped step below `min_step` lowers the merit (the least-squares
//! rest point within the trust region), or at the step
//! cap. Deterministic: no randomness, fingers in a fixed order.

use grasp_core::{MongePatch, Point3, SurfaceGrid, Unit, Vector3};
use grasp_quality::{ForceFieldInput, ForceFieldOutput, ForceFieldParams, evaluate_force_field};
use nalgebra::{DMatrix, DVector};

use crate::contour::rings_of;
use crate::error::PlannerError;

/// Parameters of the sub-grid refinement; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubGridParams {
    /// Cap on the Levenberg–Marquardt iterations (default 200).
    pub max_steps: usize,
    /// Radius of each contact's trust region around its discrete rest point, in grid steps
    /// (the mean distance from the point to its reticulum neighbours; default 2: the
    /// discrete planner can stop more than a step short, e.g. held by a barrier of its
    /// palm placement, and the hand's reach is checked afterwards).
    pub trust_steps: f64,
    /// The refinement ends when every finger's step length is below this (m, default 1e-6).
    pub min_step: f64,
    /// Reticulum rings around a grid point that its quadric patch is fitted to (default 2:
    /// 12 neighbours and the point on a quadrilateral reticulum).
    pub patch_rings: usize,
}

impl Default for SubGridParams {
    fn default() -> Self {
        Self {
            max_steps: 200,
            trust_steps: 2.0,
            min_step: 1e-6,
            patch_rings: 2,
        }
    }
}

impl SubGridParams {
    /// Checks `max_steps ≥ 1`, `trust_steps` finite and `> 0`, `min_step` finite and `> 0`,
    /// `patch_rings ≥ 1`.
    pub fn validate(&self) -> Result<(), PlannerError> {
        let checks: [(&'static str, f64, bool, &'static str); 4] = [
            (
                "sub_grid.max_steps",
                self.max_steps as f64,
                self.max_steps >= 1,
                ">= 1",
            ),
            (
                "sub_grid.trust_steps",
                self.trust_steps,
                self.trust_steps.is_finite() && self.trust_steps > 0.0,
                "finite and > 0",
            ),
            (
                "sub_grid.min_step",
                self.min_step,
                self.min_step.is_finite() && self.min_step > 0.0,
                "finite and > 0",
            ),
            (
                "sub_grid.patch_rings",
                self.patch_rings as f64,
                self.patch_rings >= 1,
                ">= 1",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !ok {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// Why the refinement stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SubGridStop {
    /// Every tangential force is at most σ_f.
    AtRest,
    /// No damped step longer than `min_step` lowers the merit inside the trust region (the
    /// damping was exhausted once more from its initial value), or no finger may move.
    StepFloor,
    /// The step cap was hit.
    StepCap,
    /// The refined contacts lost the planar force closure the grid contacts had (Table 3.1
    /// convention, [`table_quality`](crate::table_quality)): the refinement was discarded
    /// (set by [`LocalPlanner::refine_sub_grid`](crate::LocalPlanner::refine_sub_grid)).
    LostForceClosure,
}

/// What a refinement did. Forces in N (barrier-free field of eq. (3.2)).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SubGridInfo {
    /// Levenberg–Marquardt iterations.
    pub steps: usize,
    /// Steps kept.
    pub accepted: usize,
    /// max_i ‖f'_i‖ at the discrete rest point.
    pub residual_before: f64,
    /// max_i ‖f'_i‖ at the refined contacts.
    pub residual: f64,
    /// Why it stopped.
    pub stop: SubGridStop,
    /// Fingers kept at their grid point (given frozen, e.g. because the hand does not reach
    /// their refined contact).
    pub frozen: usize,
}

/// The refined grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct SubGridGrasp {
    /// Per finger, the contact point and outward unit normal on the surface (grid frame, m).
    pub contacts: Vec<(Point3, Unit<Vector3>)>,
    /// Per finger, the grid point nearest to its contact (the patch it lies on).
    pub anchors: Vec<usize>,
    /// What the refinement did.
    pub info: SubGridInfo,
}

/// One finger's contact between grid points.
struct PatchContact {
    anchor: usize,
    patch: MongePatch,
    point: Point3,
    normal: Unit<Vector3>,
}

/// Refines the force field's rest point below the grid (module doc): from the grid points
/// `targets` (one per finger, in polygon order as for the field), with the fingers marked in
/// `frozen` kept in place. `center_of_mass` and the grid are in the same frame (m);
/// `length_unit` is the unit the field is evaluated in
/// ([`LocalPlannerParams::length_unit`](crate::LocalPlannerParams::length_unit)).
///
/// Errors: invalid parameters, mismatched lengths, a target out of bounds, a patch that
/// cannot be fitted (too few or degenerate neighbours), and field errors.
pub fn refine_force_field(
    grid: &SurfaceGrid,
    targets: &[usize],
    frozen: &[bool],
    center_of_mass: Point3,
    field: &ForceFieldParams,
    length_unit: f64,
    params: &SubGridParams,
) -> Result<SubGridGrasp, PlannerError> {
    check_inputs(grid, targets, frozen, field, length_unit, params)?;
    let unit = 1.0 / length_unit;
    let problem = SubGridProblem {
        grid,
        targets,
        field,
        center_of_mass: center_of_mass * unit,
        unit,
        params,
    };
    let mut lm = LevenbergMarquardt::at_grid_points(&problem, frozen)?;
    let residual_before = max_tangential(&lm.out);
    let mut info = SubGridInfo {
        steps: 0,
        accepted: 0,
        residual_before,
        residual: residual_before,
        stop: SubGridStop::StepCap,
        frozen: frozen.iter().filter(|&&f| f).count(),
    };
    // The moving contacts start on their patches (a patch need not pass exactly through its
    // centre point, nor share its normal): every point the refinement compares lies on the
    // same surface model.
    if lm.project_onto_patches(&problem, frozen).is_err() {
        info.stop = SubGridStop::StepFloor;
        return Ok(problem.unrefined(info));
    }
    info.stop = if lm.active.is_empty() {
        SubGridStop::StepFloor
    } else {
        lm.iterate(&problem, &mut info)?
    };
    if info.stop == SubGridStop::StepCap && max_tangential(&lm.out) <= field.sigma_f {
        info.stop = SubGridStop::AtRest;
    }
    info.residual = max_tangential(&lm.out);
    if info.accepted == 0 {
        info.residual = residual_before;
        return Ok(problem.unrefined(info));
    }
    Ok(SubGridGrasp {
        contacts: lm.contacts.iter().map(|c| (c.point, c.normal)).collect(),
        anchors: lm.contacts.iter().map(|c| c.anchor).collect(),
        info,
    })
}

/// The input checks of [`refine_force_field`].
fn check_inputs(
    grid: &SurfaceGrid,
    targets: &[usize],
    frozen: &[bool],
    field: &ForceFieldParams,
    length_unit: f64,
    params: &SubGridParams,
) -> Result<(), PlannerError> {
    params.validate()?;
    field.validate()?;
    if !(length_unit.is_finite() && length_unit > 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "length_unit",
            value: length_unit,
            expected: "finite and > 0",
        });
    }
    let n = targets.len();
    if frozen.len() != n {
        return Err(PlannerError::LengthMismatch {
            what: "frozen flags per finger",
            expected: n,
            found: frozen.len(),
        });
    }
    if grid.normals.len() != grid.points.len() || grid.neighbours.len() != grid.points.len() {
        return Err(PlannerError::Surface {
            reason: format!(
                "grid has {} points, {} normals and {} neighbour lists",
                grid.points.len(),
                grid.normals.len(),
                grid.neighbours.len()
            ),
        });
    }
    if let Some(&bad) = targets.iter().find(|&&i| i >= grid.points.len()) {
        return Err(PlannerError::Surface {
            reason: format!(
                "target {bad} is out of bounds ({} points)",
                grid.points.len()
            ),
        });
    }
    Ok(())
}

/// What the refinement holds fixed: the surface, the discrete rest point and the field.
/// Positions handed to the field are in `length_unit`s (`unit` = 1 / `length_unit`).
struct SubGridProblem<'a> {
    grid: &'a SurfaceGrid,
    targets: &'a [usize],
    field: &'a ForceFieldParams,
    /// The centre of mass in field units.
    center_of_mass: Point3,
    unit: f64,
    params: &'a SubGridParams,
}

impl SubGridProblem<'_> {
    /// The quadric patch of grid point `anchor`, fitted to its `patch_rings` rings.
    fn fit(&self, anchor: usize, ring: &mut Vec<usize>) -> Result<MongePatch, PlannerError> {
        rings_of(self.grid, anchor, self.params.patch_rings, ring);
        ring.push(anchor);
        MongePatch::fit(self.grid, anchor, ring).map_err(PlannerError::from)
    }

    /// The barrier-free field of eq. (3.2) at `positions` (field units) into `out`; returns
    /// the merit Σ_i ‖f'_i‖².
    fn evaluate(
        &self,
        positions: &[Point3],
        normals: &[Unit<Vector3>],
        out: &mut ForceFieldOutput,
    ) -> Result<f64, PlannerError> {
        evaluate_force_field(
            self.field,
            &ForceFieldInput {
                positions,
                normals,
                center_of_mass: self.center_of_mass,
                contours: &[],
            },
            &grasp_quality::NoBarrier,
            out,
        )?;
        Ok(out.tangential.iter().map(|t| t.norm_squared()).sum::<f64>())
    }

    /// A point near `from`'s contact moved onto the patch of the grid point nearest to it
    /// in the anchor's 1-ring.
    fn project(
        &self,
        x: &Point3,
        from: &PatchContact,
        ring: &mut Vec<usize>,
    ) -> Result<PatchContact, PlannerError> {
        let grid = self.grid;
        let mut anchor = from.anchor;
        let mut patch = from.patch;
        let (mut p, mut nrm) = patch.project(x);
        let nearest = std::iter::once(anchor)
            .chain(grid.neighbours[anchor].iter().copied())
            .min_by(|&a, &b| {
                (grid.points[a] - p)
                    .norm_squared()
                    .total_cmp(&(grid.points[b] - p).norm_squared())
                    .then(a.cmp(&b))
            })
            .unwrap_or(anchor);
        if nearest != anchor {
            anchor = nearest;
            patch = self.fit(anchor, ring)?;
            (p, nrm) = patch.project(x);
        }
        Ok(PatchContact {
            anchor,
            patch,
            point: p,
            normal: nrm,
        })
    }

    /// The grid points themselves, returned when no step is kept.
    fn unrefined(&self, info: SubGridInfo) -> SubGridGrasp {
        SubGridGrasp {
            contacts: self
                .targets
                .iter()
                .map(|&t| (self.grid.points[t], self.grid.normals[t]))
                .collect(),
            anchors: self.targets.to_vec(),
            info,
        }
    }

    /// Mean distance from grid point `t` to its reticulum neighbours (0 without any).
    fn spacing(&self, t: usize) -> f64 {
        let nb = &self.grid.neighbours[t];
        if nb.is_empty() {
            return 0.0;
        }
        nb.iter()
            .map(|&j| (self.grid.points[j] - self.grid.points[t]).norm())
            .sum::<f64>()
            / nb.len() as f64
    }
}

/// max_i ‖f'_i‖ (N).
fn max_tangential(out: &ForceFieldOutput) -> f64 {
    out.tangential
        .iter()
        .map(|t| t.norm())
        .fold(0.0f64, f64::max)
}

/// The 2 n_f residual components: each f'_i in its contact's tangent basis.
fn tangential_components(
    out: &ForceFieldOutput,
    bases: &[(Vector3, Vector3)],
    r: &mut DVector<f64>,
) {
    for (k, (t1, t2)) in bases.iter().enumerate() {
        r[2 * k] = out.tangential[k].dot(t1);
        r[2 * k + 1] = out.tangential[k].dot(t2);
    }
}

/// Levenberg–Marquardt on the tangential forces: unknowns the active fingers' tangent
/// displacements (2 each, in the basis (t₁, t₂) at the current contact), residuals the
/// 2 n_f tangential force components, Jacobian by forward differences.
struct LevenbergMarquardt {
    contacts: Vec<PatchContact>,
    /// Per finger, the grid step at its discrete rest point (m).
    spacing: Vec<f64>,
    /// The fingers that may move.
    active: Vec<usize>,
    /// The contacts in field units, as the field is evaluated.
    positions: Vec<Point3>,
    normals: Vec<Unit<Vector3>>,
    /// The field at `contacts`, and scratch for a trial.
    out: ForceFieldOutput,
    trial: ForceFieldOutput,
    /// Σ_i ‖f'_i‖² at `contacts`.
    merit: f64,
    residual: DVector<f64>,
    jacobian: DMatrix<f64>,
    column: DVector<f64>,
    bases: Vec<(Vector3, Vector3)>,
    /// A trial step's contacts, kept if the step is.
    moved: Vec<Option<PatchContact>>,
    /// The forward-difference step (m).
    fd: f64,
    lambda: f64,
    ring: Vec<usize>,
}

/// The damping a refinement starts (and restarts once) from.
const INITIAL_DAMPING: f64 = 1e-3;

impl LevenbergMarquardt {
    /// The state at the discrete rest point, with the field evaluated there.
    fn at_grid_points(problem: &SubGridProblem<'_>, frozen: &[bool]) -> Result<Self, PlannerError> {
        let grid = problem.grid;
        let n = problem.targets.len();
        let mut ring = Vec::new();
        let mut contacts = Vec::with_capacity(n);
        let mut spacing = Vec::with_capacity(n);
        for &t in problem.targets {
            spacing.push(problem.spacing(t));
            contacts.push(PatchContact {
                anchor: t,
                patch: problem.fit(t, &mut ring)?,
                point: grid.points[t],
                normal: grid.normals[t],
            });
        }
        let positions: Vec<Point3> = contacts.iter().map(|c| c.point * problem.unit).collect();
        let normals: Vec<Unit<Vector3>> = contacts.iter().map(|c| c.normal).collect();
        let mut out = ForceFieldOutput::with_fingers(n);
        problem.evaluate(&positions, &normals, &mut out)?;
        let active: Vec<usize> = (0..n).filter(|&k| !frozen[k]).collect();
        let (rows, cols) = (2 * n, 2 * active.len());
        let fd = 1e-3
            * spacing
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                .max(1e-9);
        Ok(Self {
            contacts,
            spacing,
            active,
            positions,
            normals,
            out,
            trial: ForceFieldOutput::with_fingers(n),
            merit: f64::INFINITY,
            residual: DVector::zeros(rows),
            jacobian: DMatrix::zeros(rows, cols),
            column: DVector::zeros(rows),
            bases: vec![(Vector3::zeros(), Vector3::zeros()); n],
            moved: (0..n).map(|_| None).collect(),
            fd,
            lambda: INITIAL_DAMPING,
            ring,
        })
    }

    /// Moves the fingers not `frozen` onto their patches and evaluates the merit there.
    fn project_onto_patches(
        &mut self,
        problem: &SubGridProblem<'_>,
        frozen: &[bool],
    ) -> Result<(), PlannerError> {
        for (k, c) in self.contacts.iter_mut().enumerate() {
            if !frozen[k] {
                (c.point, c.normal) = c.patch.project(&c.point);
                self.positions[k] = c.point * problem.unit;
                self.normals[k] = c.normal;
            }
        }
        self.merit = problem.evaluate(&self.positions, &self.normals, &mut self.out)?;
        Ok(())
    }

    /// Iterates to rest, the step floor or the step cap; returns why it stopped.
    fn iterate(
        &mut self,
        problem: &SubGridProblem<'_>,
        info: &mut SubGridInfo,
    ) -> Result<SubGridStop, PlannerError> {
        let mut reset = false;
        for _ in 0..problem.params.max_steps {
            if max_tangential(&self.out) <= problem.field.sigma_f {
                return Ok(SubGridStop::AtRest);
            }
            info.steps += 1;
            self.forward_difference_jacobian(problem);
            if self.damped_step(problem) {
                info.accepted += 1;
                reset = false;
            } else if !reset {
                // Large damping left over from a hard step may hide a good one: once more
                // from the initial damping before giving up.
                reset = true;
                self.lambda = INITIAL_DAMPING;
            } else {
                return Ok(SubGridStop::StepFloor);
            }
        }
        Ok(SubGridStop::StepCap)
    }

    /// The tangent bases at the current contacts, the residual and its forward-difference
    /// Jacobian. Each difference stays on the contact's own patch (no re-anchoring inside
    /// a difference); a layout where the field is undefined leaves a zero column.
    fn forward_difference_jacobian(&mut self, problem: &SubGridProblem<'_>) {
        for (k, b) in self.bases.iter_mut().enumerate() {
            *b = crate::local_planner::plane_basis(&self.contacts[k].normal);
        }
        tangential_components(&self.out, &self.bases, &mut self.residual);
        let fd = self.fd;
        for (col, &k) in self.active.iter().enumerate() {
            for a in 0..2 {
                let t = if a == 0 {
                    self.bases[k].0
                } else {
                    self.bases[k].1
                };
                let c = &self.contacts[k];
                let (p, nrm) = c.patch.project(&(c.point + t * fd));
                self.positions[k] = p * problem.unit;
                self.normals[k] = nrm;
                if problem
                    .evaluate(&self.positions, &self.normals, &mut self.trial)
                    .is_ok()
                {
                    tangential_components(&self.trial, &self.bases, &mut self.column);
                    self.jacobian
                        .set_column(2 * col + a, &((&self.column - &self.residual) / fd));
                } else {
                    self.jacobian.column_mut(2 * col + a).fill(0.0);
                }
            }
            self.positions[k] = self.contacts[k].point * problem.unit;
            self.normals[k] = self.contacts[k].normal;
        }
    }

    /// Damped steps until one lowers Σ‖f'_i‖² inside the trust region (kept, damping ÷ 3)
    /// or the damping gives up (×4 each failure, up to 1e12) or the step falls below
    /// `min_step`. Returns whether a step was kept.
    fn damped_step(&mut self, problem: &SubGridProblem<'_>) -> bool {
        let jtj = self.jacobian.transpose() * &self.jacobian;
        let jtr = self.jacobian.transpose() * &self.residual;
        while self.lambda < 1e12 {
            let mut a = jtj.clone();
            for i in 0..jtj.ncols() {
                a[(i, i)] += self.lambda * (jtj[(i, i)] + 1e-12);
            }
            let Some(chol) = a.cholesky() else {
                self.lambda *= 4.0;
                continue;
            };
            let mut delta = -chol.solve(&jtr);
            delta *= self.half_step_scale(&delta);
            let longest = (0..self.active.len())
                .map(|c| delta[2 * c].hypot(delta[2 * c + 1]))
                .fold(0.0f64, f64::max);
            if longest < problem.params.min_step {
                return false;
            }
            let trial_merit = if self.move_trial(problem, &delta) {
                problem
                    .evaluate(&self.positions, &self.normals, &mut self.trial)
                    .ok()
            } else {
                None
            };
            if let Some(m) = trial_merit
                && m < self.merit
            {
                self.merit = m;
                std::mem::swap(&mut self.out, &mut self.trial);
                for (c, m) in self.contacts.iter_mut().zip(self.moved.iter_mut()) {
                    if let Some(m) = m.take() {
                        *c = m;
                    }
                }
                self.lambda = (self.lambda / 3.0).max(1e-9);
                return true;
            }
            for k in 0..self.contacts.len() {
                self.moved[k] = None;
                self.positions[k] = self.contacts[k].point * problem.unit;
                self.normals[k] = self.contacts[k].normal;
            }
            self.lambda *= 4.0;
        }
        false
    }

    /// The factor (≤ 1) that limits every finger's step to half its grid step.
    fn half_step_scale(&self, delta: &DVector<f64>) -> f64 {
        let mut scale: f64 = 1.0;
        for (col, &k) in self.active.iter().enumerate() {
            let len = delta[2 * col].hypot(delta[2 * col + 1]);
            if len > 0.5 * self.spacing[k] {
                scale = scale.min(0.5 * self.spacing[k] / len);
            }
        }
        scale
    }

    /// Moves the active contacts by `delta` onto their (possibly re-anchored) patches into
    /// `moved` and the field inputs. False when a contact leaves its trust region, is not
    /// finite, or lands where no patch can be fitted.
    fn move_trial(&mut self, problem: &SubGridProblem<'_>, delta: &DVector<f64>) -> bool {
        let mut inside = true;
        for (col, &k) in self.active.iter().enumerate() {
            let (t1, t2) = self.bases[k];
            let x = self.contacts[k].point + t1 * delta[2 * col] + t2 * delta[2 * col + 1];
            let Ok(c) = problem.project(&x, &self.contacts[k], &mut self.ring) else {
                return false;
            };
            let home = problem.grid.points[problem.targets[k]];
            inside &= (c.point - home).norm() <= problem.params.trust_steps * self.spacing[k]
                && c.point.iter().all(|v| v.is_finite());
            self.positions[k] = c.point * problem.unit;
            self.normals[k] = c.normal;
            self.moved[k] = Some(c);
        }
        inside
    }
}
