//! Force closure decided exactly (counting, rank, then the origin strictly inside the hull
//! of the primitive wrenches: Q3 > 0 by the pruned hull search), the independent linear
//! program (clarabel) that cross-checks it, their agreement bounds, and the LP ray distance
//! to the grasp wrench space used to cross-check Q3.
//!
//! A grasp is force closure iff its primitive wrenches `wⱼ` positively span the wrench space
//! (Mishra, Schwartz & Sharir 1987; Murray, Li & Sastry Sec. 5.3): `rank W = dim` **and** the
//! origin is a strictly positive combination, i.e. it lies strictly inside `conv{wⱼ}`
//! (ε > 0), equivalently the LP `max t  s.t.  Σ λⱼ wⱼ = 0, Σ λⱼ = 1, λⱼ ≥ t` has `t* > 0`.

use std::ops::ControlFlow;

use crate::WrenchSpace;
use clarabel::solver::SupportedConeT::{NonnegativeConeT, ZeroConeT};
use grasp_core::{Contact, ContactModel, Point3, Unit, Vector3};

use crate::conic::{ConicProblem, infeasible, solved};
use crate::convex_hull::{ConvexHull, MAX_DIM};
use crate::error::QualityError;
use crate::ferrari_canny::ferrari_canny;
use crate::grasp_matrix::{GraspGeometry, primitive_wrenches};
use crate::li_sastry::measures_from_columns;
use crate::request::ValidatedRequest;
use crate::workspace::QualityWorkspace;

/// Margin `t*` above which the LP declares force closure (`t*` ≤ 1/k for k wrenches).
pub const FORCE_CLOSURE_MARGIN: f64 = 1e-7;

/// Absolute slack of the solver in the bounds of [`closure_agreement`] (the LP is solved
/// to a gap and feasibility tolerance of 1e-9, its optimum `t*` is at most 1/k).
pub const CLOSURE_AGREEMENT_SLACK: f64 = 1e-6;

/// How a [`ForceClosure`] verdict was reached, cheapest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ClosureDecision {
    /// Decided by counting: k ≤ dim primitive wrenches cannot positively span ℝ^dim (it
    /// needs at least dim + 1, e.g. 7 frictionless contacts in 3-D, 4 in the plane).
    TooFewWrenches,
    /// Decided by rank: the wrenches do not span the wrench space
    /// ([`crate::RANK_THRESHOLD`] on the Gram matrix).
    RankDeficient,
    /// Decided by the LP of [`force_closure_lp`], solved (or certified infeasible) at the
    /// first attempt.
    LinearProgram,
    /// Decided by the LP of [`force_closure_lp`] at its second attempt (more iterations,
    /// looser tolerance), after the first stopped without converging.
    LinearProgramRetried,
    /// Decided by the exact hull test (ε > 0, [`crate::ConvexHull::nearest_facet`]): always
    /// in [`force_closure`]; in [`force_closure_lp`] when the LP did not converge twice or
    /// its margin is within [`CLOSURE_AGREEMENT_SLACK`] of 0 (the boundary, where the
    /// solver's accuracy cannot decide).
    Hull,
}

/// Result of [`force_closure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceClosure {
    /// Whether the grasp is force closure.
    pub force_closure: bool,
    /// The LP optimum `t*` (the smallest weight of a convex combination of the primitive
    /// wrenches that equals zero, maximised; [`force_closure_lp`] only); `None` when the
    /// origin is not in their hull or the LP was not run or did not converge (see
    /// `decided_by`).
    pub margin: Option<f64>,
    /// `‖Σ λⱼ wⱼ‖` of the LP solution behind `margin` (its equality residual, at the
    /// solver's tolerance); `None` with `margin`.
    pub lp_residual: Option<f64>,
    /// Whether the primitive wrenches span the wrench space (rank test on `W Wᵀ`).
    pub spans: bool,
    /// Interior-point iterations of the LP (summed over attempts; 0 when decided without
    /// it).
    pub iterations: u32,
    /// Which test decided.
    pub decided_by: ClosureDecision,
}

/// Whether `contacts` (points and unit outward normals, `world`, m) are force closure in 3-D
/// as hard fingers with Coulomb friction `friction`, torques about `center_of_mass`:
/// [`force_closure`] with 8-edge cones and no torque scaling. The test the pipeline's
/// acceptance applies to every grasp, and the serial search to its candidates.
pub fn hard_finger_force_closure(
    contacts: &[(Point3, Unit<Vector3>)],
    center_of_mass: Point3,
    friction: f64,
    ws: &mut QualityWorkspace,
) -> Result<bool, QualityError> {
    let model = ContactModel::HardFinger { friction };
    let contacts = contacts
        .iter()
        .map(|(p, n)| Contact::new(*p, n.into_inner(), model))
        .collect::<Result<Vec<_>, _>>()?;
    let geometry = GraspGeometry::new(&contacts, center_of_mass, None, None, None)?;
    Ok(force_closure(&contacts, &geometry, None, 8, ws)?.force_closure)
}

/// Force closure of the grasp with the primitive wrenches of [`primitive_wrenches`],
/// decided exactly and cheapest first: **counting** (k ≤ dim wrenches never positively span
/// ℝ^dim), **rank** ([`crate::RANK_THRESHOLD`]), then the **hull**: the origin strictly
/// inside `conv{wⱼ}` ([`crate::ConvexHull::contains_origin_strictly`]: the pruned
/// nearest-facet search, stopped once decided) — the same verdict as the report's
/// `force_closure` (Q3 > 0, `ε > tolerance`), so the two always agree. No solver, never a convergence failure; errors only
/// on invalid input. [`force_closure_lp`] is the independent LP decision.
pub fn force_closure(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    ws: &mut QualityWorkspace,
) -> Result<ForceClosure, QualityError> {
    primitive_wrenches(
        contacts,
        geometry,
        model_override,
        cone_edges,
        &mut ws.wrenches,
    )?;
    exact_force_closure(geometry.dim(), &ws.wrenches, &mut ws.hull)
}

/// Force closure of an explicit set of wrenches (first `dim` entries of each), decided as
/// [`force_closure`] says.
pub fn force_closure_of_wrenches(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
) -> Result<ForceClosure, QualityError> {
    exact_force_closure(dim, wrenches, &mut ConvexHull::new())
}

/// Counting and rank: `Break(verdict)` when they decide (not force closure), else
/// `Continue` with the verdict so far (`spans` set).
fn counting_and_rank(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
) -> ControlFlow<ForceClosure, ForceClosure> {
    let mut out = ForceClosure {
        force_closure: false,
        margin: None,
        lp_residual: None,
        spans: false,
        iterations: 0,
        decided_by: ClosureDecision::TooFewWrenches,
    };
    out.spans = wrenches_span(dim, wrenches);
    if wrenches.len() <= dim {
        return ControlFlow::Break(out);
    }
    if !out.spans {
        out.decided_by = ClosureDecision::RankDeficient;
        return ControlFlow::Break(out);
    }
    ControlFlow::Continue(out)
}

/// [`force_closure`] with the hull workspace given.
fn exact_force_closure(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
    hull: &mut ConvexHull,
) -> Result<ForceClosure, QualityError> {
    let mut out = match counting_and_rank(dim, wrenches) {
        ControlFlow::Continue(out) => out,
        ControlFlow::Break(decided) => return Ok(decided),
    };
    hull_decides(dim, wrenches, hull, &mut out)?;
    Ok(out)
}

/// The exact test: the origin strictly inside the hull of the wrenches.
fn hull_decides(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
    hull: &mut ConvexHull,
    out: &mut ForceClosure,
) -> Result<(), QualityError> {
    out.force_closure = hull.contains_origin_strictly(dim, wrenches)?;
    out.decided_by = ClosureDecision::Hull;
    Ok(())
}

/// Force closure decided by the LP `max t s.t. Σ λⱼ wⱼ = 0, Σ λⱼ = 1, λⱼ ≥ t` (clarabel),
/// independently of the hull: the cross-check of [`force_closure`] (their agreement is
/// [`closure_agreement`]), and the source of the margin `t*`.
///
/// Counting and rank decide first, as in [`force_closure`]; the LP is retried once with
/// more iterations and a looser tolerance; if it still stops, or its margin is within
/// [`CLOSURE_AGREEMENT_SLACK`] of zero, the exact hull test decides
/// ([`ClosureDecision::Hull`]). Never a solver error; errors only on invalid input.
pub fn force_closure_lp(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    ws: &mut QualityWorkspace,
) -> Result<ForceClosure, QualityError> {
    primitive_wrenches(
        contacts,
        geometry,
        model_override,
        cone_edges,
        &mut ws.wrenches,
    )?;
    force_closure_lp_of_wrenches(geometry.dim(), &ws.wrenches)
}

/// [`force_closure_lp`] of an explicit set of wrenches (first `dim` entries of each).
pub fn force_closure_lp_of_wrenches(
    dim: usize,
    wrenches: &[[f64; MAX_DIM]],
) -> Result<ForceClosure, QualityError> {
    let mut out = match counting_and_rank(dim, wrenches) {
        ControlFlow::Continue(out) => out,
        ControlFlow::Break(decided) => return Ok(decided),
    };
    let lp = closure_lp(dim, wrenches);
    for (attempt, (tolerance, max_iter)) in [(1e-9, 200), (1e-7, 1000)].into_iter().enumerate() {
        let sol = lp.solve_with(tolerance, max_iter)?;
        out.iterations += sol.iterations;
        let margin = if solved(sol.status) {
            Some(sol.x[wrenches.len()])
        } else if infeasible(sol.status) {
            None
        } else {
            continue;
        };
        out.margin = margin;
        out.lp_residual = margin.map(|_| {
            let mut r = [0.0; MAX_DIM];
            for (w, l) in wrenches.iter().zip(&sol.x) {
                for k in 0..dim {
                    r[k] += l * w[k];
                }
            }
            r[..dim].iter().map(|x| x * x).sum::<f64>().sqrt()
        });
        if margin.is_some_and(|t| t.abs() <= CLOSURE_AGREEMENT_SLACK) {
            // On the boundary within the solver's accuracy: the exact test decides.
            break;
        }
        out.force_closure = margin.is_some_and(|t| t > FORCE_CLOSURE_MARGIN);
        out.decided_by = if attempt == 0 {
            ClosureDecision::LinearProgram
        } else {
            ClosureDecision::LinearProgramRetried
        };
        return Ok(out);
    }
    hull_decides(dim, wrenches, &mut ConvexHull::new(), &mut out)?;
    Ok(out)
}

/// Whether the wrenches span ℝ^dim: the smallest eigenvalue of `W Wᵀ` above
/// [`crate::RANK_THRESHOLD`] `· trace` (σ_min ≳ 3e-7 ‖W‖_F). The one rank rule of force
/// closure: [`force_closure`] and the report's `force_closure` both apply it, so a
/// numerically rank-deficient grasp (whose ε ≤ σ_min is then at most ~3e-7 ‖W‖_F) is not
/// force closure in either.
pub(crate) fn wrenches_span(dim: usize, wrenches: &[[f64; MAX_DIM]]) -> bool {
    measures_from_columns(dim, wrenches).q1_min_singular_value > 0.0
}

/// The LP `max t  s.t.  Σ λⱼ wⱼ = 0, Σ λⱼ = 1, λⱼ ≥ t` over `x = (λ, t)`.
fn closure_lp(dim: usize, wrenches: &[[f64; MAX_DIM]]) -> ConicProblem {
    convex_combination_lp(dim, wrenches, &[0.0; MAX_DIM], 1.0)
}

/// The LP `max s  s.t.  Σ λⱼ pⱼ = s·c, Σ λⱼ = 1, λⱼ ≥ β s` over `x = (λ, s)`: how far along
/// `c` (or, with `c = 0` and `β = 1`, how deep inside) a convex combination of `points`
/// reaches. The first `dim` entries of each point and of `c` count.
fn convex_combination_lp(
    dim: usize,
    points: &[[f64; MAX_DIM]],
    c: &[f64],
    beta: f64,
) -> ConicProblem {
    let k = points.len();
    let mut lp = ConicProblem::new(k + 1);
    lp.q[k] = -1.0;
    for r in 0..dim {
        let mut a: Vec<f64> = points.iter().map(|w| w[r]).collect();
        a.push(0.0 - c[r]);
        lp.row(a, 0.0);
    }
    let mut a = vec![1.0; k];
    a.push(0.0);
    lp.row(a, 1.0);
    for j in 0..k {
        let mut a = vec![0.0; k + 1];
        a[j] = -1.0;
        a[k] = beta;
        lp.row(a, 0.0);
    }
    lp.cones = vec![ZeroConeT(dim + 1), NonnegativeConeT(k)];
    lp
}

/// The LP margin and the hull's ε of one grasp side by side, with the bounds that tie
/// them ([`closure_agreement`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureAgreement {
    /// Q3 (L1 Ferrari–Canny ε) from the exact hull; 0 when not force closure (also when
    /// the wrenches do not span, [`ForceClosure::spans`]).
    pub epsilon: f64,
    /// The LP optimum `t*` when the verdict came from a solved LP.
    pub margin: Option<f64>,
    /// `ε / (k (ε + |w̄|))`, `w̄` the mean primitive wrench: `t*` is at least this
    /// (−∞ when ε = 0).
    pub margin_lower_bound: f64,
    /// `(h + δ) / (h + D)` over the nearest facet's normal `u`, with `h = max(0, max_j
    /// u·wⱼ)` (ε when force closure), `D = max_j −u·wⱼ` and δ the LP's equality residual
    /// ([`ForceClosure::lp_residual`]): `t*` is at most this (0 when ε = 0 and δ = 0).
    pub margin_upper_bound: f64,
    /// The verdict of the hull test: ε > 0 and the wrenches span.
    pub hull_force_closure: bool,
    /// Whether the LP verdict agrees with the hull: the margin within
    /// [`CLOSURE_AGREEMENT_SLACK`] of the bounds, and the same verdict unless the margin is
    /// within the slack of 0 (both tests at the boundary) or the hull says "not force
    /// closure" and the margin is within what the LP's residual allows (a wrench space so
    /// thin in some direction, `D` small, that the LP's tolerance cannot resolve it).
    pub agrees: bool,
}

/// Compares a [`ForceClosure`] verdict of `request` with the exact hull.
///
/// With ε the inscribed radius of the L1 grasp wrench space (k primitive wrenches `wⱼ`,
/// mean `w̄`) and `t*` the LP optimum, the two are tied by
/// `ε / (k (ε + |w̄|)) ≤ t* ≤ ε / (ε + D)` — lower: the origin is the combination
/// `(1 − θ) q + θ w̄` with `q = −θ/(1 − θ) w̄` inside the ε-ball for `θ = ε/(ε + |w̄|)`, so
/// every weight is at least θ/k; upper: along the nearest facet's normal `u` (support
/// `h = max_j u·wⱼ`, = ε when force closure, ≤ 0 otherwise), `Σ λⱼ (h − u·wⱼ) = h − u·r`
/// with every term ≥ 0 and `r = Σ λⱼ wⱼ` the LP's residual (`|r| = δ`, 0 in exact
/// arithmetic), so `t* (h + D) ≤ h + δ`. Hence `t* > 0 ⇔ ε > 0` for an exact LP, and in
/// floating point the verdicts can differ only where `t*` is within
/// [`CLOSURE_AGREEMENT_SLACK`] of zero or where δ allows it. `agrees` checks exactly that.
pub fn closure_agreement(
    request: &ValidatedRequest,
    verdict: &ForceClosure,
    ws: &mut QualityWorkspace,
) -> Result<ClosureAgreement, QualityError> {
    let q = ferrari_canny(
        &request.contacts,
        &request.geometry,
        &WrenchSpace {
            cone_edges: request.cone_edges,
            ..WrenchSpace::default()
        },
        ws,
    )?;
    let dim = request.geometry.dim();
    let hull_fc = q.epsilon > 0.0 && wrenches_span(dim, &ws.wrenches);
    let eps = if hull_fc { q.epsilon } else { 0.0 };
    let k = ws.wrenches.len() as f64;
    let mut mean = [0.0; MAX_DIM];
    let mut depth = f64::NEG_INFINITY;
    let mut support = f64::NEG_INFINITY;
    for w in &ws.wrenches {
        let mut s = 0.0;
        for r in 0..dim {
            mean[r] += w[r] / k;
            s += q.nearest_facet_normal[r] * w[r];
        }
        depth = depth.max(-s);
        support = support.max(s);
    }
    let mean_norm = mean[..dim].iter().map(|x| x * x).sum::<f64>().sqrt();
    let residual = verdict.lp_residual.unwrap_or(0.0);
    let h = if hull_fc { eps } else { support.max(0.0) };
    // t* ≤ (h + δ)/(h + D); not force closure and exact: t* ≤ 0 (negative when the origin
    // needs a negative weight).
    let upper = if h + depth > 0.0 {
        (h + residual) / (h + depth)
    } else {
        0.0
    };
    let lower = if hull_fc {
        eps / (k * (eps + mean_norm))
    } else {
        f64::NEG_INFINITY
    };
    let agrees = match verdict.margin {
        Some(t) => {
            t >= lower - CLOSURE_AGREEMENT_SLACK
                && t <= upper + CLOSURE_AGREEMENT_SLACK
                && (verdict.force_closure == hull_fc
                    || t.abs() <= CLOSURE_AGREEMENT_SLACK
                    || !hull_fc)
        }
        None => verdict.force_closure == hull_fc || (hull_fc && lower <= CLOSURE_AGREEMENT_SLACK),
    };
    Ok(ClosureAgreement {
        epsilon: eps,
        margin: verdict.margin,
        margin_lower_bound: lower,
        margin_upper_bound: upper,
        hull_force_closure: hull_fc,
        agrees,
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
    let lp = convex_combination_lp(dim, points, u, 0.0);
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
