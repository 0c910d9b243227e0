//! Convex hull of a point set in ℝ^d, 2 ≤ d ≤ 6, by Quickhull (Barber, Dobkin & Huhdanpaa
//! 1996) with simplicial facets — the exact method behind Q3 (Ferrari–Canny) and the GWS
//! volume.
//!
//! Method: an initial d-simplex of affinely independent points (greedy farthest-point
//! choice), then repeatedly the point farthest outside some facet is added: the facets it
//! sees are removed and the horizon ridges are coned to it. Facet hyperplanes are computed by
//! Gram–Schmidt on the facet's edge vectors and oriented away from the simplex's centroid,
//! which stays strictly inside. A point is "outside" a facet when its signed distance exceeds
//! `tolerance` (default `1e-11 ·` the largest coordinate magnitude); points within the
//! tolerance of the hull are treated as inside, so degenerate (coplanar) input — e.g. the
//! eight cone edges of one contact, which lie in one 2-flat of wrench space — triangulates
//! into coplanar simplices with identical hyperplanes instead of failing. The facet
//! distances are therefore exact up to `tolerance` plus rounding.
//!
//! All storage lives in the [`ConvexHull`] value and is reused across calls: after the first
//! few hulls of a given size no allocation happens.

// Dimension-generic loops index several fixed-size arrays with one k < dim.
#![allow(clippy::needless_range_loop)]

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::error::QualityError;

/// Largest supported dimension.
pub const MAX_DIM: usize = 6;

/// Largest number of input points of one hull (ridge keys pack vertex indices in 16 bits;
/// the largest wrench space built here, the L∞ Minkowski sum, is capped at 20,000).
pub const MAX_HULL_POINTS: usize = 65_535;

const NONE: u32 = u32::MAX;
/// A ridge-table slot whose two facets are already paired.
const PAIRED: u32 = u32::MAX - 1;

/// One simplicial facet: `dim` vertices, the neighbour across each vertex, the outward unit
/// normal and the offset `normal · x = offset` of its hyperplane.
#[derive(Debug, Clone, Default)]
struct Facet {
    verts: [u32; MAX_DIM],
    neigh: [u32; MAX_DIM],
    normal: [f64; MAX_DIM],
    offset: f64,
    alive: bool,
    visible_mark: u32,
    outside: Vec<u32>,
}

/// A facet of a finished hull, as read by [`ConvexHull::facets`].
#[derive(Debug, Clone, Copy)]
pub struct HullFacet<'a> {
    /// Indices of the facet's `dim` vertices into the input points.
    pub vertices: &'a [u32],
    /// Outward unit normal (first `dim` entries are meaningful).
    pub normal: &'a [f64],
    /// Signed distance of the hyperplane from the origin along `normal`
    /// (`normal · x = offset` on the facet; positive when the origin is on the inner side).
    pub offset: f64,
}

/// Reusable Quickhull workspace and result (the hull of the last [`ConvexHull::compute`]).
#[derive(Debug, Clone, Default)]
pub struct ConvexHull {
    dim: usize,
    points: Vec<[f64; MAX_DIM]>,
    facets: Vec<Facet>,
    free: Vec<u32>,
    pending: Vec<u32>,
    visible: Vec<u32>,
    stack: Vec<u32>,
    new_facets: Vec<u32>,
    ridge_keys: Vec<(u64, u32, u8)>,
    ridge_table: Vec<(u64, u32, u8)>,
    orphans: Vec<u32>,
    interior: [f64; MAX_DIM],
    tolerance: f64,
    mark: u32,
    full_dimensional: bool,
    complete: bool,
    owner: Vec<u32>,
    is_vertex: Vec<bool>,
    heap: BinaryHeap<Pending>,
    created: usize,
    /// Which bookkeeping the current search keeps (see [`Bookkeeping`]).
    bookkeeping: Bookkeeping,
    /// Input points not yet hull vertices (nearest-facet search: the only points a support
    /// value has to scan, since every vertex lies on or below each current facet).
    candidates: Vec<u32>,
    /// Per-point residuals of the initial simplex's greedy choice.
    residuals: Vec<[f64; MAX_DIM]>,
}

/// What a best-first search is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SearchGoal {
    /// ε itself ([`ConvexHull::nearest_facet`]).
    Epsilon,
    /// Only whether ε exceeds the tolerance ([`ConvexHull::contains_origin_strictly`]).
    Interior,
}

/// How a search finds the next point to add.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Bookkeeping {
    /// Quickhull's outside sets: every point not yet inside belongs to one facet it lies
    /// above ([`ConvexHull::compute`]).
    #[default]
    OutsideSets,
    /// Only the support point of each facet as it is taken from the queue, over the
    /// remaining candidate points ([`ConvexHull::nearest_facet`]): the farthest point above
    /// a facet *is* its support point, so the outside sets would only repeat that scan.
    SupportPoints,
}

/// A facet waiting in the nearest-facet search, ordered so that the smallest offset pops
/// first from the max-heap.
#[derive(Debug, Clone, Copy)]
struct Pending {
    offset: f64,
    facet: u32,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pending {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .offset
            .total_cmp(&self.offset)
            .then(other.facet.cmp(&self.facet))
    }
}

/// What [`ConvexHull::nearest_facet`] found: the distance from the origin to the boundary
/// of the hull (signed: negative when the origin is outside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestFacet {
    /// Whether the points span ℝ^d.
    pub status: HullStatus,
    /// `min over unit u of h(u)`, `h(u) = max_i u · p_i`: for an origin strictly inside
    /// the hull, the smallest facet offset (the radius of the largest origin-centred ball
    /// inside). When the search stopped early because it found `h(u) ≤ tolerance` (the
    /// origin is not strictly inside), this is that `h(u)`, an upper bound. Exact up to the
    /// hull's tolerance; `0` when degenerate.
    pub distance: f64,
    /// Unit direction `u` attaining `distance` (the nearest facet's outward normal; first
    /// `dim` entries; zero when degenerate).
    pub normal: [f64; MAX_DIM],
    /// Facets created by the search (the full hull would create more).
    pub facets_visited: usize,
}

/// What [`ConvexHull::compute`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HullStatus {
    /// The points span ℝ^d; the hull has facets.
    FullDimensional,
    /// The points lie in a lower-dimensional affine subspace (within the tolerance); the hull
    /// has an empty interior and no facets.
    Degenerate,
}

impl ConvexHull {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// The dimension of the last hull.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Whether the stored hull is the hull of all input points ([`ConvexHull::compute`]);
    /// false after [`ConvexHull::nearest_facet`], which stores the hull of the points it
    /// added (a valid hull of a subset: its facets and volume are those of that subset).
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// Whether the last hull was full-dimensional.
    pub fn is_full_dimensional(&self) -> bool {
        self.full_dimensional
    }

    /// The tolerance used by the last hull (same units as the points).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// A point strictly inside the last full-dimensional hull (the initial simplex's
    /// centroid).
    pub fn interior_point(&self) -> &[f64] {
        &self.interior[..self.dim]
    }

    /// The input point `i` of the last hull.
    pub fn point(&self, i: u32) -> &[f64] {
        &self.points[i as usize][..self.dim]
    }

    /// Number of input points of the last hull.
    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    /// Iterates over the facets of the last hull (empty when degenerate).
    pub fn facets(&self) -> impl Iterator<Item = HullFacet<'_>> {
        let d = self.dim;
        self.facets
            .iter()
            .filter(|f| f.alive)
            .map(move |f| HullFacet {
                vertices: &f.verts[..d],
                normal: &f.normal[..d],
                offset: f.offset,
            })
    }

    /// Number of facets of the last hull.
    pub fn facet_count(&self) -> usize {
        self.facets.iter().filter(|f| f.alive).count()
    }

    /// Validates and copies the input, builds the initial simplex and assigns the outside
    /// sets; `None` when degenerate, else the initial facets.
    fn setup(
        &mut self,
        dim: usize,
        points: &[[f64; MAX_DIM]],
        bookkeeping: Bookkeeping,
    ) -> Result<Option<[u32; MAX_DIM + 1]>, QualityError> {
        if !(2..=MAX_DIM).contains(&dim) {
            return Err(QualityError::InvalidParameter {
                name: "hull dimension",
                value: dim as f64,
                expected: "2 ..= 6",
            });
        }
        if points.is_empty() {
            return Err(QualityError::InvalidInput {
                field: "points".into(),
                reason: "no points".into(),
            });
        }
        if points.len() > MAX_HULL_POINTS {
            return Err(QualityError::InvalidInput {
                field: "points".into(),
                reason: format!(
                    "{} points, more than the hull's limit of {MAX_HULL_POINTS}",
                    points.len()
                ),
            });
        }
        self.dim = dim;
        self.bookkeeping = bookkeeping;
        self.points.clear();
        let mut scale = 0.0f64;
        for p in points {
            for &x in &p[..dim] {
                if !x.is_finite() {
                    return Err(QualityError::InvalidParameter {
                        name: "hull point coordinate",
                        value: x,
                        expected: "finite",
                    });
                }
                scale = scale.max(x.abs());
            }
            let mut q = [0.0; MAX_DIM];
            q[..dim].copy_from_slice(&p[..dim]);
            self.points.push(q);
        }
        self.tolerance = 1e-11 * scale.max(f64::MIN_POSITIVE);
        for f in &mut self.facets {
            f.alive = false;
            f.outside.clear();
        }
        self.free.clear();
        self.free.extend((0..self.facets.len() as u32).rev());
        self.pending.clear();
        self.heap.clear();
        self.full_dimensional = false;
        self.complete = false;
        self.created = 0;
        self.owner.clear();
        self.owner.resize(points.len(), NONE);
        self.is_vertex.clear();
        self.is_vertex.resize(points.len(), false);

        let Some(simplex) = self.initial_simplex() else {
            for f in &mut self.facets {
                f.alive = false;
            }
            return Ok(None);
        };
        self.full_dimensional = true;
        for &v in &simplex[..=dim] {
            self.is_vertex[v as usize] = true;
        }
        let mut c = [0.0; MAX_DIM];
        for &v in &simplex[..=dim] {
            for k in 0..dim {
                c[k] += self.points[v as usize][k];
            }
        }
        for ck in c.iter_mut().take(dim) {
            *ck /= (dim + 1) as f64;
        }
        self.interior = c;

        // Initial facets: facet i omits simplex vertex i.
        let mut ids = [0u32; MAX_DIM + 1];
        for id in ids.iter_mut().take(dim + 1) {
            *id = self.alloc_facet();
        }
        for i in 0..=dim {
            let mut verts = [NONE; MAX_DIM];
            let mut neigh = [NONE; MAX_DIM];
            let mut k = 0;
            for j in 0..=dim {
                if j != i {
                    verts[k] = simplex[j];
                    neigh[k] = ids[j];
                    k += 1;
                }
            }
            let f = ids[i];
            self.set_facet(f, verts, neigh);
        }
        // Assign every other point to the facet it is farthest outside of.
        let mut in_simplex = [NONE; MAX_DIM + 1];
        in_simplex[..=dim].copy_from_slice(&simplex[..=dim]);
        if bookkeeping == Bookkeeping::SupportPoints {
            self.candidates.clear();
            self.candidates
                .extend((0..self.points.len() as u32).filter(|p| !in_simplex[..=dim].contains(p)));
            return Ok(Some(ids));
        }
        for p in 0..self.points.len() as u32 {
            if in_simplex[..=dim].contains(&p) {
                continue;
            }
            let mut best = (self.tolerance, NONE);
            for &f in &ids[..=dim] {
                let d = self.distance(f, p);
                if d > best.0 {
                    best = (d, f);
                }
            }
            if best.1 != NONE {
                self.facets[best.1 as usize].outside.push(p);
                self.owner[p as usize] = best.1;
            }
        }
        for &f in &ids[..=dim] {
            if !self.facets[f as usize].outside.is_empty() {
                self.pending.push(f);
            }
        }

        Ok(Some(ids))
    }

    /// Computes the hull of `points` (each a `[f64; 6]` of which the first `dim` entries are
    /// used). Errors on `dim ∉ 2..=6`, on non-finite coordinates and on fewer than one
    /// point; returns [`HullStatus::Degenerate`] when the points do not span ℝ^dim.
    pub fn compute(
        &mut self,
        dim: usize,
        points: &[[f64; MAX_DIM]],
    ) -> Result<HullStatus, QualityError> {
        if self.setup(dim, points, Bookkeeping::OutsideSets)?.is_none() {
            return Ok(HullStatus::Degenerate);
        }
        while let Some(f) = self.pending.pop() {
            let fac = &self.facets[f as usize];
            if !fac.alive || fac.outside.is_empty() {
                continue;
            }
            // Farthest outside point of this facet.
            let mut best = (f64::NEG_INFINITY, NONE);
            for &p in &fac.outside {
                let d = self.distance(f, p);
                if d > best.0 {
                    best = (d, p);
                }
            }
            self.add_point(f, best.1);
        }
        self.complete = true;
        Ok(HullStatus::FullDimensional)
    }

    /// The distance from the origin to the boundary of the hull of `points`, `min over unit u
    /// of h(u)` with `h(u) = max_i u · p_i`, without building the whole hull: a best-first
    /// Quickhull (the expanding-polytope idea) over the Ferrari–Canny ε of
    /// [`crate::ferrari_canny`]. Facets wait in a queue ordered by offset; the nearest one,
    /// `F`, is taken, its support value `h(n_F)` is computed (over the points not yet
    /// vertices) and lowers the bound `U`, and the point attaining it is added to the hull.
    ///
    /// Why it is exact: every unit `u` gives `ε ≤ h(u)`, so `ε ≤ U`. If the origin is
    /// strictly inside `conv(S)`, `S ⊆ P` the points added so far, the point `x*` where the
    /// largest inscribed ball touches the final boundary lies in the cone from the origin
    /// over some current facet, beyond that facet's hyperplane, so `ε ≥` the smallest
    /// current offset, `offset(F)`. The search stops when `offset(F) ≥ U` (then `ε = U`),
    /// when `F` has no point above it (a facet of the final hull: `ε = offset(F) = h(n_F)`),
    /// or when `U ≤ tolerance` (the origin is not strictly inside: ε is reported as 0 by
    /// the caller). Only facets with `offset ≤ ε` are ever expanded, and support values
    /// are computed only for the facets taken from the queue. Same errors as
    /// [`ConvexHull::compute`]; after the call the stored hull is the hull of the points
    /// added so far ([`ConvexHull::is_complete`] is false).
    pub fn nearest_facet(
        &mut self,
        dim: usize,
        points: &[[f64; MAX_DIM]],
    ) -> Result<NearestFacet, QualityError> {
        self.search(dim, points, SearchGoal::Epsilon)
            .map(|(out, _)| out)
    }

    /// Whether the origin lies strictly inside the hull of `points` — `ε > tolerance`, the
    /// same verdict as [`ConvexHull::nearest_facet`]'s `distance > tolerance` on a
    /// full-dimensional hull — by the same best-first search, stopped as soon as it is
    /// decided: `true` once the nearest facet of the current hull is farther than the
    /// tolerance (the current hull, inside the final one, already holds a ball of that
    /// radius), `false` once a support value or a final facet's offset is within it.
    /// `false` for a degenerate hull. Same errors as [`ConvexHull::compute`].
    pub fn contains_origin_strictly(
        &mut self,
        dim: usize,
        points: &[[f64; MAX_DIM]],
    ) -> Result<bool, QualityError> {
        self.search(dim, points, SearchGoal::Interior)
            .map(|(out, inside)| out.status == HullStatus::FullDimensional && inside)
    }

    /// The best-first search of [`ConvexHull::nearest_facet`]; with
    /// [`SearchGoal::Interior`] it stops at the first proof either way. Returns the result
    /// and, for the interior goal, the verdict.
    fn search(
        &mut self,
        dim: usize,
        points: &[[f64; MAX_DIM]],
        goal: SearchGoal,
    ) -> Result<(NearestFacet, bool), QualityError> {
        let mut out = NearestFacet {
            status: HullStatus::Degenerate,
            distance: 0.0,
            normal: [0.0; MAX_DIM],
            facets_visited: 0,
        };
        let Some(ids) = self.setup(dim, points, Bookkeeping::SupportPoints)? else {
            return Ok((out, false));
        };
        out.status = HullStatus::FullDimensional;
        let mut inside = false;
        let mut upper = f64::INFINITY;
        for &f in &ids[..=dim] {
            self.queue(f, upper);
        }
        while upper > self.tolerance {
            let Some(Pending { offset, facet: f }) = self.heap.pop() else {
                break;
            };
            if offset >= upper {
                break;
            }
            let fac = &self.facets[f as usize];
            // Skip retired facets and stale entries of recycled slots.
            if !fac.alive || fac.offset.to_bits() != offset.to_bits() {
                continue;
            }
            if goal == SearchGoal::Interior && offset > self.tolerance {
                // Every current facet is at least this far: the origin is strictly inside.
                inside = true;
                break;
            }
            let (support, p) = self.support(f);
            if support < upper {
                upper = support;
                out.normal = self.facets[f as usize].normal;
            }
            if p == NONE || support - offset <= self.tolerance || self.is_vertex[p as usize] {
                // The nearest facet of the current hull is a facet of the final hull
                // (within the tolerance): ε = its offset, and `upper` holds it.
                break;
            }
            if let Some(i) = self.candidates.iter().position(|&x| x == p) {
                self.candidates.swap_remove(i);
            }
            self.add_point(f, p);
            for ni in 0..self.new_facets.len() {
                let nf = self.new_facets[ni];
                self.queue(nf, upper);
            }
        }
        out.distance = upper;
        out.facets_visited = self.created;
        // Every other exit leaves ε = `upper` (see `nearest_facet`).
        Ok((out, inside || upper > self.tolerance))
    }

    /// Nearest-facet search: queues facet `f` unless its offset already reaches the bound
    /// `upper` (then it can never be the nearest).
    fn queue(&mut self, f: u32, upper: f64) {
        let offset = self.facets[f as usize].offset;
        if offset < upper {
            self.heap.push(Pending { offset, facet: f });
        }
    }

    /// Nearest-facet search: the support value `h(n_f)` of facet `f`'s normal and the
    /// input point attaining it. It runs over the candidates only: every hull vertex lies on
    /// or below `f` (within the tolerance), so `h(n_f) = max(offset, max over candidates)`;
    /// the point is `NONE` when no candidate is above the hyperplane.
    fn support(&self, f: u32) -> (f64, u32) {
        let fac = &self.facets[f as usize];
        let mut best = (fac.offset, NONE);
        for &i in &self.candidates {
            let s = dot(&fac.normal, &self.points[i as usize]);
            if s > best.0 {
                best = (s, i);
            }
        }
        best
    }

    fn distance(&self, f: u32, p: u32) -> f64 {
        let fac = &self.facets[f as usize];
        dot(&fac.normal, &self.points[p as usize]) - fac.offset
    }

    fn alloc_facet(&mut self) -> u32 {
        self.created += 1;
        if let Some(f) = self.free.pop() {
            let fac = &mut self.facets[f as usize];
            fac.outside.clear();
            fac.alive = true;
            fac.visible_mark = 0;
            f
        } else {
            self.facets.push(Facet {
                alive: true,
                ..Facet::default()
            });
            (self.facets.len() - 1) as u32
        }
    }

    /// Stores vertices and neighbours of `f` and computes its outward hyperplane. Coordinates
    /// past `dim` are zero in every stored point, so the dot products run over all
    /// [`MAX_DIM`] entries (fixed-length, unrolled loops) with the same result.
    fn set_facet(&mut self, f: u32, verts: [u32; MAX_DIM], neigh: [u32; MAX_DIM]) {
        let d = self.dim;
        let v0 = self.points[verts[0] as usize];
        // Orthonormal basis of the facet's edge directions (Gram–Schmidt, twice for accuracy).
        let mut basis = [[0.0; MAX_DIM]; MAX_DIM];
        for j in 1..d {
            let vj = self.points[verts[j] as usize];
            let mut e = sub(&vj, &v0);
            for _ in 0..2 {
                for b in basis.iter().take(j - 1) {
                    let t = dot(&e, b);
                    axpy(&mut e, -t, b);
                }
            }
            let n = dot(&e, &e).sqrt();
            let inv = if n > 0.0 { 1.0 / n } else { 0.0 };
            for k in 0..MAX_DIM {
                basis[j - 1][k] = e[k] * inv;
            }
        }
        // Normal: the component of (v0 − interior) orthogonal to the facet.
        let mut nrm = sub(&v0, &self.interior);
        for _ in 0..2 {
            for b in basis.iter().take(d - 1) {
                let t = dot(&nrm, b);
                axpy(&mut nrm, -t, b);
            }
        }
        let n = dot(&nrm, &nrm).sqrt();
        let inv = if n > 0.0 { 1.0 / n } else { 0.0 };
        for x in nrm.iter_mut() {
            *x *= inv;
        }
        let offset = dot(&nrm, &v0);
        let fac = &mut self.facets[f as usize];
        fac.verts = verts;
        fac.neigh = neigh;
        fac.normal = nrm;
        fac.offset = offset;
    }

    /// Fast path of [`Self::set_facet`] for a facet coned from a horizon ridge: the ridge
    /// `R = verts[..d − 1]` is shared by the visible facet `f` and the horizon facet `g`, so
    /// the new normal lies in `span(n_f, n_g)` (the orthogonal complement of `R`'s
    /// directions); with `e = p − r₀`, `n ∝ (n_f · e) n_g − (n_g · e) n_f` is orthogonal to
    /// `e` too (a rotation of `n_g` about the ridge). Accepted only when every vertex lies
    /// on the new hyperplane within `1e-3 · tolerance` and the normal points away from the
    /// interior point; returns false otherwise (near-coplanar `f`, `g`) and the caller
    /// falls back to Gram–Schmidt.
    fn set_facet_by_rotation(
        &mut self,
        nf: u32,
        verts: [u32; MAX_DIM],
        neigh: [u32; MAX_DIM],
        f: u32,
        g: u32,
    ) -> bool {
        let d = self.dim;
        if d < 3 {
            return false;
        }
        let r0 = self.points[verts[0] as usize];
        let p = self.points[verts[d - 1] as usize];
        let e = sub(&p, &r0);
        let (nfv, ngv) = (
            &self.facets[f as usize].normal,
            &self.facets[g as usize].normal,
        );
        let a = dot(nfv, &e);
        let b = dot(ngv, &e);
        let mut n: [f64; MAX_DIM] = std::array::from_fn(|k| a * ngv[k] - b * nfv[k]);
        let len = dot(&n, &n).sqrt();
        if len.is_nan() || len <= 1e-6 * (a.abs() + b.abs()) {
            return false;
        }
        let inv = 1.0 / len;
        for x in n.iter_mut() {
            *x *= inv;
        }
        let offset = dot(&n, &r0);
        let check = 1e-3 * self.tolerance;
        for &v in &verts[1..d] {
            if (dot(&n, &self.points[v as usize]) - offset).abs() > check {
                return false;
            }
        }
        if dot(&n, &self.interior) >= offset {
            return false;
        }
        let fac = &mut self.facets[nf as usize];
        fac.verts = verts;
        fac.neigh = neigh;
        fac.normal = n;
        fac.offset = offset;
        true
    }

    /// Greedy affinely independent `dim + 1` points, or `None` when degenerate: the point
    /// with the smallest first coordinate, then each time the point farthest from the affine
    /// hull of those chosen (modified Gram–Schmidt on every point's residual, one projection
    /// per chosen direction).
    fn initial_simplex(&mut self) -> Option<[u32; MAX_DIM + 1]> {
        let d = self.dim;
        let n = self.points.len();
        if n < d + 1 {
            return None;
        }
        let mut simplex = [NONE; MAX_DIM + 1];
        let mut i0 = 0;
        for i in 1..n {
            if dot(&self.points[i], &self.points[i]) > dot(&self.points[i0], &self.points[i0]) {
                i0 = i;
            }
        }
        simplex[0] = i0 as u32;
        let p0 = self.points[i0];
        self.residuals.clear();
        self.residuals
            .extend(self.points.iter().map(|p| sub(p, &p0)));
        for j in 1..=d {
            let mut best = (0.0, NONE);
            for (i, e) in self.residuals.iter().enumerate() {
                let dist2 = dot(e, e);
                if dist2 > best.0 {
                    best = (dist2, i as u32);
                }
            }
            let dist = best.0.sqrt();
            if best.1 == NONE || dist <= 1e3 * self.tolerance {
                return None;
            }
            simplex[j] = best.1;
            if j == d {
                break;
            }
            let b: [f64; MAX_DIM] =
                std::array::from_fn(|k| self.residuals[best.1 as usize][k] / dist);
            for e in &mut self.residuals {
                let t = dot(e, &b);
                axpy(e, -t, &b);
            }
        }
        Some(simplex)
    }

    /// Adds point `p`, which is outside facet `start`.
    fn add_point(&mut self, start: u32, p: u32) {
        let d = self.dim;
        self.mark = self.mark.wrapping_add(1);
        if self.mark == 0 {
            for f in &mut self.facets {
                f.visible_mark = 0;
            }
            self.mark = 1;
        }
        let mark = self.mark;
        self.is_vertex[p as usize] = true;
        self.owner[p as usize] = NONE;
        // Visible set by depth-first search over neighbours.
        self.visible.clear();
        self.stack.clear();
        self.stack.push(start);
        self.facets[start as usize].visible_mark = mark;
        while let Some(f) = self.stack.pop() {
            self.visible.push(f);
            for k in 0..d {
                let g = self.facets[f as usize].neigh[k];
                if self.facets[g as usize].visible_mark != mark
                    && self.distance(g, p) > self.tolerance
                {
                    self.facets[g as usize].visible_mark = mark;
                    self.stack.push(g);
                }
            }
        }
        // Horizon ridges → new facets coned to p.
        self.new_facets.clear();
        self.ridge_keys.clear();
        for vi in 0..self.visible.len() {
            let f = self.visible[vi];
            for k in 0..d {
                let g = self.facets[f as usize].neigh[k];
                if self.facets[g as usize].visible_mark == mark {
                    continue;
                }
                // The horizon ridge's vertices, sorted (so each sub-ridge key below is
                // sorted too), then the apex p.
                let fv = self.facets[f as usize].verts;
                let mut verts = [NONE; MAX_DIM];
                let mut m = 0;
                for (j, &v) in fv.iter().enumerate().take(d) {
                    if j != k {
                        let mut i = m;
                        while i > 0 && verts[i - 1] > v {
                            verts[i] = verts[i - 1];
                            i -= 1;
                        }
                        verts[i] = v;
                        m += 1;
                    }
                }
                verts[d - 1] = p;
                let mut neigh = [NONE; MAX_DIM];
                neigh[d - 1] = g;
                let nf = self.alloc_facet();
                if !self.set_facet_by_rotation(nf, verts, neigh, f, g) {
                    self.set_facet(nf, verts, neigh);
                }
                // Re-link g's neighbour slot that pointed at f.
                let gfac = &mut self.facets[g as usize];
                for s in 0..d {
                    if gfac.neigh[s] == f {
                        gfac.neigh[s] = nf;
                        break;
                    }
                }
                self.new_facets.push(nf);
                // Ridges of nf containing p: omit verts[j], j < d − 1. Key: their other
                // d − 2 (≤ 4) vertices, sorted, packed 16 bits each (vertex indices are
                // below `MAX_HULL_POINTS`), from prefix and suffix packings of the ridge.
                let mut suffix = [0u64; MAX_DIM];
                for j in (1..d - 1).rev() {
                    suffix[j] = (u64::from(verts[j]) << (16 * (d - 2 - j))) | suffix[j + 1];
                }
                let mut prefix = 0u64;
                for j in 0..d - 1 {
                    let key = prefix.wrapping_shl(16 * (d - 2 - j) as u32) | suffix[j + 1];
                    self.ridge_keys.push((key, nf, j as u8));
                    prefix = (prefix << 16) | u64::from(verts[j]);
                }
            }
        }
        // Pair the new facets across their shared ridges (open-addressing hash table).
        let bits = (2 * self.ridge_keys.len().max(1))
            .next_power_of_two()
            .trailing_zeros();
        let mask = (1usize << bits) - 1;
        self.ridge_table.clear();
        self.ridge_table.resize(mask + 1, (0, NONE, 0));
        for i in 0..self.ridge_keys.len() {
            let (key, fa, sa) = self.ridge_keys[i];
            let h = key.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let mut slot = (h >> (64 - bits.max(1))) as usize & mask;
            loop {
                let (k, fb, sb) = self.ridge_table[slot];
                if fb == NONE {
                    self.ridge_table[slot] = (key, fa, sa);
                    break;
                }
                if fb != PAIRED && k == key {
                    self.facets[fa as usize].neigh[sa as usize] = fb;
                    self.facets[fb as usize].neigh[sb as usize] = fa;
                    self.ridge_table[slot].1 = PAIRED;
                    break;
                }
                slot = (slot + 1) & mask;
            }
        }
        if self.bookkeeping == Bookkeeping::SupportPoints {
            for vi in 0..self.visible.len() {
                let f = self.visible[vi];
                self.facets[f as usize].alive = false;
                self.free.push(f);
            }
            return;
        }
        // Redistribute the visible facets' outside points and retire them.
        self.orphans.clear();
        for vi in 0..self.visible.len() {
            let f = self.visible[vi] as usize;
            let mut out = std::mem::take(&mut self.facets[f].outside);
            self.orphans.extend(out.iter().copied().filter(|&q| q != p));
            out.clear();
            self.facets[f].outside = out;
            self.facets[f].alive = false;
            self.free.push(f as u32);
        }
        for oi in 0..self.orphans.len() {
            let q = self.orphans[oi];
            let mut best = (self.tolerance, NONE);
            for &nf in &self.new_facets {
                let dq = self.distance(nf, q);
                if dq > best.0 {
                    best = (dq, nf);
                }
            }
            self.owner[q as usize] = best.1;
            if best.1 != NONE {
                self.facets[best.1 as usize].outside.push(q);
            }
        }
        for ni in 0..self.new_facets.len() {
            let nf = self.new_facets[ni];
            if !self.facets[nf as usize].outside.is_empty() {
                self.pending.push(nf);
            }
        }
    }

    /// The hull's volume (d-dimensional Lebesgue measure), summed over the simplices formed
    /// by each facet and the interior point; 0 when degenerate.
    pub fn volume(&self) -> f64 {
        if !self.full_dimensional {
            return 0.0;
        }
        let d = self.dim;
        let fact: f64 = (1..=d).map(|k| k as f64).product();
        let mut total = 0.0;
        for f in self.facets() {
            let mut m = [[0.0; MAX_DIM]; MAX_DIM];
            for (r, &v) in f.vertices.iter().enumerate() {
                let p = &self.points[v as usize];
                for k in 0..d {
                    m[r][k] = p[k] - self.interior[k];
                }
            }
            total += determinant(&mut m, d).abs();
        }
        total / fact
    }
}

/// `a · b` over all [`MAX_DIM`] entries, summed in two interleaved lanes (even and odd
/// entries) so that the compiler can use two-wide vector instructions.
#[inline(always)]
fn dot(a: &[f64; MAX_DIM], b: &[f64; MAX_DIM]) -> f64 {
    let even = a[0] * b[0] + a[2] * b[2] + a[4] * b[4];
    let odd = a[1] * b[1] + a[3] * b[3] + a[5] * b[5];
    even + odd
}

/// `a − b`.
#[inline(always)]
fn sub(a: &[f64; MAX_DIM], b: &[f64; MAX_DIM]) -> [f64; MAX_DIM] {
    std::array::from_fn(|k| a[k] - b[k])
}

/// `y += t x`.
#[inline(always)]
fn axpy(y: &mut [f64; MAX_DIM], t: f64, x: &[f64; MAX_DIM]) {
    for k in 0..MAX_DIM {
        y[k] += t * x[k];
    }
}

/// Determinant of the leading `d × d` block by Gaussian elimination with partial pivoting
/// (destroys `m`).
fn determinant(m: &mut [[f64; MAX_DIM]; MAX_DIM], d: usize) -> f64 {
    let mut det = 1.0;
    for c in 0..d {
        let mut piv = c;
        for r in c + 1..d {
            if m[r][c].abs() > m[piv][c].abs() {
                piv = r;
            }
        }
        if m[piv][c] == 0.0 {
            return 0.0;
        }
        if piv != c {
            m.swap(piv, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..d {
            let factor = m[r][c] / m[c][c];
            for k in c..d {
                m[r][k] -= factor * m[c][k];
            }
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: &[f64]) -> [f64; MAX_DIM] {
        let mut p = [0.0; MAX_DIM];
        p[..x.len()].copy_from_slice(x);
        p
    }

    #[test]
    fn cube_hull_has_twelve_triangles_and_unit_volume() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(pt(&[
                (i & 1) as f64,
                ((i >> 1) & 1) as f64,
                ((i >> 2) & 1) as f64,
            ]));
        }
        pts.push(pt(&[0.5, 0.5, 0.5]));
        pts.push(pt(&[0.5, 0.5, 1.0])); // on a face
        let mut h = ConvexHull::new();
        assert_eq!(h.compute(3, &pts).unwrap(), HullStatus::FullDimensional);
        assert!((h.volume() - 1.0).abs() < 1e-12);
        for f in h.facets() {
            // Every facet is one of the six faces: offset 0 or 1 along an axis.
            let max = f.normal.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
            assert!((max - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn cross_polytope_6d() {
        let mut pts = Vec::new();
        for k in 0..6 {
            let mut p = [0.0; MAX_DIM];
            p[k] = 1.0;
            pts.push(p);
            p[k] = -1.0;
            pts.push(p);
        }
        let mut h = ConvexHull::new();
        h.compute(6, &pts).unwrap();
        assert_eq!(h.facet_count(), 64);
        for f in h.facets() {
            assert!((f.offset - 1.0 / 6f64.sqrt()).abs() < 1e-12);
        }
        // Volume of the 6-D cross-polytope: 2^6 / 6!.
        assert!((h.volume() - 64.0 / 720.0).abs() < 1e-12);
    }

    #[test]
    fn flat_input_is_degenerate() {
        let pts = [
            pt(&[0.0, 0.0, 0.0]),
            pt(&[1.0, 0.0, 0.0]),
            pt(&[0.0, 1.0, 0.0]),
            pt(&[1.0, 1.0, 0.0]),
        ];
        let mut h = ConvexHull::new();
        assert_eq!(h.compute(3, &pts).unwrap(), HullStatus::Degenerate);
        assert_eq!(h.facet_count(), 0);
        assert_eq!(h.volume(), 0.0);
    }
}
