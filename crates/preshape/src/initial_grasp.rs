//! The initial grasp configuration (thesis Sec. 3.4.1): fingertips equally spaced on the
//! ellipse cut by the plane through the centre parallel to the two minor axes.

use std::f64::consts::TAU;

use grasp_core::{Ellipsoid, Point3, Vector3};

use crate::error::PreshapeError;

/// `n_fingers` contact points and outward unit normals on `e`, in `e`'s frame (`world`, m).
///
/// The points lie on the ellipse `e ∩ {c + α e1 + β e2}` with `e1`, `e2` = columns 1 and 2
/// of `e.axes` (the two **minor** axes, semi-axes `a1 = semi_axes[1]`, `a2 = semi_axes[2]`),
/// at polar angles `θ_k = 2πk / n_f` measured from `e1` towards `e2`:
/// `p_k = c + r(θ_k)(cos θ_k e1 + sin θ_k e2)`, `r(θ) = 1/sqrt(cos²θ/a1² + sin²θ/a2²)`.
/// The normal is the ellipsoid's outward unit normal at `p_k` (`Ellipsoid::normal_at`).
///
/// When the minor semi-axes are near-equal (relative difference < 1e-3) the eigenvectors
/// are ill-defined within that plane: the start direction is then simply `e.axes` column 1
/// as stored (deterministic for a given ellipsoid, but arbitrary within the plane).
///
/// Errors: `n_fingers` outside `2..=5` ([`PreshapeError::FingerCount`]).
pub fn initial_grasp(
    e: &Ellipsoid,
    n_fingers: usize,
) -> Result<Vec<(Point3, Vector3)>, PreshapeError> {
    if !(2..=5).contains(&n_fingers) {
        return Err(PreshapeError::FingerCount { n_fingers });
    }
    let (a1, a2) = (e.semi_axes[1], e.semi_axes[2]);
    let e1: Vector3 = e.axes.column(1).into_owned();
    let e2: Vector3 = e.axes.column(2).into_owned();
    Ok((0..n_fingers)
        .map(|k| {
            let theta = TAU * k as f64 / n_fingers as f64;
            let (s, c) = theta.sin_cos();
            let r = 1.0 / ((c / a1).powi(2) + (s / a2).powi(2)).sqrt();
            let p = e.center + (e1 * c + e2 * s) * r;
            (p, e.normal_at(&p))
        })
        .collect())
}
