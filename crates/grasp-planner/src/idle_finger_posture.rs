//! Where the fingers a grasp does not use are held (beyond the thesis, which plans the used
//! fingers only).
//!
//! The planner parks idle fingers open ([`Hand::grasp_start_configuration`]): out of the
//! used fingers' way, but a straight finger reaches a finger's length from the palm, and
//! when the palm comes at the object from the side, low over the table, it points through
//! the table. [`hold_idle_fingers`] leaves an idle finger open when every link of it is
//! above the ground plane; otherwise it bends the finger, the least that lifts it
//! [`IdleFingerParams::ground_clearance`] above the plane (or, when no bend does, the bend
//! that lifts it most), among postures that touch neither the palm, another finger, nor
//! the object.
//!
//! **Postures tried**, for each idle finger, on the `n` joints it does not share with a
//! used finger: from the open posture `q₀` (each joint at 0, clamped to its limits) toward
//! the upper limits, `q₀ + s (q_hi − q₀)`, and toward the lower ones, for `s = 1/k … 1`
//! (`k` = [`IdleFingerParams::steps`]), bending every suffix of the chain (all joints, all
//! but the first — the spread, on most hands —, …) or one joint alone: up to
//! `2k (2n − 1)` postures; and alongside each used finger with as many joints (its joint
//! values scaled by `s`, as a hand's ring finger follows the middle one); in order of
//! increasing `s`.
//!
//! **Checks**, with the palm at `T_world_palm` (link poses of [`Hand::link_poses`] are in
//! the palm's frame, as the planner's reach): the finger's links against the palm and the
//! other fingers (hand-model's distance queries, the pairs it skips skipped); against the
//! object, every point of the surface grid at least [`IdleFingerParams::object_clearance`]
//! from each link shape (parry's point distance, on the points its swept-sphere bound
//! screens in), and the bound's centre in front of its nearest
//! surface point (a link wholly inside the object is caught too); the ground, the lowest point of the link bounds
//! (z of `world`, m).

use grasp_core::{Isometry3, Point3, SurfaceGrid, Vector3};
use hand_model::parry_bridge::{to_parry_point, to_parry_pose};
use hand_model::{Hand, SweptSphereBound};

use crate::error::PlannerError;

/// Parameters of [`hold_idle_fingers`] (lengths in metres, heights as z of `world`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdleFingerParams {
    /// The ground (table) plane z = h; `None` leaves every idle finger open.
    pub ground_height: Option<f64>,
    /// How far above the plane a bent finger's lowest point must be (default 3 mm).
    pub ground_clearance: f64,
    /// Smallest distance from a bent finger's link bounds to the object's surface points
    /// (default 3 mm).
    pub object_clearance: f64,
    /// Bend fractions tried toward each limit (default 4: ¼, ½, ¾, 1).
    pub steps: usize,
}

impl Default for IdleFingerParams {
    fn default() -> Self {
        Self {
            ground_height: None,
            ground_clearance: 0.003,
            object_clearance: 0.003,
            steps: 4,
        }
    }
}

/// The configuration [`hold_idle_fingers`] chose, and what it changed.
#[derive(Debug, Clone, PartialEq)]
pub struct IdleFingerPosture {
    /// The full configuration: the used fingers' joints as given, the idle ones held.
    pub q: Vec<f64>,
    /// Idle fingers that were bent (hand finger indices).
    pub bent: Vec<usize>,
    /// Lowest point of the idle fingers' link bounds above the ground plane after holding
    /// (m; infinite without a plane or idle finger).
    pub lowest_clearance: f64,
}

/// Holds the fingers not in `used` where they stay above the ground (module doc), from the
/// grasp's configuration `q` (full, [`Hand::dof`] values) and palm pose `T_world_palm`.
/// `surface` is the object's reconstructed surface (`world`).
pub fn hold_idle_fingers(
    hand: &Hand,
    used: &[usize],
    palm_pose: &Isometry3,
    q: &[f64],
    surface: &SurfaceGrid,
    params: &IdleFingerParams,
) -> Result<IdleFingerPosture, PlannerError> {
    hand.check_configuration(q)?;
    for (name, value) in [
        ("ground_clearance", params.ground_clearance),
        ("object_clearance", params.object_clearance),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(PlannerError::InvalidParameter {
                name,
                value,
                expected: "finite and >= 0",
            });
        }
    }
    let mut q = q.to_vec();
    let mut bent = Vec::new();
    let Some(ground) = params.ground_height else {
        return Ok(IdleFingerPosture {
            q,
            bent,
            lowest_clearance: f64::INFINITY,
        });
    };
    if !ground.is_finite() {
        return Err(PlannerError::InvalidParameter {
            name: "ground_height",
            value: ground,
            expected: "finite",
        });
    }
    let idle: Vec<usize> = (0..hand.fingers().len())
        .filter(|f| !used.contains(f))
        .collect();
    let mut lowest_clearance = f64::INFINITY;
    for &f in &idle {
        let own: Vec<usize> = hand.fingers()[f]
            .joints
            .iter()
            .filter(|&&j| {
                !used
                    .iter()
                    .any(|&u| hand.fingers().get(u).is_some_and(|g| g.joints.contains(&j)))
            })
            .filter_map(|&j| hand.joints()[j].dof)
            .collect();
        let open = lowest_point(hand, f, palm_pose, &q)? - ground;
        if open >= 0.0 || own.is_empty() {
            lowest_clearance = lowest_clearance.min(open);
            continue;
        }
        // Which of the finger's own joints bend: every suffix of the chain (all, all but
        // the first, …) and each joint alone.
        let n = own.len();
        let mut masks: Vec<Vec<bool>> = (0..n).map(|k| (0..n).map(|i| i >= k).collect()).collect();
        for k in 0..n {
            let single: Vec<bool> = (0..n).map(|i| i == k).collect();
            if !masks.contains(&single) {
                masks.push(single);
            }
        }
        let steps = params.steps.max(1);
        // The postures, least bend first: toward each limit, then alongside each used finger
        // with as many own joints (its joint values, scaled by s — the way a hand's ring
        // finger follows the middle one).
        let mut postures: Vec<Vec<f64>> = Vec::new();
        for s in (1..=steps).map(|i| i as f64 / steps as f64) {
            for toward_upper in [true, false] {
                for mask in &masks {
                    let mut trial = q.clone();
                    for (&d, _) in own.iter().zip(mask).filter(|(_, bend)| **bend) {
                        let limits = hand.dof_joint(d).limits;
                        let q0 = limits.clamp(0.0);
                        let end = if toward_upper {
                            limits.upper
                        } else {
                            limits.lower
                        };
                        if end.is_finite() {
                            trial[d] = q0 + s * (end - q0);
                        }
                    }
                    postures.push(trial);
                }
            }
            for &u in used {
                let theirs: Vec<usize> = hand.fingers()[u]
                    .joints
                    .iter()
                    .filter_map(|&j| hand.joints()[j].dof)
                    .collect();
                if theirs.len() == n {
                    let mut trial = q.clone();
                    for (&d, &e) in own.iter().zip(&theirs) {
                        let limits = hand.dof_joint(d).limits;
                        let q0 = limits.clamp(0.0);
                        trial[d] = limits.clamp(q0 + s * (q[e] - q0));
                    }
                    postures.push(trial);
                }
            }
        }
        let mut best: Option<(f64, Vec<f64>)> = None;
        for mut trial in postures {
            hand.apply_mimic(&mut trial);
            if trial == q {
                continue;
            }
            let height = lowest_point(hand, f, palm_pose, &trial)? - ground;
            if best.as_ref().is_some_and(|(h, _)| *h >= height) || height <= open {
                continue;
            }
            if !posture_is_free(hand, f, palm_pose, &trial, surface, params)? {
                continue;
            }
            best = Some((height, trial));
            if height >= params.ground_clearance {
                break;
            }
        }
        match best {
            Some((height, trial)) => {
                q = trial;
                bent.push(f);
                lowest_clearance = lowest_clearance.min(height);
            }
            None => lowest_clearance = lowest_clearance.min(open),
        }
    }
    Ok(IdleFingerPosture {
        q,
        bent,
        lowest_clearance,
    })
}

/// The lowest world z of finger `f`'s link bounds at `q`.
fn lowest_point(
    hand: &Hand,
    f: usize,
    palm_pose: &Isometry3,
    q: &[f64],
) -> Result<f64, PlannerError> {
    let up = palm_pose.inverse().rotation * Vector3::z();
    Ok(hand.finger_lowest_height(&hand.link_poses(q)?, f, &up)? + palm_pose.translation.vector.z)
}

/// Whether finger `f` at `q` is clear of the palm, the other fingers and the object.
fn posture_is_free(
    hand: &Hand,
    f: usize,
    palm_pose: &Isometry3,
    q: &[f64],
    surface: &SurfaceGrid,
    params: &IdleFingerParams,
) -> Result<bool, PlannerError> {
    let poses = hand.link_poses(q)?;
    if hand.finger_palm_distance_below(&poses, f, 0.0)?.is_some() {
        return Ok(false);
    }
    for g in (0..hand.fingers().len()).filter(|&g| g != f) {
        if hand
            .finger_finger_distance_below(&poses, f, g, 0.0)?
            .is_some()
        {
            return Ok(false);
        }
    }
    for &l in &hand.finger(f)?.links {
        let link_pose = palm_pose * poses[l];
        for (bound, shape) in hand.shape_bounds(l).iter().zip(&hand.links()[l].collision) {
            let b: SweptSphereBound = bound.placed(&link_pose);
            let reach = b.radius() + params.object_clearance;
            let shape_pose = to_parry_pose(&(link_pose * shape.origin));
            // The bound screens the points; parry measures the few it lets through.
            if surface.points.iter().any(|p| {
                point_segment_distance(p, &b.a(), &b.b()) < reach
                    && shape
                        .shape
                        .distance_to_point(&shape_pose, to_parry_point(p), true)
                        < params.object_clearance
            }) {
                return Ok(false);
            }
            // A link wholly inside the object has no surface point near it: its centre is
            // behind the nearest surface point's outward normal.
            let mid = Point3::from((b.a().coords + b.b().coords) * 0.5);
            let nearest = surface.points.iter().zip(&surface.normals).min_by(|x, y| {
                (x.0 - mid)
                    .norm_squared()
                    .total_cmp(&(y.0 - mid).norm_squared())
            });
            if nearest.is_some_and(|(p, n)| (mid - p).dot(n) < 0.0) {
                return Ok(false);
            }
        }
    }
    Ok(true)
}

/// Distance from `p` to the segment `a`–`b`.
fn point_segment_distance(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}
