//! The [`Hand`]: kinematic tree, fingers, configuration spaces.

use std::collections::HashMap;

use grasp_core::Pose;

use crate::collision_geometry::LoadWarning;
use crate::error::HandError;
use crate::finger::{Finger, Frame};
use crate::joint::Joint;
use crate::link::Link;
use crate::swept_sphere_bound::SweptSphereBound;

/// A multi-fingered hand loaded from URDF.
///
/// **Frames.** `base` is the palm link's frame ([`HandOptions::palm_link`](crate::HandOptions),
/// default the URDF root). Every pose, position and Jacobian this crate returns is expressed
/// in `base`, in metres and radians.
///
/// **Configurations.** The *full* configuration `q` has one entry per movable joint
/// (revolute, continuous, prismatic) in URDF declaration order ([`Hand::joint_names`]),
/// including joints that `<mimic>` others. The *actuated* configuration has one entry per
/// movable joint that mimics nothing ([`Hand::actuated_joints`]); [`Hand::expand_actuated`]
/// maps it to a full one through `q_j = multiplier · q_master + offset` (resolved
/// transitively for mimic chains).
#[derive(Debug, Clone)]
pub struct Hand {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    order: Vec<usize>,
    root: usize,
    palm: usize,
    fingers: Vec<Finger>,
    warnings: Vec<LoadWarning>,
    dof_joints: Vec<usize>,
    actuated: Vec<usize>,
    dof_source: Vec<(usize, f64, f64)>,
    max_chain: usize,
    /// Non-adjacent link pairs `(a, b)`, `a < b`, whose collision shapes touch at the
    /// mid-range configuration ([`Hand::rest_contact_pairs`]).
    rest_contacts: Vec<(usize, usize)>,
    /// Per link, the swept-sphere bound of each collision shape: the lower bounds that let
    /// the distance queries skip far pairs.
    shape_bounds: Vec<Vec<SweptSphereBound>>,
}

impl Hand {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble(
        name: String,
        links: Vec<Link>,
        joints: Vec<Joint>,
        order: Vec<usize>,
        root: usize,
        palm: usize,
        mut fingers: Vec<Finger>,
        warnings: Vec<LoadWarning>,
    ) -> Result<Hand, HandError> {
        let dof_joints: Vec<usize> = joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.dof.is_some())
            .map(|(i, _)| i)
            .collect();
        let actuated: Vec<usize> = dof_joints
            .iter()
            .enumerate()
            .filter(|(_, j)| joints[**j].mimic.is_none())
            .map(|(d, _)| d)
            .collect();
        let act_of_dof: HashMap<usize, usize> =
            actuated.iter().enumerate().map(|(a, &d)| (d, a)).collect();
        // Resolve each dof to (actuated index, multiplier, offset), following mimic chains.
        let dof_source: Vec<(usize, f64, f64)> = dof_joints
            .iter()
            .map(|&j| {
                let (mut mult, mut off, mut cur) = (1.0, 0.0, j);
                while let Some(m) = joints[cur].mimic {
                    off += mult * m.offset;
                    mult *= m.multiplier;
                    cur = m.master;
                }
                let d = joints[cur].dof.expect("masters are movable");
                (act_of_dof[&d], mult, off)
            })
            .collect();
        for f in &mut fingers {
            f.actuated.clear();
            f.coupling.clear();
            for &j in &f.joints {
                let (a, m, _) = dof_source[joints[j].dof.expect("chain joints are movable")];
                let local = match f.actuated.iter().position(|&x| x == a) {
                    Some(p) => p,
                    None => {
                        f.actuated.push(a);
                        f.actuated.len() - 1
                    }
                };
                f.coupling.push((local, m));
            }
        }
        let max_chain = fingers.iter().map(|f| f.joints.len()).max().unwrap_or(0);
        let mut hand = Hand {
            name,
            links,
            joints,
            order,
            root,
            palm,
            fingers,
            warnings,
            dof_joints,
            actuated,
            dof_source,
            max_chain,
            rest_contacts: Vec::new(),
            shape_bounds: Vec::new(),
        };
        hand.shape_bounds = hand
            .links
            .iter()
            .map(|l| l.collision.iter().map(SweptSphereBound::of).collect())
            .collect();
        hand.rest_contacts = hand.touching_pairs(&hand.mid_configuration())?;
        Ok(hand)
    }

    /// The non-adjacent link pairs `(a, b)` (link indices, `a < b`) whose collision shapes
    /// touch or overlap (distance ≤ [`Hand::REST_CONTACT_TOLERANCE`]) at the mid-range
    /// configuration. They touch by the model's construction — side-by-side knuckles, a
    /// finger base sunk in the palm — so, like an SRDF's disabled "default" pairs (MoveIt's
    /// setup assistant), the finger–finger and finger–palm queries skip them, as they skip
    /// adjacent links. Computed once when the hand is built.
    pub fn rest_contact_pairs(&self) -> &[(usize, usize)] {
        &self.rest_contacts
    }

    /// Per link, the swept-sphere bound of each of its collision shapes (link frame), in the
    /// order of [`Link::collision`](crate::Link).
    pub fn shape_bounds(&self, link: usize) -> &[SweptSphereBound] {
        self.shape_bounds.get(link).map_or(&[], Vec::as_slice)
    }

    /// Two links closer than this (m) at mid-range count as touching at rest.
    pub const REST_CONTACT_TOLERANCE: f64 = 1e-6;

    /// The URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// All links, in URDF order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// All joints, in URDF order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The fingers.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// A finger by index, or [`HandError::FingerIndex`].
    pub fn finger(&self, index: usize) -> Result<&Finger, HandError> {
        self.fingers.get(index).ok_or(HandError::FingerIndex {
            index,
            count: self.fingers.len(),
        })
    }

    /// A finger's index by name.
    pub fn finger_index(&self, name: &str) -> Option<usize> {
        self.fingers.iter().position(|f| f.name == name)
    }

    /// The root link's index.
    pub fn root_link(&self) -> usize {
        self.root
    }

    /// The palm link's index (the `base` frame).
    pub fn palm_link(&self) -> usize {
        self.palm
    }

    /// A link's index by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// A joint's index by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// What the loader worked around (missing meshes, skipped shapes).
    pub fn warnings(&self) -> &[LoadWarning] {
        &self.warnings
    }

    /// Length of the full configuration vector.
    pub fn dof(&self) -> usize {
        self.dof_joints.len()
    }

    /// The joint index of each full-configuration entry.
    pub fn dof_joints(&self) -> &[usize] {
        &self.dof_joints
    }

    /// Names of the full configuration's joints, in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.dof_joints
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// The full-configuration indices of the actuated joints (those that mimic nothing).
    pub fn actuated_joints(&self) -> &[usize] {
        &self.actuated
    }

    /// The joint of full-configuration entry `dof`.
    pub fn dof_joint(&self, dof: usize) -> &Joint {
        &self.joints[self.dof_joints[dof]]
    }

    /// Largest number of joints in one finger chain.
    pub fn max_chain_len(&self) -> usize {
        self.max_chain
    }

    pub(crate) fn dof_source(&self, dof: usize) -> (usize, f64, f64) {
        self.dof_source[dof]
    }

    /// Checks a full configuration's length and finiteness.
    pub fn check_configuration(&self, q: &[f64]) -> Result<(), HandError> {
        if q.len() != self.dof() {
            return Err(HandError::DimensionMismatch {
                what: "configuration",
                expected: self.dof(),
                found: q.len(),
            });
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(HandError::NonFiniteInput {
                what: "configuration",
            });
        }
        Ok(())
    }

    /// Checks that every joint of a full configuration is within its limits.
    pub fn check_limits(&self, q: &[f64]) -> Result<(), HandError> {
        self.check_configuration(q)?;
        for (d, &v) in q.iter().enumerate() {
            let j = self.dof_joint(d);
            if v < j.limits.lower || v > j.limits.upper {
                return Err(HandError::JointLimit {
                    joint: j.name.clone(),
                    value: v,
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// The full configuration of an actuated one (applies every `<mimic>`).
    pub fn expand_actuated(&self, q_actuated: &[f64], q_full: &mut [f64]) -> Result<(), HandError> {
        if q_actuated.len() != self.actuated.len() {
            return Err(HandError::DimensionMismatch {
                what: "actuated configuration",
                expected: self.actuated.len(),
                found: q_actuated.len(),
            });
        }
        if q_full.len() != self.dof() {
            return Err(HandError::DimensionMismatch {
                what: "configuration",
                expected: self.dof(),
                found: q_full.len(),
            });
        }
        for (d, out) in q_full.iter_mut().enumerate() {
            let (a, m, o) = self.dof_source[d];
            *out = m * q_actuated[a] + o;
        }
        Ok(())
    }

    /// Re-derives every mimic joint of `q` from its (transitive) master, in place.
    pub fn apply_mimic(&self, q: &mut [f64]) {
        for d in 0..q.len().min(self.dof()) {
            let (a, m, o) = self.dof_source[d];
            let master = self.actuated[a];
            if master != d {
                q[d] = m * q[master] + o;
            }
        }
    }

    /// The actuated part of a full configuration.
    pub fn actuated_of(&self, q_full: &[f64]) -> Vec<f64> {
        self.actuated.iter().map(|&d| q_full[d]).collect()
    }

    /// The configuration with `fingers` (finger indices) at mid-range and every other
    /// finger **parked open**: each of its joints at the admissible value closest to zero
    /// (the URDF zero pose: straight fingers on the DEXMART-like hand), out of the way of
    /// the fingers that grasp. Joints of no finger stay at mid-range; mimic joints follow.
    pub fn grasp_start_configuration(&self, fingers: &[usize]) -> Vec<f64> {
        let mut q = self.mid_configuration();
        for (f, finger) in self.fingers.iter().enumerate() {
            if fingers.contains(&f) {
                continue;
            }
            for &j in &finger.joints {
                // Joints shared with a used finger keep their mid-range value.
                let shared = fingers
                    .iter()
                    .any(|&g| self.fingers.get(g).is_some_and(|u| u.joints.contains(&j)));
                if let Some(d) = self.joints[j].dof
                    && !shared
                {
                    q[d] = self.joints[j].limits.clamp(0.0);
                }
            }
        }
        self.apply_mimic(&mut q);
        q
    }

    /// The configuration with every joint at the middle of its range (0 for unbounded
    /// joints), mimic joints derived from their masters.
    pub fn mid_configuration(&self) -> Vec<f64> {
        let mut q: Vec<f64> = (0..self.dof())
            .map(|d| self.dof_joint(d).limits.mid())
            .collect();
        self.apply_mimic(&mut q);
        q
    }

    /// The full configuration from a map joint name → value: joints the map omits are 0,
    /// except mimic joints it omits, which follow their masters. Errors on unknown names or
    /// non-finite values.
    pub fn configuration_from_map(
        &self,
        values: &HashMap<String, f64>,
    ) -> Result<Vec<f64>, HandError> {
        let mut q = vec![0.0; self.dof()];
        let mut given = vec![false; self.dof()];
        for (name, &v) in values {
            let j = self
                .joint_index(name)
                .ok_or_else(|| HandError::UnknownJoint {
                    joint: name.clone(),
                })?;
            let d = self.joints[j].dof.ok_or_else(|| HandError::UnknownJoint {
                joint: name.clone(),
            })?;
            if !v.is_finite() {
                return Err(HandError::NonFiniteInput {
                    what: "joint value",
                });
            }
            q[d] = v;
            given[d] = true;
        }
        for d in 0..self.dof() {
            let (a, m, o) = self.dof_source[d];
            let master = self.actuated[a];
            if master != d && !given[d] {
                q[d] = m * q[master] + o;
            }
        }
        Ok(q)
    }

    /// `T_world_base`: where the root link's frame (`base`, the frame of
    /// [`Hand::link_poses`]) stands when the palm link is at `world_palm`, given the link
    /// poses of one configuration. A link's pose in `world` is `T_world_base · link_pose`.
    pub fn base_in_world(&self, link_poses: &[Pose], world_palm: &Pose) -> Pose {
        world_palm * link_poses[self.palm].inverse()
    }

    /// The pose of every link in `base` (URDF order), for the full configuration `q`.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Pose>, HandError> {
        self.check_configuration(q)?;
        let mut frames = vec![Frame::IDENTITY; self.links.len()];
        for &j in &self.order {
            let joint = &self.joints[j];
            let value = joint.dof.map_or(0.0, |d| q[d]);
            let child = Frame::from_pose(&(joint.origin * joint.motion(value)));
            frames[joint.child] = frames[joint.parent].compose(&child);
        }
        let palm_inv = if self.palm == self.root {
            None
        } else {
            Some(frames[self.palm].to_pose().inverse())
        };
        Ok(frames
            .into_iter()
            .map(|f| match &palm_inv {
                Some(inv) => inv * f.to_pose(),
                None => f.to_pose(),
            })
            .collect())
    }
}
