//! An interior point of `A x ≤ d` by linear programming (clarabel): the Chebyshev centre.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use grasp_core::{Point3, Vector3};

use crate::error::PreshapeError;
use crate::halfspaces::HalfspaceSystem;

/// The LP's answer.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChebyshevCenter {
    /// Centre of the largest inscribed ball (m, `world`), or of the capped ball.
    pub center: Point3,
    /// The LP's radius `t` (m); the caller recomputes the true slack.
    pub radius: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Maximises `t` s.t. `a_i·x + t ≤ d_i`, `t ≤ B·L`, `|x_k − r_k| ≤ B·L` (unit normals
/// `a_i`; `r` a reference point, `L` > 0 a length scale, `B` = `search_box`).
///
/// The problem is solved in the dimensionless unknowns `u = (x − r)/L`, `τ = t/L`, so every
/// datum is O(1) whatever the scene's size. The box keeps the LP bounded when `P` is not;
/// the caller detects unboundedness separately.
pub(crate) fn chebyshev_center(
    h: &HalfspaceSystem,
    reference: &Point3,
    scale: f64,
    search_box: f64,
) -> Result<ChebyshevCenter, PreshapeError> {
    let m = h.len();
    let rows = m + 1 + 6;
    // Column-major triplets of the constraint matrix G z ≤ b, z = (u, τ).
    let mut cols: [Vec<(usize, f64)>; 4] = Default::default();
    let mut b = Vec::with_capacity(rows);
    for (i, (a, d)) in h.normals.iter().zip(&h.offsets).enumerate() {
        for (k, col) in cols.iter_mut().take(3).enumerate() {
            if a[k] != 0.0 {
                col.push((i, a[k]));
            }
        }
        cols[3].push((i, 1.0));
        b.push((d - a.dot(&reference.coords)) / scale);
    }
    cols[3].push((m, 1.0));
    b.push(search_box);
    for (k, col) in cols.iter_mut().take(3).enumerate() {
        col.push((m + 1 + 2 * k, 1.0));
        col.push((m + 2 + 2 * k, -1.0));
        b.push(search_box);
        b.push(search_box);
    }
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for col in &cols {
        for &(r, v) in col {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let g = CscMatrix::new(rows, 4, colptr, rowval, nzval);
    let p = CscMatrix::<f64>::zeros((4, 4));
    let q = [0.0, 0.0, 0.0, -1.0];
    let cones = [NonnegativeConeT(rows)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .map_err(|e| PreshapeError::LinearProgram {
            status: format!("settings: {e:?}"),
        })?;
    let mut solver = DefaultSolver::new(&p, &q, &g, &b, &cones, settings).map_err(|e| {
        PreshapeError::LinearProgram {
            status: format!("setup: {e:?}"),
        }
    })?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        status => {
            return Err(PreshapeError::LinearProgram {
                status: format!("{status:?}"),
            });
        }
    }
    let u = Vector3::new(sol.x[0], sol.x[1], sol.x[2]);
    Ok(ChebyshevCenter {
        center: reference + u * scale,
        radius: sol.x[3] * scale,
        iterations: sol.iterations,
    })
}
