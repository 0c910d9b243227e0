//! The reticulum's dynamics and their time integration (thesis Sec. 3.3):
//! `m ẍ_i + b ẋ_i + k Σ_j (x_i − x_j) = α_i F_a n_i`, integrated by semi-implicit
//! (symplectic) Euler with implicit damping and a per-step displacement cap.

use grasp_core::{Point3, Vector3};

use crate::reticulum::Reticulum;

/// The spring stability bound (s): `dt ≤ sqrt(m / (k λ̂))`, `λ̂` =
/// [`Reticulum::laplacian_bound`].
///
/// Derivation: the springs are `m ẍ = −k L x` with `L` the graph Laplacian of the
/// reticulum (`4x_ij − Σ neighbours` for grid points, `n_m x_pole − Σ parallel` for the
/// poles, eq. of Sec. 3.3). Its eigenvalues satisfy `λ_max(L) ≤ max over edges (u, v) of
/// deg u + deg v = max(n_m + 4, 8) = λ̂`, so the fastest mode has `ω_max ≤ sqrt(k λ̂ / m)`.
/// Symplectic Euler is stable for `ω dt < 2`; implicit damping only adds dissipation.
/// Taking half the limit (`c = 0.5`) gives the bound above. For the thesis' values and
/// `n_s = 1500` (`n_m = 39`): `sqrt(1e-3 / (0.3e-3 · 43)) ≈ 0.28 s`.
pub fn spring_stable_time_step(mass: f64, stiffness: f64, laplacian_bound: f64) -> f64 {
    (mass / (stiffness * laplacian_bound)).sqrt()
}

/// The force-limited step (s): `dt = sqrt(max_step · m / F_a)`, so that a point starting
/// from rest under the full attraction moves exactly `max_step` in one step
/// (`a dt² = max_step`, `a = F_a / m`). With the thesis' `F_a / m = 5000 m/s²` and a
/// 1.9 mm cap (n_s = 1500 on a 7 cm sphere) this is ≈ 0.6 ms: the attraction, not the
/// springs, sets the time scale.
pub fn force_limited_time_step(mass: f64, attraction: f64, max_step: f64) -> f64 {
    (max_step * mass / attraction).sqrt()
}

/// One explicit step of the reticulum's equations of motion (Sec. 3.3), world frame, SI.
///
/// Scheme (semi-implicit Euler, damping implicit):
/// ```text
/// v⁺ = (v + dt/m · (α F_a n(x) + k Σ_j (x_j − x))) / (1 + dt b/m),  clamped to |v⁺| ≤ v_max
/// x⁺ = x + dt v⁺
/// ```
/// `n(x)` is the unit vector from `x` toward the centroid. The clamp `v_max = max_step/dt`
/// caps the displacement per step, so no point can jump across a thin part of the hull;
/// it removes energy, never adds it, so it cannot destabilise the scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator {
    /// Time step (s).
    pub dt: f64,
    /// Point mass `m` (kg).
    pub mass: f64,
    /// Spring stiffness `k` (N/m).
    pub stiffness: f64,
    /// Damper `b` (N s/m).
    pub damping: f64,
    /// Attraction magnitude `F_a` (N).
    pub attraction: f64,
    /// Speed cap `v_max` (m/s).
    pub max_speed: f64,
}

impl Integrator {
    /// Advances `positions`/`velocities` by one step. `alpha` is the per-point α,
    /// `centroid` the estimated centroid (world, m). Allocation-free: two passes, the first
    /// computes every velocity from the old positions, the second moves the points.
    pub fn step(
        &self,
        reticulum: &Reticulum,
        centroid: &Point3,
        alpha: &[f64],
        positions: &mut [Point3],
        velocities: &mut [Vector3],
    ) {
        let h_over_m = self.dt / self.mass;
        let damp = 1.0 / (1.0 + self.dt * self.damping / self.mass);
        for (i, v) in velocities.iter_mut().enumerate() {
            let x = positions[i];
            let mut spring = Vector3::zeros();
            for &j in reticulum.neighbours(i) {
                spring += positions[j] - x;
            }
            let pull = self.pull(&x, centroid, alpha[i]);
            *v = self.capped((*v + (pull + spring * self.stiffness) * h_over_m) * damp);
        }
        for (x, v) in positions.iter_mut().zip(velocities.iter()) {
            *x += v * self.dt;
        }
    }
}

impl Integrator {
    /// The attraction `α F_a n(x)` on a point at `x` (N): `n(x)` the unit vector from `x`
    /// toward `centroid`, zero at the centroid itself.
    pub(crate) fn pull(&self, x: &Point3, centroid: &Point3, alpha: f64) -> Vector3 {
        let to_c = centroid - x;
        let d = to_c.norm();
        if d > 0.0 {
            to_c * (alpha * self.attraction / d)
        } else {
            Vector3::zeros()
        }
    }

    /// `v` scaled down to the speed cap `v_max` when it is faster.
    pub(crate) fn capped(&self, mut v: Vector3) -> Vector3 {
        let s2 = v.norm_squared();
        if s2 > self.max_speed * self.max_speed {
            v *= self.max_speed / s2.sqrt();
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_bounds() {
        let dt = spring_stable_time_step(1e-3, 0.3e-3, 43.0);
        assert!((dt - 0.278).abs() < 1e-3, "{dt}");
        let df = force_limited_time_step(1e-3, 5.0, 0.8e-3);
        assert!((df - 4.0e-4).abs() < 1e-6, "{df}");
    }
}
