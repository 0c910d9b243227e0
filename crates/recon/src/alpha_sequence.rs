//! The α sequence of the attraction force (thesis Sec. 3.3): `α(0) = 1`,
//! `α ← −ε α` at every crossing of the visual-hull boundary.

use grasp_core::Vector3;

/// The α law of Sec. 3.3 plus the crossing velocity rule this crate adds.
///
/// The force on point `i` is `f_i = α_i F_a n_i`, `n_i` the unit vector toward the
/// estimated centroid. `α_i = 1` at the start (`−1` for a point that starts inside the
/// hull, so it is pushed out), and every time the point crosses the hull boundary (in or
/// out) `α_i ← −ε α_i`: the force reverses and shrinks geometrically.
///
/// **Why a velocity rule is needed.** Taken literally, the law does not converge for the
/// thesis' tiny damping (`b/m = 0.09 s⁻¹`): a point reaching the boundary with speed `v₀`
/// penetrates `v₀²/(2 ε a)` (`a = F_a/m`), comes back through the boundary with the same
/// speed `v₀` (energy is conserved in a constant field), and the next excursion is `1/ε`
/// times longer — the oscillation *grows*. So at each crossing the point keeps only a
/// fraction `r` of its velocity ([`crate::ReconParams::crossing_restitution`], default 0 =
/// reset). With restitution `r` the boundary speed shrinks by `r` per crossing and the
/// excursion by `r²/ε`, hence `r² < ε` is required (checked). With `r = 0` every
/// excursion starts from rest and the crossing sequence is a bisection of the boundary
/// along the point's path: the overshoot after crossing `t` is `O(ε^t)` times the
/// per-step displacement cap.
///
/// **Why a floor is needed.** The springs have zero rest length, so the membrane always
/// pulls itself inward with about `k h² · 2/R` per point (`h` the spacing, `R` the local
/// radius of curvature). The hull holds the surface only while `|α| F_a` exceeds that
/// pull; if `|α|` kept halving forever the springs would win and the surface would sink
/// into the hull. So `|α|` stops shrinking at `floor` ([`crate::ReconParams::alpha_tol`])
/// while it still reverses: `α ← −sign(α) max(ε|α|, floor)`. For the thesis' values the
/// pull is ≈ 8e-7 N against `1e-3 · 5 N`: four orders of magnitude of margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaSequence {
    /// Reversal factor `ε ∈ (0, 1)`.
    pub epsilon: f64,
    /// Velocity fraction `r ∈ [0, 1)` kept at a crossing.
    pub restitution: f64,
    /// Smallest `|α|` (> 0).
    pub floor: f64,
}

impl AlphaSequence {
    /// The initial `α`: `1` outside the hull, `−1` inside.
    pub fn initial(inside: bool) -> f64 {
        if inside { -1.0 } else { 1.0 }
    }

    /// Applies one step's crossings: wherever `inside_now[i] != inside_prev[i]`,
    /// `α_i ← −sign(α_i) max(ε|α_i|, floor)` and `v_i ← r v_i`; then `inside_prev ← inside_now`. Returns the
    /// number of crossings. Allocation-free; all slices have the same length.
    pub fn apply_crossings(
        &self,
        inside_prev: &mut [bool],
        inside_now: &[bool],
        alpha: &mut [f64],
        velocities: &mut [Vector3],
    ) -> usize {
        let mut crossings = 0;
        for (((prev, &now), a), v) in inside_prev
            .iter_mut()
            .zip(inside_now)
            .zip(alpha.iter_mut())
            .zip(velocities.iter_mut())
        {
            if *prev != now {
                *a = -a.signum() * (a.abs() * self.epsilon).max(self.floor);
                *v *= self.restitution;
                *prev = now;
                crossings += 1;
            }
        }
        crossings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reverses_and_shrinks() {
        let s = AlphaSequence {
            epsilon: 0.5,
            restitution: 0.0,
            floor: 0.2,
        };
        let mut prev = [false, false];
        let mut alpha = [1.0, 1.0];
        let mut v = [Vector3::x(), Vector3::y()];
        assert_eq!(
            s.apply_crossings(&mut prev, &[true, false], &mut alpha, &mut v),
            1
        );
        assert_eq!(alpha, [-0.5, 1.0]);
        assert_eq!(v[0], Vector3::zeros());
        assert_eq!(v[1], Vector3::y());
        assert_eq!(
            s.apply_crossings(&mut prev, &[false, false], &mut alpha, &mut v),
            1
        );
        assert_eq!(alpha, [0.25, 1.0]);
        s.apply_crossings(&mut prev, &[true, false], &mut alpha, &mut v);
        assert_eq!(alpha, [-0.2, 1.0]);
        assert_eq!(AlphaSequence::initial(true), -1.0);
    }
}
