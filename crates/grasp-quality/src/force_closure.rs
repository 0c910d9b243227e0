//! Force closure by a linear program (clarabel), independent of the convex hull, and the
//! LP ray distance to the grasp wrench space used to cross-check Q3.
//!
//! A grasp is force closure iff its primitive wrenches `wⱼ` positively span the wrench space
//! (Mishra, Schwartz & Sharir 1987; Murray, Li & Sastry Sec. 5.3): `rank W = dim` **and** the
//! origin is a strictly positive combination, i.e. the LP
//! `max t  s.t.  Σ λⱼ wⱼ = 0, Σ λⱼ = 1, λⱼ ≥ t` has `t* > 0`.

use clarabel::solver::SupportedConeT::{NonnegativeConeT, ZeroConeT};
use grasp_core::{Contact, ContactModel};

use crate::conic::{ConicProblem, infeasible, solved};
use crate::convex_hull::MAX_DIM;
use crate::error::QualityError;
use crate::grasp_matrix::{GraspGeometry, primitive_wrenches};
use crate::li_sastry::measures_from_columns;
use crate::workspace::QualityWorkspace;

/// Margin `t*` above which the LP declares force closure (`t*` ≤ 1/k for k wrenches).
pub const FORCE_CLOSURE_MARGIN: f64 = 1e-7;

/// Result of [`force_closure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceClosure {
    /// Whether the grasp is force closure.
    pub force_closure: bool,
    /// The LP optimum `t*` (the smallest weight of a convex combination of the primitive
    /// wrenches that equals zero, maximised); `None` when the origin is not in their hull.
    pub margin: Option<f64>,
    /// Whether the primitive wrenches span the wrench space (rank test on `W Wᵀ`).
    pub spans: bool,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Force closure of the grasp with the primitive wrenches of [`primitive_wrenches`].
pub fn force_closure(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    ws: &mut QualityWorkspace,
) -> Result<ForceClosure, QualityError> {
    if contacts.is_empty() {
        return Err(QualityError::InvalidInput {
            field: "contacts".into(),
            reason: "no contacts".into(),
        });
    }
    primitive_wrenches(
        contacts,
        geometry,
        model_override,
        cone_edges,
        &mut ws.wrenches,
    )?;
    force_closure_of_wrenches(geometry.dim(), &ws.wrenches)
}

/// Force closure of an explicit set of wrenches (first `dim` entries of each).
pub fn force_closure_of_wrenches(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
) -> Result<ForceClosure, QualityError> {
    let spans = measures_from_columns(dim, wrenches).q1_min_singular_value > 0.0;
    let k = wrenches.len();
    let mut lp = ConicProblem::new(k + 1);
    lp.q[k] = -1.0;
    for r in 0..dim {
        let mut a: Vec<f64> = wrenches.iter().map(|w| w[r]).collect();
        a.push(0.0);
        lp.row(a, 0.0);
    }
    let mut a = vec![1.0; k];
    a.push(0.0);
    lp.row(a, 1.0);
    for j in 0..k {
        let mut a = vec![0.0; k + 1];
        a[j] = -1.0;
        a[k] = 1.0;
        lp.row(a, 0.0);
    }
    lp.cones = vec![ZeroConeT(dim + 1), NonnegativeConeT(k)];
    let sol = lp.solve(1e-9)?;
    let margin = if solved(sol.status) {
        Some(sol.x[k])
    } else if infeasible(sol.status) {
        None
    } else {
        return Err(QualityError::Solver {
            status: format!("force-closure LP: {:?}", sol.status),
        });
    };
    Ok(ForceClosure {
        force_closure: spans && margin.is_some_and(|t| t > FORCE_CLOSURE_MARGIN),
        margin,
        spans,
        iterations: sol.iterations,
    })
}

/// The distance from the origin, along the unit direction `u`, to the boundary of the
/// convex hull of `points`: `max s  s.t.  s·u = Σ λⱼ pⱼ, Σ λⱼ = 1, λ ≥ 0` (an LP; the origin
/// must be inside the hull). For the nearest facet's normal this equals ε; along any
/// direction it is ≥ ε. `None` when the LP is infeasible (origin outside the hull).
pub fn ray_exit_distance(
    dim: usize,
    points: &[[f64; MAX_DIM]],
    u: &[f64],
) -> Result<Option<f64>, QualityError> {
    let k = points.len();
    let mut lp = ConicProblem::new(k + 1);
    lp.q[k] = -1.0;
    for r in 0..dim {
        let mut a: Vec<f64> = points.iter().map(|w| w[r]).collect();
        a.push(-u[r]);
        lp.row(a, 0.0);
    }
    let mut a = vec![1.0; k];
    a.push(0.0);
    lp.row(a, 1.0);
    for j in 0..k {
        let mut a = vec![0.0; k + 1];
        a[j] = -1.0;
        lp.row(a, 0.0);
    }
    lp.cones = vec![ZeroConeT(dim + 1), NonnegativeConeT(k)];
    let sol = lp.solve(1e-12)?;
    if solved(sol.status) {
        Ok(Some(sol.x[k]))
    } else if infeasible(sol.status) {
        Ok(None)
    } else {
        Err(QualityError::Solver {
            status: format!("ray LP: {:?}", sol.status),
        })
    }
}
