//! The global search of the thesis' Table 3.1 as Sec. 3.6 describes it: "the
//! investigation of all the possible combinations of points", excluding the grasps the hand
//! cannot make and, for k_cm = 1, those whose centre of grip is far from the centre of mass.
//! Here the hand's palm stays where the local planner left it, so the local planner's own
//! grasp is one of the candidates and every local/global ratio must be ≤ 1.
//!
//! **Candidate set.** The palm is fixed at `T_world_palm`. Finger k's candidate points are
//! every reticulum point it reaches **by itself** from that palm
//! ([`HandReach::reaches_alone`]: both ends of the final approach, floating at δ_f and
//! touching, within the IK tolerance; no link on the palm or below the ground plane; the tip
//! clear of both). A candidate grasp gives each finger one of its points, all distinct;
//! with a grip tolerance (k_cm = 1) its centre of grip — the mean of its points — lies
//! within that distance of c_m, the surface's centroid. The set is every such tuple: nothing
//! is subsampled.
//!
//! **Enumeration.** Depth first over the fingers. A partial tuple is cut when no completion
//! can satisfy the grip tolerance: the remaining fingers' points sum to a point of the
//! Minkowski sum of their candidates' bounding boxes; when that box is farther than n_f · tol
//! from n_f · c_m − (the partial sum), no completion has ‖mean − c_m‖ ≤ tol. The cut removes
//! only tuples outside the set (a test compares it with brute force).
//!
//! **Search.** Every index on every tuple (rayon); per index, tuples in decreasing value
//! (ties: enumeration order), and the first whose fingers, placed together, touch neither
//! each other nor the idle fingers ([`HandReach::evaluate`] with every other finger at its
//! point of the tuple) is the optimum.

use rayon::prelude::*;

use grasp_core::{
    Contact, ContactModel, GraspQualityIndex, GraspQuery, Isometry3, Point3, SurfaceGrid, Unit,
    Vector3,
};
use hand_model::Hand;

use crate::error::PlannerError;
use crate::hand_reach::{HandReach, HandReachParams};

/// Parameters of [`fixed_palm_search`]; `Default` gives the Table 3.1 values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPalmSearchParams {
    /// Reachability from the palm (δ_f, IK tolerance, ground plane).
    pub reach: HandReachParams,
    /// For k_cm = 1: the largest centre-of-grip to c_m distance (m); `None`: no constraint
    /// (k_cm = 0). Default `Some(0.01)`.
    pub grip_tolerance: Option<f64>,
    /// Contact model of the contacts handed to the indices (default hard finger, μ = 0.5).
    pub contact_model: ContactModel,
    /// The most tuples the search accepts to evaluate (default 20 000 000): beyond it the
    /// search returns [`PlannerError::SearchTooLarge`] instead of running for hours.
    pub max_tuples: usize,
}

impl Default for FixedPalmSearchParams {
    fn default() -> Self {
        Self {
            reach: HandReachParams::default(),
            grip_tolerance: Some(0.01),
            contact_model: ContactModel::HardFinger { friction: 0.5 },
            max_tuples: 20_000_000,
        }
    }
}

/// The best grasp of the set for one index.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPalmOptimum {
    /// The index's name.
    pub index: String,
    /// Its value at the optimum.
    pub value: f64,
    /// Reticulum indices of the contacts, one per finger in the order given.
    pub targets: Vec<usize>,
    /// Contact points and outward normals (world frame).
    pub contacts: Vec<(Point3, Unit<Vector3>)>,
    /// Full hand configuration reaching the floating points.
    pub q: Vec<f64>,
    /// Tuples checked for finger–finger contacts before this one passed.
    pub hand_checks: usize,
}

/// What [`fixed_palm_search`] found and did.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPalmSearch {
    /// Per finger (in the order given), the reticulum points it reaches by itself.
    pub candidate_points: Vec<Vec<usize>>,
    /// Tuples in the set before the finger–finger check (the size of the exhaustive search).
    pub tuples: usize,
    /// Index evaluations that returned an error or a non-finite value (skipped).
    pub undefined: usize,
    /// The optimum per index, in the order of the indices given (`None` when no tuple of
    /// the set passes the finger–finger check).
    pub best: Vec<Option<FixedPalmOptimum>>,
}

/// The search of the module doc: hand fingers `fingers` (their order is the tuples'
/// order), palm at `palm_pose` (`T_world_palm`), joints `q` to start each finger's IK from,
/// over the reticulum `grid`, for every index of `indices` (larger is better).
///
/// # Errors
/// [`PlannerError::FingerCount`] for fewer than 2 or more fingers than the hand has;
/// [`PlannerError::InvalidParameter`] for a non-finite or negative grip tolerance;
/// [`PlannerError::Surface`] for an empty grid; [`PlannerError::SearchTooLarge`] when the
/// set exceeds `params.max_tuples`; the hand's errors.
pub fn fixed_palm_search(
    hand: &Hand,
    fingers: &[usize],
    palm_pose: Isometry3,
    q: &[f64],
    grid: &SurfaceGrid,
    indices: &[&dyn GraspQualityIndex],
    params: &FixedPalmSearchParams,
) -> Result<FixedPalmSearch, PlannerError> {
    let n = fingers.len();
    if n < 2 || n > hand.fingers().len() {
        return Err(PlannerError::FingerCount {
            requested: n,
            available: hand.fingers().len(),
        });
    }
    if let Some(tol) = params.grip_tolerance
        && !(tol.is_finite() && tol >= 0.0)
    {
        return Err(PlannerError::InvalidParameter {
            name: "grip_tolerance",
            value: tol,
            expected: "finite and >= 0 (m)",
        });
    }
    let com = grid.centroid().ok_or(PlannerError::Surface {
        reason: "empty surface".into(),
    })?;
    let mut reach = HandReach::new(hand, fingers, palm_pose, q.to_vec(), params.reach)?;
    let mut candidate_points = Vec::with_capacity(n);
    for k in 0..n {
        let mut points = Vec::new();
        for (i, (p, nrm)) in grid.points.iter().zip(&grid.normals).enumerate() {
            if reach.reaches_alone(k, p, nrm)? {
                points.push(i);
            }
        }
        candidate_points.push(points);
    }
    let tuples = enumerate_tuples(grid, com, &candidate_points, params)?;
    let count = tuples.len() / n.max(1);
    let model = params.contact_model;
    let values: Vec<Vec<Option<f64>>> = tuples
        .par_chunks(n)
        .map_init(
            || Vec::with_capacity(n),
            |contacts: &mut Vec<Contact>, t| {
                contacts.clear();
                contacts.extend(t.iter().map(|&i| Contact {
                    position: grid.points[i as usize],
                    normal: grid.normals[i as usize],
                    model,
                }));
                let query = GraspQuery {
                    contacts,
                    center_of_mass: com,
                };
                indices
                    .iter()
                    .map(|ix| ix.evaluate(&query).ok().filter(|v| v.is_finite()))
                    .collect()
            },
        )
        .collect();
    let undefined = values.iter().flatten().filter(|v| v.is_none()).count();
    let mut best = Vec::with_capacity(indices.len());
    for (k, index) in indices.iter().enumerate() {
        let mut order: Vec<(f64, usize)> = (0..count)
            .filter_map(|c| values[c][k].map(|v| (v, c)))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut found = None;
        for (checks, &(value, c)) in order.iter().enumerate() {
            let targets: Vec<usize> = tuples[c * n..(c + 1) * n]
                .iter()
                .map(|&i| i as usize)
                .collect();
            if let Some(q) = fingers_clear(&mut reach, grid, &targets)? {
                found = Some(FixedPalmOptimum {
                    index: index.name().to_string(),
                    value,
                    contacts: targets
                        .iter()
                        .map(|&i| (grid.points[i], grid.normals[i]))
                        .collect(),
                    targets,
                    q,
                    hand_checks: checks + 1,
                });
                break;
            }
        }
        best.push(found);
    }
    Ok(FixedPalmSearch {
        candidate_points,
        tuples: count,
        undefined,
        best,
    })
}

/// Every tuple of the set (module doc), flattened (`n` indices per tuple), in depth-first
/// order of the fingers' candidate lists.
fn enumerate_tuples(
    grid: &SurfaceGrid,
    com: Point3,
    candidates: &[Vec<usize>],
    params: &FixedPalmSearchParams,
) -> Result<Vec<u32>, PlannerError> {
    let n = candidates.len();
    // Per finger, the bounding box of its candidates; suffix sums give the box of the
    // remaining fingers' point sums.
    let boxes: Vec<(Vector3, Vector3)> = candidates
        .iter()
        .map(|c| {
            c.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), &i| {
                    let p = grid.points[i].coords;
                    (lo.inf(&p), hi.sup(&p))
                },
            )
        })
        .collect();
    let mut suffix = vec![(Vector3::zeros(), Vector3::zeros()); n + 1];
    for k in (0..n).rev() {
        suffix[k] = (suffix[k + 1].0 + boxes[k].0, suffix[k + 1].1 + boxes[k].1);
    }
    struct Walk<'a> {
        grid: &'a SurfaceGrid,
        candidates: &'a [Vec<usize>],
        suffix: &'a [(Vector3, Vector3)],
        /// n_f · c_m and n_f · tol (None: no constraint).
        target: Option<(Vector3, f64)>,
        limit: usize,
        current: Vec<u32>,
        out: Vec<u32>,
    }
    impl Walk<'_> {
        fn go(&mut self, k: usize, sum: Vector3) -> Result<(), PlannerError> {
            let n = self.candidates.len();
            if let Some((goal, reach)) = self.target {
                // The distance from the needed remainder to the remaining fingers' box.
                let need = goal - sum;
                let (lo, hi) = self.suffix[k];
                let d = (lo - need).sup(&(need - hi)).sup(&Vector3::zeros());
                if d.norm() > reach {
                    return Ok(());
                }
            }
            if k == n {
                if self.out.len() / n.max(1) >= self.limit {
                    return Err(PlannerError::SearchTooLarge {
                        tuples: self.out.len() / n.max(1) + 1,
                        limit: self.limit,
                    });
                }
                self.out.extend_from_slice(&self.current);
                return Ok(());
            }
            for &i in &self.candidates[k] {
                let i32 = i as u32;
                if self.current.contains(&i32) {
                    continue;
                }
                self.current.push(i32);
                let r = self.go(k + 1, sum + self.grid.points[i].coords);
                self.current.pop();
                r?;
            }
            Ok(())
        }
    }
    let mut walk = Walk {
        grid,
        candidates,
        suffix: &suffix,
        target: params
            .grip_tolerance
            .map(|tol| (com.coords * n as f64, tol * n as f64)),
        limit: params.max_tuples,
        current: Vec::with_capacity(n),
        out: Vec::new(),
    };
    walk.go(0, Vector3::zeros())?;
    Ok(walk.out)
}

/// Places every finger at its target of `targets` together (committed one after the other)
/// and checks each against the others: `Some(q)` (the full configuration) when every
/// finger reaches its point with no contact with another finger, `None` otherwise.
fn fingers_clear(
    reach: &mut HandReach<'_>,
    grid: &SurfaceGrid,
    targets: &[usize],
) -> Result<Option<Vec<f64>>, PlannerError> {
    for (k, &i) in targets.iter().enumerate() {
        let c = reach.evaluate(k, &grid.points[i], &grid.normals[i])?;
        if !c.reachable {
            return Ok(None);
        }
        reach.commit(k, &c)?;
    }
    for (k, &i) in targets.iter().enumerate() {
        let c = reach.evaluate(k, &grid.points[i], &grid.normals[i])?;
        if !c.reachable || !c.collision.is_finite() {
            return Ok(None);
        }
    }
    Ok(Some(reach.configuration().to_vec()))
}
