//! Q3, the Ferrari–Canny epsilon (1992), exact from the facets of the grasp wrench space
//! (GWS), its L∞ variant, and the GWS volume.
//!
//! * **L1 GWS** `W₁ = conv(⋃ᵢ {wᵢⱼ})`, the primitive wrenches of
//!   [`crate::primitive_wrenches`] (unit normal force per edge: total normal force ≤ 1).
//! * **L∞ GWS** `W∞ = ⊕ᵢ conv({0} ∪ {wᵢⱼ}ⱼ)`, the Minkowski sum of the per-contact hulls
//!   (each normal force ≤ 1). Computed exactly as the hull of all `∏ᵢ (mᵢ + 1)` sums of one
//!   point per contact (the vertices of a Minkowski sum are among those sums); the count is
//!   capped at [`MAX_MINKOWSKI_POINTS`].
//! * ε = the radius of the largest origin-centred ball inside the GWS = min over facets of
//!   the facet hyperplane's distance to the origin; 0 when the origin is not strictly inside
//!   (not force closure, or a GWS with empty interior).
//!
//! [`ferrari_canny`] finds ε without the whole hull by the best-first pruned Quickhull of
//! [`crate::ConvexHull::nearest_facet`] (exact: it only skips facets provably farther than
//! a support value already found; for random 4-contact grasps with 8-edge cones in 6-D it
//! creates about 200 facets where the full hull keeps about 1000, and is 6–8× faster). [`ferrari_canny_full_hull`] builds every facet (the
//! reference, and the GWS volume). Both are exact up to the hull's tolerance (1e-11
//! relative) and rounding.

// Dimension-generic loops index several fixed-size arrays with one k < dim.
#![allow(clippy::needless_range_loop)]

use grasp_core::{Contact, ContactModel};

use crate::convex_hull::{HullStatus, MAX_DIM};
use crate::error::QualityError;
use crate::grasp_matrix::{GraspGeometry, primitive_wrenches};
use crate::workspace::QualityWorkspace;

/// Largest number of Minkowski-sum points the L∞ variant builds a hull of.
pub const MAX_MINKOWSKI_POINTS: usize = 20_000;

/// Which grasp wrench space Q3 is measured in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WrenchSpaceNorm {
    /// L1: convex hull of all primitive wrenches (Ferrari–Canny's usual Q3).
    #[default]
    L1,
    /// L∞: Minkowski sum of the per-contact hulls (with the origin).
    LInf,
}

/// The grasp wrench space Q3 is measured in: the contact model (each contact's own, or
/// `model_override` for all), the friction-cone edges per contact, and the norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSpace {
    /// A contact model for every contact instead of each contact's own. Default `None`.
    pub model_override: Option<ContactModel>,
    /// Edges of each linearised friction cone. Default 8.
    pub cone_edges: usize,
    /// L1 or L∞. Default L1.
    pub norm: WrenchSpaceNorm,
}

impl Default for WrenchSpace {
    fn default() -> Self {
        Self {
            model_override: None,
            cone_edges: 8,
            norm: WrenchSpaceNorm::L1,
        }
    }
}

impl WrenchSpace {
    /// The L1 grasp wrench space (the thesis' Q3) with these contacts and cone edges.
    pub fn l1(model_override: Option<ContactModel>, cone_edges: usize) -> Self {
        Self {
            model_override,
            cone_edges,
            norm: WrenchSpaceNorm::L1,
        }
    }
}

/// Q3 of one grasp with the facet it is attained on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpsilonQuality {
    /// ε (same units as the wrench rows: N per unit normal force, torques scaled); 0 when
    /// the grasp is not force closure.
    pub epsilon: f64,
    /// Volume of the grasp wrench space (0 when its interior is empty): `Some` from
    /// [`ferrari_canny_full_hull`], `None` from [`ferrari_canny`], which does not build the
    /// whole hull (use [`gws_volume`]).
    pub gws_volume: Option<f64>,
    /// Outward unit normal of the nearest facet (first `dim` entries; zero when ε = 0 for
    /// lack of a full-dimensional hull).
    pub nearest_facet_normal: [f64; MAX_DIM],
    /// Facets visited: created by the pruned search ([`ferrari_canny`]) or the facet count
    /// of the full hull ([`ferrari_canny_full_hull`]).
    pub facets: usize,
}

/// Q3 (Ferrari–Canny epsilon) in the chosen norm, by the pruned nearest-facet search
/// ([`crate::ConvexHull::nearest_facet`]); `gws_volume` is `None`. Same value as
/// [`ferrari_canny_full_hull`] up to the hull tolerance.
pub fn ferrari_canny(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    space: &WrenchSpace,
    ws: &mut QualityWorkspace,
) -> Result<EpsilonQuality, QualityError> {
    let d = wrench_space_points(contacts, geometry, space, ws)?;
    let points = match space.norm {
        WrenchSpaceNorm::L1 => &ws.wrenches,
        WrenchSpaceNorm::LInf => &ws.minkowski,
    };
    let nf = ws.hull.nearest_facet(d, points)?;
    let mut q = EpsilonQuality {
        epsilon: 0.0,
        gws_volume: None,
        nearest_facet_normal: [0.0; MAX_DIM],
        facets: nf.facets_visited,
    };
    if nf.status == HullStatus::FullDimensional {
        q.nearest_facet_normal = nf.normal;
        if nf.distance > ws.hull.tolerance() {
            q.epsilon = nf.distance;
        }
    }
    Ok(q)
}

/// Q3 and the GWS volume in the chosen norm from the full hull (every facet; the reference
/// for [`ferrari_canny`], slower: ~1000 facets for 4 contacts × 8 edges in 6-D).
pub fn ferrari_canny_full_hull(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    space: &WrenchSpace,
    ws: &mut QualityWorkspace,
) -> Result<EpsilonQuality, QualityError> {
    let d = wrench_space_points(contacts, geometry, space, ws)?;
    let status = match space.norm {
        WrenchSpaceNorm::L1 => ws.hull.compute(d, &ws.wrenches)?,
        WrenchSpaceNorm::LInf => ws.hull.compute(d, &ws.minkowski)?,
    };
    Ok(epsilon_from_hull(ws, status))
}

/// Fills `ws.wrenches` (and `ws.minkowski` for L∞) and returns the wrench dimension.
fn wrench_space_points(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    space: &WrenchSpace,
    ws: &mut QualityWorkspace,
) -> Result<usize, QualityError> {
    let WrenchSpace {
        model_override,
        cone_edges,
        norm,
    } = *space;
    primitive_wrenches(
        contacts,
        geometry,
        model_override,
        cone_edges,
        &mut ws.wrenches,
    )?;
    if norm == WrenchSpaceNorm::LInf {
        let per_contact = edges_per_contact(contacts, geometry, model_override, cone_edges);
        minkowski_points(
            &ws.wrenches,
            &per_contact,
            geometry.dim(),
            &mut ws.minkowski,
        )?;
    }
    Ok(geometry.dim())
}

/// The L1 Q3 alone (the Ferrari–Canny epsilon of the thesis' comparison).
pub fn epsilon_l1(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    ws: &mut QualityWorkspace,
) -> Result<f64, QualityError> {
    Ok(ferrari_canny(
        contacts,
        geometry,
        &WrenchSpace::l1(model_override, cone_edges),
        ws,
    )?
    .epsilon)
}

/// The GWS volume (L1 hull of the primitive wrenches) — GraspIt!'s "volume" quality.
pub fn gws_volume(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    ws: &mut QualityWorkspace,
) -> Result<f64, QualityError> {
    let d = wrench_space_points(
        contacts,
        geometry,
        &WrenchSpace::l1(model_override, cone_edges),
        ws,
    )?;
    Ok(match ws.hull.compute(d, &ws.wrenches)? {
        HullStatus::Degenerate => 0.0,
        HullStatus::FullDimensional => ws.hull.volume(),
    })
}

fn epsilon_from_hull(ws: &QualityWorkspace, status: HullStatus) -> EpsilonQuality {
    let mut best = EpsilonQuality {
        epsilon: 0.0,
        gws_volume: Some(0.0),
        nearest_facet_normal: [0.0; MAX_DIM],
        facets: 0,
    };
    if status == HullStatus::Degenerate {
        return best;
    }
    let mut min = f64::INFINITY;
    let mut count = 0;
    for f in ws.hull.facets() {
        count += 1;
        if f.offset < min {
            min = f.offset;
            best.nearest_facet_normal[..f.normal.len()].copy_from_slice(f.normal);
        }
    }
    best.facets = count;
    best.gws_volume = Some(ws.hull.volume());
    best.epsilon = if min > ws.hull.tolerance() { min } else { 0.0 };
    best
}

/// Number of primitive wrenches each contact contributed (same rules as
/// [`primitive_wrenches`]).
fn edges_per_contact(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
) -> Vec<usize> {
    contacts
        .iter()
        .map(|c| {
            let model = model_override.unwrap_or(c.model);
            let base = if model.friction() == 0.0 {
                1
            } else if geometry.plane.is_some() {
                2
            } else {
                cone_edges
            };
            let torsion = match model {
                ContactModel::SoftFinger { torsional, .. }
                    if torsional > 0.0 && geometry.plane.is_none() =>
                {
                    2
                }
                _ => 0,
            };
            base + torsion
        })
        .collect()
}

/// All sums of one point per contact from `{0} ∪ {wᵢⱼ}`.
fn minkowski_points(
    wrenches: &[[f64; MAX_DIM]],
    per_contact: &[usize],
    dim: usize,
    out: &mut Vec<[f64; MAX_DIM]>,
) -> Result<(), QualityError> {
    let total = per_contact
        .iter()
        .try_fold(1usize, |acc, &m| acc.checked_mul(m + 1))
        .filter(|&t| t <= MAX_MINKOWSKI_POINTS);
    let Some(total) = total else {
        return Err(QualityError::InvalidInput {
            field: "contacts".into(),
            reason: format!(
                "L∞ grasp wrench space needs more than {MAX_MINKOWSKI_POINTS} Minkowski-sum points"
            ),
        });
    };
    out.clear();
    out.reserve(total);
    out.push([0.0; MAX_DIM]);
    let mut start = 0;
    for &m in per_contact {
        let len = out.len();
        for j in 0..m {
            let w = wrenches[start + j];
            for i in 0..len {
                let mut p = out[i];
                for k in 0..dim {
                    p[k] += w[k];
                }
                out.push(p);
            }
        }
        start += m;
    }
    Ok(())
}
