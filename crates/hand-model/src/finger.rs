//! Fingers: serial chains from the palm link to a fingertip link.
//!
//! **Automatic discovery** (when no tip links are given): the fingertips are the links below
//! the palm whose name contains `tip` (case-insensitive) and that have no such link below
//! them; if there are none, the leaf links below the palm. Tips whose chain from the palm
//! has no movable joint are dropped. Fingers are ordered as their tip links appear in the
//! URDF. A finger's name is its tip link's name without a trailing `_tip` / `tip`
//! (`index_tip` → `index`, `thtip` → `th`), or the whole name if nothing would be left.

use grasp_core::{Matrix3, Pose, Vector3};

use crate::error::HandError;
use crate::joint::{Joint, JointKind};
use crate::link::Link;

/// A finger: the serial chain from the palm to its tip link.
#[derive(Debug, Clone)]
pub struct Finger {
    /// Name (see the module docs).
    pub name: String,
    /// Index of the fingertip link.
    pub tip_link: usize,
    /// Indices of the chain's movable joints, palm to tip ("chain order"); the columns of
    /// the full fingertip Jacobian follow this order.
    pub joints: Vec<usize>,
    /// Indices of the links of the chain below the palm, palm to tip.
    pub links: Vec<usize>,
    /// The actuated joints (indices into [`Hand::actuated_joints`](crate::Hand::actuated_joints))
    /// that move this finger, in order of first appearance along the chain; the columns of
    /// the actuated-reduced Jacobian follow this order.
    pub actuated: Vec<usize>,
    /// `coupling[k] = (a, m)`: chain joint `k` moves by `m · q_actuated[a]` (+ offset), with
    /// `a` an index into [`Finger::actuated`].
    pub coupling: Vec<(usize, f64)>,
    pub(crate) steps: Vec<ChainStep>,
    pub(crate) tip_offset: Frame,
}

impl Finger {
    /// Number of joints in the chain (columns of the full Jacobian).
    pub fn chain_len(&self) -> usize {
        self.joints.len()
    }
}

/// A rigid frame as rotation matrix + translation: the internal, branch-free representation
/// of the FK kernel (converted to [`Pose`] at the API boundary).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub r: Matrix3,
    pub t: Vector3,
}

impl Frame {
    pub const IDENTITY: Frame = Frame {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        t: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn from_pose(p: &Pose) -> Frame {
        Frame {
            r: *p.rotation.to_rotation_matrix().matrix(),
            t: p.translation.vector,
        }
    }

    #[inline(always)]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            r: self.r * other.r,
            t: self.r * other.t + self.t,
        }
    }

    pub fn to_pose(self) -> Pose {
        let rot = nalgebra::Rotation3::from_matrix_unchecked(self.r);
        Pose::from_parts(
            self.t.into(),
            grasp_core::UnitQuaternion::from_rotation_matrix(&rot),
        )
    }
}

/// One movable joint of a chain, pre-rotated so that its axis is the local z axis:
/// `T_after = T_before · origin · Rz(q)` (or `· Tz(q)`), where `origin` already contains the
/// fixed joints before it and the un-rotation of the previous joint's axis alignment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainStep {
    pub origin: Frame,
    pub dof: usize,
    pub rotational: bool,
}

/// The rotation `A` with `A · e_z = axis`.
fn align_z_to(axis: &Vector3) -> Matrix3 {
    let z = Vector3::z();
    match grasp_core::UnitQuaternion::rotation_between(&z, axis) {
        Some(q) => *q.to_rotation_matrix().matrix(),
        // axis = -z: a half turn about x.
        None => Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
    }
}

/// The joint path from `palm` down to `tip` (palm side first), or `None` if `tip` is not
/// below `palm`.
fn path_from(links: &[Link], joints: &[Joint], palm: usize, tip: usize) -> Option<Vec<usize>> {
    let mut path = Vec::new();
    let mut cur = tip;
    while cur != palm {
        let j = links[cur].parent_joint?;
        path.push(j);
        cur = joints[j].parent;
    }
    path.reverse();
    Some(path)
}

fn finger_name(tip: &str) -> String {
    let lower = tip.to_ascii_lowercase();
    for suffix in ["_tip", "tip"] {
        if lower.ends_with(suffix) && tip.len() > suffix.len() {
            return tip[..tip.len() - suffix.len()].to_string();
        }
    }
    tip.to_string()
}

pub(crate) fn discover_fingers(
    links: &[Link],
    joints: &[Joint],
    palm: usize,
    explicit_tips: &[usize],
    explicit: bool,
) -> Result<Vec<Finger>, HandError> {
    let below = |l: usize| path_from(links, joints, palm, l);
    let has_movable = |p: &[usize]| p.iter().any(|&j| joints[j].kind.is_movable());
    let tips: Vec<usize> = if explicit {
        for &t in explicit_tips {
            if below(t).is_none() {
                return Err(HandError::TipNotBelowPalm {
                    tip: links[t].name.clone(),
                    palm: links[palm].name.clone(),
                });
            }
        }
        explicit_tips.to_vec()
    } else {
        let is_tip_named = |l: usize| links[l].name.to_ascii_lowercase().contains("tip");
        let under_palm: Vec<usize> = (0..links.len())
            .filter(|&l| l != palm && below(l).is_some())
            .collect();
        // A tip-named link with another tip-named link below it is not a fingertip.
        let named: Vec<usize> = under_palm
            .iter()
            .copied()
            .filter(|&l| is_tip_named(l))
            .filter(|&l| {
                !under_palm
                    .iter()
                    .any(|&o| o != l && is_tip_named(o) && path_from(links, joints, l, o).is_some())
            })
            .collect();
        let candidates = if named.is_empty() {
            under_palm
                .into_iter()
                .filter(|&l| links[l].child_joints.is_empty())
                .collect()
        } else {
            named
        };
        candidates
            .into_iter()
            .filter(|&l| below(l).is_some_and(|p| has_movable(&p)))
            .collect()
    };
    if tips.is_empty() {
        return Err(HandError::NoFingers {
            palm: links[palm].name.clone(),
        });
    }

    let mut fingers = Vec::with_capacity(tips.len());
    for &tip in &tips {
        let path = below(tip).expect("checked above");
        let name = finger_name(&links[tip].name);
        if !has_movable(&path) {
            return Err(HandError::FingerWithoutJoints { finger: name });
        }
        let mut steps = Vec::new();
        let mut pending = Frame::IDENTITY;
        let mut movable = Vec::new();
        for &j in &path {
            let joint = &joints[j];
            pending = pending.compose(&Frame::from_pose(&joint.origin));
            if let Some(dof) = joint.dof {
                let a = align_z_to(&joint.axis);
                pending.r *= a;
                steps.push(ChainStep {
                    origin: pending,
                    dof,
                    rotational: joint.kind != JointKind::Prismatic,
                });
                pending = Frame {
                    r: a.transpose(),
                    t: Vector3::zeros(),
                };
                movable.push(j);
            }
        }
        fingers.push(Finger {
            name,
            tip_link: tip,
            joints: movable,
            links: path.iter().map(|&j| joints[j].child).collect(),
            actuated: Vec::new(),
            coupling: Vec::new(),
            steps,
            tip_offset: pending,
        });
    }
    Ok(fingers)
}
