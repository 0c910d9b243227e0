//! The reticulum's springs and damper integrated implicitly (backward Euler), with faer's
//! sparse Cholesky factorisation — the alternative to [`Integrator::step`]'s explicit
//! springs, selected by [`SpringIntegration::Implicit`].
//!
//! The equations of motion (thesis Sec. 3.3) are `m ẍ_i + b ẋ_i + k (L x)_i = α_i F_a n_i`
//! with `L` the Laplacian of the spring graph (`(L x)_i = Σ_j (x_i − x_j)`). Taking the
//! springs and the damper at the end of the step, `x⁺ = x + dt v⁺`:
//!
//! ```text
//! ((m + dt b) I + dt² k L) v⁺ = m v + dt (α F_a n(x) − k L x)
//! ```
//!
//! one sparse symmetric positive definite system per coordinate, the same matrix for all
//! three and for every step (dt is fixed): it is factored once, when the reconstruction is
//! built, and each step makes two triangular solves with three right-hand sides. The speed
//! cap and the position update are [`Integrator::step`]'s.
//!
//! **Why this is not the default** (measured, `cargo bench -p recon --bench recon --
//! spring_integration`; `docs/decisions/linear-algebra.md`): the time step is set by the
//! attraction and the displacement cap (`dt = √(max_step · m / F_a)`, 0.6 ms for the
//! thesis' values), three orders of magnitude below the springs' stability bound (0.28 s),
//! so implicit springs allow no longer step, and the steps to equilibrium are set by the
//! distance to travel over the cap and by the α bisection, not by the springs. The implicit
//! step then costs its solves for nothing.

use faer::linalg::solvers::SolveCore;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Side};
use grasp_core::{Point3, Vector3};

use crate::error::ReconError;
use crate::integrator::Integrator;
use crate::reticulum::Reticulum;

/// How the reticulum's springs and damper are integrated in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum SpringIntegration {
    /// Semi-implicit Euler with the springs explicit and the damper implicit
    /// ([`Integrator::step`]); the default.
    #[default]
    Explicit,
    /// Springs and damper implicit (backward Euler), one sparse Cholesky factorisation of
    /// `(m + dt b) I + dt² k L` per reconstruction (faer), see [`ImplicitSprings`].
    Implicit,
}

/// The factored system matrix of the implicit step and its right-hand-side workspace
/// (`n × 3`, one column per world coordinate). Built once; [`step`](Self::step) allocates
/// only faer's solve scratch.
#[derive(Debug, Clone)]
pub struct ImplicitSprings {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
    rhs: Mat<f64>,
}

impl ImplicitSprings {
    /// Factors `(m + dt b) I + dt² k L` for `reticulum`'s spring graph with `integrator`'s
    /// `m, b, k, dt`. Errors only if the factorisation fails (it cannot for positive `m`:
    /// the matrix is then strictly diagonally dominant).
    pub fn new(reticulum: &Reticulum, integrator: &Integrator) -> Result<Self, ReconError> {
        let n = reticulum.len();
        let dt = integrator.dt;
        let diag = integrator.mass + dt * integrator.damping;
        let spring = dt * dt * integrator.stiffness;
        // Lower triangle only (row ≥ column), each spring once.
        let mut entries = Vec::with_capacity(n + reticulum.n_springs());
        for i in 0..n {
            let nb = reticulum.neighbours(i);
            entries.push(Triplet::new(i, i, diag + spring * nb.len() as f64));
            for &j in nb {
                if j < i {
                    entries.push(Triplet::new(i, j, -spring));
                }
            }
        }
        let failed = |message: String| ReconError::SpringFactorisation { message };
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
            .map_err(|e| failed(format!("assembling the matrix: {e:?}")))?;
        let llt = a
            .sp_cholesky(Side::Lower)
            .map_err(|e| failed(format!("the Cholesky factorisation: {e:?}")))?;
        Ok(Self {
            llt,
            rhs: Mat::zeros(n, 3),
        })
    }

    /// One step of the module's scheme: the velocities from the old positions by the sparse
    /// solve, capped at `integrator.max_speed`, then `x⁺ = x + dt v⁺`. The arguments are
    /// [`Integrator::step`]'s.
    pub fn step(
        &mut self,
        integrator: &Integrator,
        reticulum: &Reticulum,
        centroid: &Point3,
        alpha: &[f64],
        positions: &mut [Point3],
        velocities: &mut [Vector3],
    ) {
        let dt = integrator.dt;
        let k = integrator.stiffness;
        for (i, v) in velocities.iter().enumerate() {
            let x = positions[i];
            let mut laplacian = Vector3::zeros();
            for &j in reticulum.neighbours(i) {
                laplacian += x - positions[j];
            }
            let pull = integrator.pull(&x, centroid, alpha[i]);
            let r = v * integrator.mass + (pull - laplacian * k) * dt;
            for c in 0..3 {
                self.rhs[(i, c)] = r[c];
            }
        }
        self.llt
            .solve_in_place_with_conj(Conj::No, self.rhs.as_mut());
        for (i, (x, v)) in positions.iter_mut().zip(velocities.iter_mut()).enumerate() {
            *v = integrator.capped(Vector3::new(
                self.rhs[(i, 0)],
                self.rhs[(i, 1)],
                self.rhs[(i, 2)],
            ));
            *x += *v * dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::Ellipsoid;

    fn integrator(dt: f64) -> Integrator {
        Integrator {
            dt,
            mass: 1e-3,
            stiffness: 0.3e-3,
            damping: 0.09e-3,
            attraction: 5.0,
            max_speed: f64::INFINITY,
        }
    }

    /// The solve satisfies the backward-Euler equation it stands for, checked by applying
    /// the matrix `(m + dt b) I + dt² k L` to the new velocities (springs only: α = 0).
    #[test]
    fn the_step_solves_the_backward_euler_system() {
        let ret = Reticulum::new(402).unwrap();
        let e = Ellipsoid::sphere(Point3::origin(), 0.07).unwrap();
        let mut x = ret.initial_positions(&e);
        // Uneven positions so the springs pull.
        for (i, p) in x.iter_mut().enumerate() {
            *p += Vector3::new(1e-3 * ((i % 7) as f64), -1e-3 * ((i % 5) as f64), 0.0);
        }
        let x0 = x.clone();
        let v0: Vec<Vector3> = (0..x.len())
            .map(|i| Vector3::new(0.01 * (i % 3) as f64, 0.0, -0.02))
            .collect();
        let mut v = v0.clone();
        let it = integrator(0.05);
        let mut imp = ImplicitSprings::new(&ret, &it).unwrap();
        let alpha = vec![0.0; x.len()];
        imp.step(&it, &ret, &Point3::origin(), &alpha, &mut x, &mut v);
        let (m, b, k, dt) = (it.mass, it.damping, it.stiffness, it.dt);
        let mut worst = 0.0f64;
        for i in 0..x.len() {
            let mut lv = Vector3::zeros();
            let mut lx = Vector3::zeros();
            for &j in ret.neighbours(i) {
                lv += v[i] - v[j];
                lx += x0[i] - x0[j];
            }
            let lhs = v[i] * (m + dt * b) + lv * (dt * dt * k);
            let rhs = v0[i] * m - lx * (k * dt);
            worst = worst.max((lhs - rhs).norm());
            assert!((x[i] - (x0[i] + v[i] * dt)).norm() < 1e-15);
        }
        assert!(worst < 1e-15, "residual {worst}");
    }

    /// At a step far below the springs' time scale the implicit and explicit steps agree
    /// to second order in dt.
    #[test]
    fn small_steps_agree_with_the_explicit_scheme() {
        let ret = Reticulum::new(402).unwrap();
        let e = Ellipsoid::new(
            Point3::new(0.0, 0.0, 0.1),
            grasp_core::Matrix3::identity(),
            Vector3::new(0.08, 0.06, 0.05),
        )
        .unwrap();
        let x0 = ret.initial_positions(&e);
        let alpha = vec![1.0; x0.len()];
        let c = Point3::new(0.0, 0.0, 0.1);
        let it = Integrator {
            max_speed: 2.0,
            ..integrator(6e-4)
        };
        let (mut xe, mut ve) = (x0.clone(), vec![Vector3::zeros(); x0.len()]);
        let (mut xi, mut vi) = (x0.clone(), vec![Vector3::zeros(); x0.len()]);
        let mut imp = ImplicitSprings::new(&ret, &it).unwrap();
        for _ in 0..20 {
            it.step(&ret, &c, &alpha, &mut xe, &mut ve);
            imp.step(&it, &ret, &c, &alpha, &mut xi, &mut vi);
        }
        let moved = (xe[0] - x0[0]).norm();
        let gap = xe
            .iter()
            .zip(&xi)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(moved > 1e-3, "{moved}");
        assert!(gap < 1e-3 * moved, "gap {gap} against a move of {moved}");
    }
}
