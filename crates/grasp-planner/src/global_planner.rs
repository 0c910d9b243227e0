//! The global, serial planner (thesis Sec. 3.6): after the full reconstruction, the best
//! grasp for each index over a documented candidate set, under the same constraints as the
//! local planner (reachable by the hand from an ideal-arm palm placement, collision-free;
//! for k_cm = 1 the centre of grip near the centre of mass).
//!
//! **Candidate set.** Planar grasps, as in the thesis: grasp planes with normals on a
//! Fibonacci lattice of [`GlobalPlannerParams::plane_directions`] directions on the
//! hemisphere turned toward the approach side, and, per direction, either the plane
//! through the centre of mass c_m ([`PlaneFamily::ThroughCenterOfMass`], k_cm = 1) or
//! planes at evenly spaced offsets along the normal ([`PlaneFamily::Offsets`], k_cm = 0).
//! Each plane cuts the surface in a contour: the reticulum points within half a mean
//! reticulum spacing of the plane, binned by polar angle about c_m's projection into
//! [`GlobalPlannerParams::contour_samples`] sectors (the point nearest the plane represents
//! its sector). Every n_f-subset of the sectors, in angular order, is a candidate — so the
//! set is exhaustive over n_f-tuples of a subsampled surface, `directions × planes ×
//! C(samples, n_f)` before de-duplication.
//!
//! **Search.** Every index is evaluated on every candidate in parallel (rayon); then, per
//! index, candidates are visited in decreasing order of value and the first that passes the
//! hand check (palm placement reaches every floating point, no finger in collision) is the
//! global optimum for that index — the thesis' search ([`CandidateCheck::Hand`], the
//! default). [`CandidateCheck::Acceptance`] also asks 3-D force closure as hard fingers (the
//! planar indices judge the grasp in its plane, where friction cones tilted out of it still
//! count) and, with a ground plane, idle fingers that can be held above it: the best grasp
//! an acceptance test of those can accept. A progress callback reports the evaluation.

use std::collections::HashSet;

use rayon::prelude::*;

use grasp_core::{
    Contact, ContactModel, GraspQualityIndex, GraspQuery, Isometry3, Point3, SurfaceGrid, Unit,
    Vector3,
};
use hand_model::Hand;

use crate::error::PlannerError;
use crate::hand_reach::{HandReach, HandReachParams};
use crate::local_planner::plane_basis;
use crate::palm_placement::{PalmPlacementParams, place_palm};

/// Which grasp planes the global search cuts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlaneFamily {
    /// Planes through the centre of mass (k_cm = 1); a candidate's centre of grip (the mean
    /// of its contacts) must lie within `grip_tolerance` (m) of c_m.
    ThroughCenterOfMass {
        /// Largest centre-of-grip to c_m distance (m).
        grip_tolerance: f64,
    },
    /// `count` planes per direction, at offsets from c_m evenly spaced over ±`span` × the
    /// surface's half-extent along the normal (k_cm = 0).
    Offsets {
        /// Planes per direction (≥ 1).
        count: usize,
        /// Fraction of the half-extent covered (0..1).
        span: f64,
    },
}

/// What a candidate must pass, besides its index value, to be the optimum.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum CandidateCheck {
    /// The hand check: the palm placement reaches every floating point, no finger collides
    /// (the thesis' global search).
    Hand,
    /// The checks of an acceptance test that need no trajectory: the hand check; 3-D force
    /// closure of the contacts as hard fingers with Coulomb friction `friction`, torques
    /// about the surface's centroid ([`grasp_quality::hard_finger_force_closure`], checked
    /// first: it is the cheaper); and, when `reach.ground_height` is set, the fingers the
    /// grasp does not use held above that plane ([`hold_idle_fingers`](crate::hold_idle_fingers)
    /// with default parameters, lowest point at most 1 mm below it).
    Acceptance {
        /// Friction coefficient μ (> 0).
        friction: f64,
    },
}

/// Parameters of [`global_search`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlobalPlannerParams {
    /// Plane normal directions on the hemisphere (default 24).
    pub plane_directions: usize,
    /// Planes per direction (default: through c_m, grip tolerance 0.01 m).
    pub planes: PlaneFamily,
    /// Angular sectors per contour (default 12).
    pub contour_samples: usize,
    /// Reachability and barriers (δ_f lives here).
    pub reach: HandReachParams,
    /// Palm placement.
    pub palm: PalmPlacementParams,
    /// The side the palm comes from (world, default +z).
    pub approach: Unit<Vector3>,
    /// Contact model of the contacts handed to the indices (default hard finger, μ = 0.5).
    pub contact_model: ContactModel,
    /// What the optimum must pass besides its value (default [`CandidateCheck::Hand`]).
    pub check: CandidateCheck,
}

impl Default for GlobalPlannerParams {
    fn default() -> Self {
        Self {
            plane_directions: 24,
            planes: PlaneFamily::ThroughCenterOfMass {
                grip_tolerance: 0.01,
            },
            contour_samples: 12,
            reach: HandReachParams::default(),
            palm: PalmPlacementParams::default(),
            approach: Vector3::z_axis(),
            contact_model: ContactModel::HardFinger { friction: 0.5 },
            check: CandidateCheck::Hand,
        }
    }
}

/// The best grasp found for one index.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalGrasp {
    /// The index's name.
    pub index: String,
    /// Its value at the optimum.
    pub value: f64,
    /// Reticulum indices of the contacts, in finger (polygon) order.
    pub targets: Vec<usize>,
    /// Contact points and outward normals (world).
    pub contacts: Vec<(Point3, Unit<Vector3>)>,
    /// `T_world_palm`.
    pub palm_pose: Isometry3,
    /// Full hand configuration reaching the floating points.
    pub q: Vec<f64>,
    /// Candidates checked with the hand before this one passed.
    pub hand_checks: usize,
}

/// What the search did.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalSearchInfo {
    /// Distinct candidates.
    pub candidates: usize,
    /// Index evaluations that returned an error (undefined index; skipped).
    pub undefined: usize,
    /// The best grasp per index, in the order of the indices given.
    pub best: Vec<GlobalGrasp>,
    /// With two or more indices: the reachable candidate that maximises the smallest
    /// ratio `value_k / best_k` over the indices — how close any *single* grasp of the
    /// candidate set comes to every optimum at once (a bound for a planner that returns one
    /// grasp judged by all the indices). Its `index` is `"balanced"` and its `value` that
    /// smallest ratio. `None` with one index or when an optimum is ≤ 0.
    pub balanced: Option<GlobalGrasp>,
}

/// `n` unit directions on the hemisphere `d · approach ≥ 0` (Fibonacci lattice).
pub fn hemisphere_directions(n: usize, approach: &Unit<Vector3>) -> Vec<Unit<Vector3>> {
    let (u, v) = plane_basis(approach);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / n as f64; // (0, 1]
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Unit::new_normalize(
                u * (r * phi.cos()) + v * (r * phi.sin()) + approach.into_inner() * z,
            )
        })
        .collect()
}

fn mean_spacing(grid: &SurfaceGrid) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for (i, list) in grid.neighbours.iter().enumerate() {
        for &j in list {
            sum += (grid.points[i] - grid.points[j]).norm();
            count += 1;
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

fn combinations(k: usize, n: usize, out: &mut Vec<Vec<usize>>) {
    fn rec(start: usize, k: usize, n: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in start..n {
            if n - i < k - cur.len() {
                break;
            }
            cur.push(i);
            rec(i + 1, k, n, cur, out);
            cur.pop();
        }
    }
    rec(0, k, n, &mut Vec::with_capacity(k), out);
}

/// The candidate set of the module doc: n_f-tuples of reticulum indices, each in angular
/// (polygon) order about its plane's normal, de-duplicated, in a deterministic order.
pub fn planar_candidates(
    grid: &SurfaceGrid,
    n_fingers: usize,
    params: &GlobalPlannerParams,
) -> Result<Vec<Vec<usize>>, PlannerError> {
    if params.contour_samples < n_fingers || params.plane_directions == 0 {
        return Err(PlannerError::InvalidParameter {
            name: "contour_samples",
            value: params.contour_samples as f64,
            expected: ">= the number of fingers, with plane_directions >= 1",
        });
    }
    let com = grid.centroid().ok_or(PlannerError::Surface {
        reason: "empty surface".into(),
    })?;
    let slab = 0.5 * mean_spacing(grid);
    if slab <= 0.0 {
        return Err(PlannerError::Surface {
            reason: "the surface has no neighbour links".into(),
        });
    }
    let mut combos = Vec::new();
    combinations(n_fingers, params.contour_samples, &mut combos);
    let mut seen: HashSet<Vec<usize>> = HashSet::new();
    let mut out = Vec::new();
    for dir in hemisphere_directions(params.plane_directions, &params.approach) {
        let heights: Vec<f64> = grid.points.iter().map(|p| (p - com).dot(&dir)).collect();
        let offsets: Vec<f64> = match params.planes {
            PlaneFamily::ThroughCenterOfMass { .. } => vec![0.0],
            PlaneFamily::Offsets { count, span } => {
                let hi = heights.iter().copied().fold(f64::MIN, f64::max);
                let lo = heights.iter().copied().fold(f64::MAX, f64::min);
                let half = 0.5 * (hi - lo);
                let mid = 0.5 * (hi + lo);
                (0..count.max(1))
                    .map(|i| {
                        if count <= 1 {
                            mid
                        } else {
                            mid + span * half * (2.0 * i as f64 / (count - 1) as f64 - 1.0)
                        }
                    })
                    .collect()
            }
        };
        let (u, v) = plane_basis(&dir);
        for off in offsets {
            let centre = com + dir.into_inner() * off;
            let mut sectors: Vec<Option<(f64, usize)>> = vec![None; params.contour_samples];
            for (i, h) in heights.iter().enumerate() {
                let dist = (h - off).abs();
                if dist > slab {
                    continue;
                }
                let d = grid.points[i] - centre;
                let a = d.dot(&v).atan2(d.dot(&u)).rem_euclid(std::f64::consts::TAU);
                let s = ((a / std::f64::consts::TAU) * params.contour_samples as f64) as usize;
                let s = s.min(params.contour_samples - 1);
                if sectors[s].is_none_or(|(bd, _)| dist < bd) {
                    sectors[s] = Some((dist, i));
                }
            }
            for combo in &combos {
                let tuple: Option<Vec<usize>> =
                    combo.iter().map(|&s| sectors[s].map(|(_, i)| i)).collect();
                let Some(tuple) = tuple else { continue };
                let mut key = tuple.clone();
                key.sort_unstable();
                if seen.insert(key) {
                    out.push(tuple);
                }
            }
        }
    }
    Ok(out)
}

/// The global search of the module doc, for every index in `indices` (larger is better).
/// `fingers` are hand finger indices (sorted into [`polygon_order`](crate::polygon_order)); `progress(done, total)` is called as
/// candidates are evaluated (from worker threads).
pub fn global_search(
    hand: &Hand,
    fingers: &[usize],
    grid: &SurfaceGrid,
    indices: &[&dyn GraspQualityIndex],
    params: &GlobalPlannerParams,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<GlobalSearchInfo, PlannerError> {
    params.reach.validate()?;
    if fingers.len() < 2 || fingers.len() > hand.fingers().len() {
        return Err(PlannerError::FingerCount {
            requested: fingers.len(),
            available: hand.fingers().len(),
        });
    }
    let fingers = &crate::palm_placement::polygon_order(hand, fingers)?[..];
    let n = fingers.len();
    let com = grid.centroid().ok_or(PlannerError::Surface {
        reason: "empty surface".into(),
    })?;
    let mut candidates = planar_candidates(grid, n, params)?;
    if let PlaneFamily::ThroughCenterOfMass { grip_tolerance } = params.planes {
        candidates.retain(|t| {
            let c = t
                .iter()
                .fold(Vector3::zeros(), |a, &i| a + grid.points[i].coords)
                / n as f64;
            (Point3::from(c) - com).norm() <= grip_tolerance
        });
    }
    let total = candidates.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let model = params.contact_model;
    let values: Vec<Vec<Option<f64>>> = candidates
        .par_iter()
        .map(|t| {
            let contacts: Vec<Contact> = t
                .iter()
                .map(|&i| Contact {
                    position: grid.points[i],
                    normal: grid.normals[i],
                    model,
                })
                .collect();
            let q = GraspQuery {
                contacts: &contacts,
                center_of_mass: com,
            };
            let row = indices
                .iter()
                .map(|ix| ix.evaluate(&q).ok().filter(|v| v.is_finite()))
                .collect();
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if d % 1024 == 0 || d == total {
                progress(d, total);
            }
            row
        })
        .collect();
    let undefined = values.iter().flatten().filter(|v| v.is_none()).count();
    let q0 = hand.grasp_start_configuration(fingers);
    let check = FirstReachable {
        hand,
        fingers,
        grid,
        candidates: &candidates,
        q0: &q0,
        params,
        com,
    };
    let mut best = Vec::with_capacity(indices.len());
    for (k, index) in indices.iter().enumerate() {
        let mut order: Vec<(f64, usize)> = (0..total)
            .filter_map(|c| values[c][k].map(|v| (v, c)))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        best.push(
            check
                .find(index.name(), &order)?
                .ok_or_else(|| PlannerError::NoCandidate {
                    index: index.name().to_string(),
                    reason: format!(
                        "none of {} candidates is reachable by the hand",
                        order.len()
                    ),
                })?,
        );
    }
    let optima: Vec<f64> = best.iter().map(|b| b.value).collect();
    let balanced = if optima.len() >= 2 && optima.iter().all(|&v| v > 0.0) {
        let ratio = |c: usize| {
            values[c]
                .iter()
                .zip(&optima)
                .map(|(v, o)| v.map(|v| v / o))
                .try_fold(f64::INFINITY, |m, r| r.map(|r| m.min(r)))
        };
        let mut order: Vec<(f64, usize)> = (0..total)
            .filter_map(|c| ratio(c).map(|r| (r, c)))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        check.find("balanced", &order)?
    } else {
        None
    };
    Ok(GlobalSearchInfo {
        candidates: total,
        undefined,
        best,
        balanced,
    })
}

/// The hand check over candidates in a given order.
struct FirstReachable<'a> {
    hand: &'a Hand,
    fingers: &'a [usize],
    grid: &'a SurfaceGrid,
    candidates: &'a [Vec<usize>],
    q0: &'a [f64],
    params: &'a GlobalPlannerParams,
    com: Point3,
}

impl FirstReachable<'_> {
    /// The first of `order` ((value, candidate), best first) that passes the hand check, as
    /// the grasp named `name` with that value.
    fn find(
        &self,
        name: &str,
        order: &[(f64, usize)],
    ) -> Result<Option<GlobalGrasp>, PlannerError> {
        let mut ws = grasp_quality::QualityWorkspace::new();
        for (checks, &(value, c)) in order.iter().enumerate() {
            if let CandidateCheck::Acceptance { friction } = self.params.check {
                let contacts: Vec<_> = self.candidates[c]
                    .iter()
                    .map(|&i| (self.grid.points[i], self.grid.normals[i]))
                    .collect();
                if !grasp_quality::hard_finger_force_closure(
                    &contacts, self.com, friction, &mut ws,
                )? {
                    continue;
                }
            }
            if let Some((targets, palm_pose, q)) = hand_check(
                self.hand,
                self.fingers,
                self.grid,
                &self.candidates[c],
                self.q0,
                self.params,
            )? {
                if !self.idle_fingers_clear(&palm_pose, &q)? {
                    continue;
                }
                return Ok(Some(GlobalGrasp {
                    index: name.to_string(),
                    value,
                    contacts: targets
                        .iter()
                        .map(|&i| (self.grid.points[i], self.grid.normals[i]))
                        .collect(),
                    targets,
                    palm_pose,
                    q,
                    hand_checks: checks + 1,
                }));
            }
        }
        Ok(None)
    }
}

impl FirstReachable<'_> {
    /// Whether the idle fingers can be held above the ground at `q` with the palm at
    /// `palm_pose` (always true without [`CandidateCheck::Acceptance`] or a ground plane).
    fn idle_fingers_clear(&self, palm_pose: &Isometry3, q: &[f64]) -> Result<bool, PlannerError> {
        let ground = self.params.reach.ground_height;
        let (CandidateCheck::Acceptance { .. }, Some(g)) = (self.params.check, ground) else {
            return Ok(true);
        };
        let idle = crate::IdleFingerParams {
            ground_height: Some(g),
            ..crate::IdleFingerParams::default()
        };
        let held =
            crate::hold_idle_fingers(self.hand, self.fingers, palm_pose, q, self.grid, &idle)?;
        Ok(held.lowest_clearance >= -1e-3)
    }
}

/// Places the palm for `tuple` (trying every cyclic assignment to the fingers) and checks
/// every finger reaches its floating point without collision. Returns the assignment.
#[allow(clippy::type_complexity)]
fn hand_check(
    hand: &Hand,
    fingers: &[usize],
    grid: &SurfaceGrid,
    tuple: &[usize],
    q0: &[f64],
    params: &GlobalPlannerParams,
) -> Result<Option<(Vec<usize>, Isometry3, Vec<f64>)>, PlannerError> {
    let n = fingers.len();
    for shift in 0..n {
        let assigned: Vec<usize> = (0..n).map(|k| tuple[(k + shift) % n]).collect();
        // The palm is placed as in the local planner (the middle of each final approach);
        // HandReach then checks the floating and the touching points.
        let points =
            crate::local_planner::placement_points(hand, fingers, &params.reach, &assigned, grid);
        let fit = place_palm(hand, fingers, &points, &params.approach, q0, &params.palm)?;
        if !fit.reachable {
            continue;
        }
        let mut reach = HandReach::new(hand, fingers, fit.palm_pose, fit.q.clone(), params.reach)?;
        let mut ok = true;
        for (k, &i) in assigned.iter().enumerate() {
            let c = reach.evaluate(k, &grid.points[i], &grid.normals[i])?;
            if !c.reachable || !c.collision.is_finite() {
                ok = false;
                break;
            }
        }
        if ok {
            return Ok(Some((assigned, fit.palm_pose, fit.q)));
        }
    }
    Ok(None)
}
