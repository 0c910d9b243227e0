//! Grasp-force optimisation: the minimum-norm contact forces that balance an external wrench
//! inside the **exact** friction cones, as a second-order cone program in clarabel (Boyd &
//! Wegbreit 2007; Buss, Hashimoto & Moore 1996).
//!
//! Unknowns per contact `i` (object frame, N and N·m): the force `fᵢ` and, for a soft
//! finger, the normal moment `τᵢ`. With the normal force `fₙ = −nᵢ·fᵢ ≥ 0` (a finger pushes):
//!
//! * frictionless: `fᵢ = −fₙ nᵢ` (tangential components zero);
//! * hard finger: `‖(t₁·fᵢ, t₂·fᵢ)‖ ≤ μ fₙ` (a Lorentz cone);
//! * soft finger: the same plus `|τᵢ| ≤ γ fₙ` (Li & Sastry's soft-finger model).
//!
//! Equilibrium: `Σᵢ [fᵢ; (pᵢ − c) × fᵢ + τᵢ nᵢ] + w_ext = 0` (torques about `c`, unscaled).
//! Objective: `min Σᵢ ‖fᵢ‖² + τᵢ²`.

use clarabel::solver::SupportedConeT::{self, NonnegativeConeT, SecondOrderConeT, ZeroConeT};
use grasp_core::{Contact, ContactModel, Point3, Vector3, Wrench};

use crate::conic::{ConicProblem, infeasible, solved};
use crate::error::QualityError;

/// Solver information of [`optimal_grasp_forces`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspForceInfo {
    /// Interior-point iterations.
    pub iterations: u32,
    /// ‖Σ contact wrenches + w_ext‖ at the solution (N, N·m mixed; equilibrium residual).
    pub equilibrium_residual: f64,
    /// The objective `Σ ‖fᵢ‖² + τᵢ²`.
    pub objective: f64,
}

/// The optimal contact forces.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspForces {
    /// Force applied by each finger on the object (N, contacts' frame), in contact order.
    pub forces: Vec<Vector3>,
    /// Moment about the normal of each soft-finger contact (N·m; 0 for other models).
    pub normal_moments: Vec<f64>,
    /// Solver information.
    pub info: GraspForceInfo,
}

/// Minimum-norm contact forces balancing `external` (a wrench on the object about `center`)
/// inside the friction cones of each contact's own model. Errors with
/// [`QualityError::Infeasible`] when no such forces exist, [`QualityError::InvalidInput`] on
/// no contacts or a non-finite wrench.
pub fn optimal_grasp_forces(
    contacts: &[Contact],
    center: Point3,
    external: &Wrench,
) -> Result<GraspForces, QualityError> {
    if contacts.is_empty() {
        return Err(QualityError::InvalidInput {
            field: "contacts".into(),
            reason: "no contacts".into(),
        });
    }
    let w = external.to_vector();
    if !w.iter().all(|x| x.is_finite()) {
        return Err(QualityError::InvalidInput {
            field: "external_wrench".into(),
            reason: "must be finite".into(),
        });
    }
    for c in contacts {
        c.model.validate()?;
    }
    // Variable layout: 3 force components per contact, then one moment per soft finger.
    let nc = contacts.len();
    let soft: Vec<Option<usize>> = {
        let mut next = 3 * nc;
        contacts
            .iter()
            .map(|c| {
                matches!(c.model, ContactModel::SoftFinger { .. }).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    };
    let n = 3 * nc + soft.iter().flatten().count();
    let mut prob = ConicProblem::new(n);
    prob.p_diag = vec![2.0; n];
    // Equilibrium rows: A x = −w.
    for r in 0..6 {
        let mut a = vec![0.0; n];
        for (i, c) in contacts.iter().enumerate() {
            let rvec = c.position - center;
            for k in 0..3 {
                let e = Vector3::ith(k, 1.0);
                let col = if r < 3 { e[r] } else { rvec.cross(&e)[r - 3] };
                a[3 * i + k] = col;
            }
            if let Some(j) = soft[i] {
                a[j] = if r < 3 { 0.0 } else { c.normal[r - 3] };
            }
        }
        prob.row(a, -w[r]);
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(6)];
    // Normal force ≥ 0 and frictionless tangential = 0 / torsion bounds (linear rows).
    let mut nonneg = 0;
    let mut zero_rows = Vec::new();
    for (i, c) in contacts.iter().enumerate() {
        let nv = c.normal.into_inner();
        // s = b − a·x = −n·f ≥ 0  →  a = n, b = 0.
        let mut a = vec![0.0; n];
        a[3 * i..3 * i + 3].copy_from_slice(nv.as_slice());
        prob.row(a, 0.0);
        nonneg += 1;
        if let (ContactModel::SoftFinger { torsional, .. }, Some(j)) = (c.model, soft[i]) {
            // γ fₙ ∓ τ ≥ 0: s = −γ n·f ∓ τ → a = γ n ± e_τ.
            for sign in [1.0, -1.0] {
                let mut a = vec![0.0; n];
                for k in 0..3 {
                    a[3 * i + k] = torsional * nv[k];
                }
                a[j] = sign;
                prob.row(a, 0.0);
                nonneg += 1;
            }
        }
        if matches!(c.model, ContactModel::Frictionless) || c.model.friction() == 0.0 {
            zero_rows.push(i);
        }
    }
    cones.push(NonnegativeConeT(nonneg));
    // Frictionless (or μ = 0): t₁·f = t₂·f = 0.
    if !zero_rows.is_empty() {
        for &i in &zero_rows {
            let (t1, t2) = contacts[i].tangents();
            for t in [t1, t2] {
                let mut a = vec![0.0; n];
                a[3 * i..3 * i + 3].copy_from_slice(t.as_slice());
                prob.row(a, 0.0);
            }
        }
        cones.push(ZeroConeT(2 * zero_rows.len()));
    }
    // Friction cones: s = (μ fₙ, t₁·f, t₂·f) = −A x → A = (μ n, −t₁, −t₂).
    for (i, c) in contacts.iter().enumerate() {
        let mu = c.model.friction();
        if mu == 0.0 {
            continue;
        }
        let nv = c.normal.into_inner();
        let (t1, t2) = c.tangents();
        let mut a = vec![0.0; n];
        for k in 0..3 {
            a[3 * i + k] = mu * nv[k];
        }
        prob.row(a, 0.0);
        for t in [t1, t2] {
            let mut a = vec![0.0; n];
            for k in 0..3 {
                a[3 * i + k] = -t[k];
            }
            prob.row(a, 0.0);
        }
        cones.push(SecondOrderConeT(3));
    }
    prob.cones = cones;
    let sol = prob.solve(1e-10)?;
    if infeasible(sol.status) {
        return Err(QualityError::Infeasible {
            status: format!("{:?}", sol.status),
        });
    }
    if !solved(sol.status) {
        return Err(QualityError::Solver {
            status: format!("grasp-force SOCP: {:?}", sol.status),
        });
    }
    let forces: Vec<Vector3> = (0..nc)
        .map(|i| Vector3::new(sol.x[3 * i], sol.x[3 * i + 1], sol.x[3 * i + 2]))
        .collect();
    let normal_moments: Vec<f64> = soft.iter().map(|j| j.map_or(0.0, |j| sol.x[j])).collect();
    let mut total = w;
    for (i, c) in contacts.iter().enumerate() {
        let wr = Wrench::from_force_at(forces[i], &c.position, &center);
        total += wr.to_vector();
        for k in 0..3 {
            total[3 + k] += normal_moments[i] * c.normal[k];
        }
    }
    let objective = forces.iter().map(|f| f.norm_squared()).sum::<f64>()
        + normal_moments.iter().map(|t| t * t).sum::<f64>();
    Ok(GraspForces {
        forces,
        normal_moments,
        info: GraspForceInfo {
            iterations: sol.iterations,
            equilibrium_residual: total.norm(),
            objective,
        },
    })
}
