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
    let mut ring = Vec::new();
    let fit = |anchor: usize, ring: &mut Vec<usize>| -> Result<MongePatch, PlannerError> {
        rings_of(grid, anchor, params.patch_rings, ring);
        ring.push(anchor);
        MongePatch::fit(grid, anchor, ring).map_err(PlannerError::from)
    };
    let mut contacts: Vec<PatchContact> = Vec::with_capacity(n);
    let mut spacing = Vec::with_capacity(n);
    for &t in targets {
        let nb = &grid.neighbours[t];
        let h = if nb.is_empty() {
            0.0
        } else {
            nb.iter()
                .map(|&j| (grid.points[j] - grid.points[t]).norm())
                .sum::<f64>()
                / nb.len() as f64
        };
        spacing.push(h);
        contacts.push(PatchContact {
            anchor: t,
            patch: fit(t, &mut ring)?,
            point: grid.points[t],
            normal: grid.normals[t],
        });
    }
    let unit = 1.0 / length_unit;
    let mut positions: Vec<Point3> = contacts.iter().map(|c| c.point * unit).collect();
    let mut normals: Vec<Unit<Vector3>> = contacts.iter().map(|c| c.normal).collect();
    let mut out = ForceFieldOutput::with_fingers(n);
    let mut trial = ForceFieldOutput::with_fingers(n);
    let evaluate = |positions: &[Point3],
                    normals: &[Unit<Vector3>],
                    out: &mut ForceFieldOutput|
     -> Result<f64, PlannerError> {
        evaluate_force_field(
            field,
            &ForceFieldInput {
                positions,
                normals,
                center_of_mass: center_of_mass * unit,
                contours: &[],
            },
            &grasp_quality::NoBarrier,
            out,
        )?;
        Ok(out.tangential.iter().map(|t| t.norm_squared()).sum::<f64>())
    };
    let max_tangential = |out: &ForceFieldOutput| {
        out.tangential
            .iter()
            .map(|t| t.norm())
            .fold(0.0f64, f64::max)
    };
    evaluate(&positions, &normals, &mut out)?;
    let residual_before = max_tangential(&out);
    let mut info = SubGridInfo {
        steps: 0,
        accepted: 0,
        residual_before,
        residual: residual_before,
        stop: SubGridStop::StepCap,
        frozen: frozen.iter().filter(|&&f| f).count(),
    };
    // The grid points themselves, returned when no step is kept.
    let unrefined = |info: SubGridInfo| SubGridGrasp {
        contacts: targets
            .iter()
            .map(|&t| (grid.points[t], grid.normals[t]))
            .collect(),
        anchors: targets.to_vec(),
        info,
    };
    // The moving contacts start on their patches (a patch need not pass exactly through its
    // centre point, nor share its normal): every point the refinement compares lies on the
    // same surface model.
    for (k, c) in contacts.iter_mut().enumerate() {
        if !frozen[k] {
            (c.point, c.normal) = c.patch.project(&c.point);
            positions[k] = c.point * unit;
            normals[k] = c.normal;
        }
    }
    let Ok(mut merit) = evaluate(&positions, &normals, &mut out) else {
        info.stop = SubGridStop::StepFloor;
        return Ok(unrefined(info));
    };
    // A point near finger k's contact moved onto the patch of the grid point nearest to it
    // in the anchor's 1-ring.
    let project = |x: &Point3,
                   from: &PatchContact,
                   ring: &mut Vec<usize>|
     -> Result<PatchContact, PlannerError> {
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
            patch = fit(anchor, ring)?;
            (p, nrm) = patch.project(x);
        }
        Ok(PatchContact {
            anchor,
            patch,
            point: p,
            normal: nrm,
        })
    };
    // Levenberg–Marquardt on the tangential forces: unknowns the active fingers' tangent
    // displacements (2 each, in the basis (t₁, t₂) at the current contact), residuals the
    // 2 n_f tangential force components, Jacobian by forward differences.
    let active: Vec<usize> = (0..n).filter(|&k| !frozen[k]).collect();
    let (rows, cols) = (2 * n, 2 * active.len());
    let mut residual = nalgebra::DVector::<f64>::zeros(rows);
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(rows, cols);
    let mut bases: Vec<(Vector3, Vector3)> = vec![(Vector3::zeros(), Vector3::zeros()); n];
    let fd = 1e-3
        * spacing
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .max(1e-9);
    let mut lambda = 1e-3;
    let mut reset = false;
    let components =
        |out: &ForceFieldOutput, bases: &[(Vector3, Vector3)], r: &mut nalgebra::DVector<f64>| {
            for (k, (t1, t2)) in bases.iter().enumerate() {
                r[2 * k] = out.tangential[k].dot(t1);
                r[2 * k + 1] = out.tangential[k].dot(t2);
            }
        };
    let mut column = nalgebra::DVector::<f64>::zeros(rows);
    let mut moved: Vec<Option<PatchContact>> = (0..n).map(|_| None).collect();
    if !active.is_empty() {
        for _ in 0..params.max_steps {
            if max_tangential(&out) <= field.sigma_f {
                info.stop = SubGridStop::AtRest;
                break;
            }
            info.steps += 1;
            for (k, b) in bases.iter_mut().enumerate() {
                *b = crate::local_planner::plane_basis(&contacts[k].normal);
            }
            components(&out, &bases, &mut residual);
            for (col, &k) in active.iter().enumerate() {
                for a in 0..2 {
                    // On the contact's own patch (no re-anchoring inside a difference); a
                    // layout where the field is undefined leaves a zero column.
                    let t = if a == 0 { bases[k].0 } else { bases[k].1 };
                    let (p, nrm) = contacts[k].patch.project(&(contacts[k].point + t * fd));
                    positions[k] = p * unit;
                    normals[k] = nrm;
                    if evaluate(&positions, &normals, &mut trial).is_ok() {
                        components(&trial, &bases, &mut column);
                        jacobian.set_column(2 * col + a, &((&column - &residual) / fd));
                    } else {
                        jacobian.column_mut(2 * col + a).fill(0.0);
                    }
                }
                positions[k] = contacts[k].point * unit;
                normals[k] = contacts[k].normal;
            }
            let jtj = jacobian.transpose() * &jacobian;
            let jtr = jacobian.transpose() * &residual;
            // Damped steps until one lowers Σ‖f'_i‖² (or the damping gives up).
            let mut accepted = false;
            while lambda < 1e12 {
                let mut a = jtj.clone();
                for i in 0..cols {
                    a[(i, i)] += lambda * (jtj[(i, i)] + 1e-12);
                }
                let Some(chol) = a.cholesky() else {
                    lambda *= 4.0;
                    continue;
                };
                let mut delta = -chol.solve(&jtr);
                // At most half a grid step per finger and step.
                let mut scale: f64 = 1.0;
                for (col, &k) in active.iter().enumerate() {
                    let len = delta[2 * col].hypot(delta[2 * col + 1]);
                    if len > 0.5 * spacing[k] {
                        scale = scale.min(0.5 * spacing[k] / len);
                    }
                }
                delta *= scale;
                let longest = (0..active.len())
                    .map(|c| delta[2 * c].hypot(delta[2 * c + 1]))
                    .fold(0.0f64, f64::max);
                if longest < params.min_step {
                    break;
                }
                let mut inside = true;
                for (col, &k) in active.iter().enumerate() {
                    let (t1, t2) = bases[k];
                    let x = contacts[k].point + t1 * delta[2 * col] + t2 * delta[2 * col + 1];
                    // A patch that cannot be fitted at the new anchor rejects the step.
                    let Ok(c) = project(&x, &contacts[k], &mut ring) else {
                        inside = false;
                        break;
                    };
                    inside &= (c.point - grid.points[targets[k]]).norm()
                        <= params.trust_steps * spacing[k]
                        && c.point.iter().all(|v| v.is_finite());
                    positions[k] = c.point * unit;
                    normals[k] = c.normal;
                    moved[k] = Some(c);
                }
                let trial_merit = if inside {
                    evaluate(&positions, &normals, &mut trial).ok()
                } else {
                    None
                };
                if let Some(m) = trial_merit
                    && m < merit
                {
                    merit = m;
                    std::mem::swap(&mut out, &mut trial);
                    for (c, m) in contacts.iter_mut().zip(moved.iter_mut()) {
                        if let Some(m) = m.take() {
                            *c = m;
                        }
                    }
                    lambda = (lambda / 3.0).max(1e-9);
                    info.accepted += 1;
                    accepted = true;
                    break;
                }
                for k in 0..n {
                    moved[k] = None;
                    positions[k] = contacts[k].point * unit;
                    normals[k] = contacts[k].normal;
                }
                lambda *= 4.0;
            }
            if accepted {
                reset = false;
            } else if !reset {
                // Large damping left over from a hard step may hide a good one: once more
                // from the initial damping before giving up.
                reset = true;
                lambda = 1e-3;
            } else {
                info.stop = SubGridStop::StepFloor;
                break;
            }
        }
    } else {
        info.stop = SubGridStop::StepFloor;
    }
    if info.stop == SubGridStop::StepCap && max_tangential(&out) <= field.sigma_f {
        info.stop = SubGridStop::AtRest;
    }
    info.residual = max_tangential(&out);
    if info.accepted == 0 {
        info.residual = residual_before;
        return Ok(unrefined(info));
    }
    Ok(SubGridGrasp {
        contacts: contacts.iter().map(|c| (c.point, c.normal)).collect(),
        anchors: contacts.iter().map(|c| c.anchor).collect(),
        info,
    })
}
