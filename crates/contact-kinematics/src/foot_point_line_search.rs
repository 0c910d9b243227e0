//! The backtracking step of the foot-point Newton iterations (the closest point of a chart
//! to a point, in 3-D and in the plane): the full Newton step, halved up to 30 times until
//! the squared distance does not grow (to a relative 1e-12, an absolute 1e-30).

/// Tries `step(α)` for `α = 1, ½, ¼, …` (30 halvings): `step` returns the candidate
/// parameters, the chart's derivatives there and the squared distance to the point (`None`
/// where the chart is not defined). The first candidate whose squared distance is at most
/// `e0 (1 + 1e-12) + 1e-30` is returned; `None` when none is (no descent: stationary to
/// machine precision).
pub(crate) fn backtracking_step<X, D>(
    e0: f64,
    mut step: impl FnMut(f64) -> Option<(X, D, f64)>,
) -> Option<(X, D)> {
    let mut alpha = 1.0;
    for _ in 0..30 {
        if let Some((x, d, e)) = step(alpha)
            && e <= e0 * (1.0 + 1e-12) + 1e-30
        {
            return Some((x, d));
        }
        alpha *= 0.5;
    }
    None
}
