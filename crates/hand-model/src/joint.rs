//! Joints of the kinematic tree.

use grasp_core::{Pose, Unit, Vector3};

/// The joint types this library models (URDF `type`).
///
/// `floating`, `planar` and `spherical` joints are rejected at load time with
/// [`HandError::UnsupportedJoint`](crate::HandError::UnsupportedJoint): a hand's fingers are
/// serial chains of one-DOF joints, and a multi-DOF joint is better split in the URDF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about `axis` by `q` rad, within `[lower, upper]`.
    Revolute,
    /// Rotation about `axis` by `q` rad, unlimited.
    Continuous,
    /// Translation along `axis` by `q` m, within `[lower, upper]`.
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// Whether the joint has a degree of freedom.
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// Whether the joint rotates (revolute or continuous).
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

/// Position limits of a joint: rad for rotational joints, m for prismatic ones.
/// A continuous joint has `lower = −∞`, `upper = +∞`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

impl JointLimits {
    /// Whether both bounds are finite.
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }

    /// `value` clamped into the limits.
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }

    /// The mid-range value (0 for an unbounded joint).
    pub fn mid(&self) -> f64 {
        if self.is_bounded() {
            0.5 * (self.lower + self.upper)
        } else {
            0.0
        }
    }
}

/// A URDF `<mimic>` coupling: `q_joint = multiplier · q_master + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index (into [`Hand::joints`](crate::Hand::joints)) of the master joint.
    pub master: usize,
    /// Multiplier (URDF default 1).
    pub multiplier: f64,
    /// Offset, rad or m (URDF default 0).
    pub offset: f64,
}

/// A joint: the child link's frame is `parent_link · origin · motion(q)`.
///
/// `origin` is the joint frame in the parent link frame (URDF `<origin>`); `axis` is a unit
/// vector in the joint frame (URDF `<axis>`, normalised at load time).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Type.
    pub kind: JointKind,
    /// Index of the parent link in [`Hand::links`](crate::Hand::links).
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Joint frame in the parent link frame.
    pub origin: Pose,
    /// Unit axis in the joint frame (meaningless for fixed joints).
    pub axis: Unit<Vector3>,
    /// Position limits (for fixed joints `[0, 0]`).
    pub limits: JointLimits,
    /// The mimic coupling, if this joint follows another.
    pub mimic: Option<Mimic>,
    /// Index of this joint's value in the hand's full configuration vector (`None` for
    /// fixed joints).
    pub dof: Option<usize>,
}

impl Joint {
    /// The motion `motion(q)` of the child frame relative to the joint frame.
    pub fn motion(&self, q: f64) -> Pose {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Pose::from_parts(
                Default::default(),
                grasp_core::UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic => {
                Pose::translation(self.axis.x * q, self.axis.y * q, self.axis.z * q)
            }
            JointKind::Fixed => Pose::identity(),
        }
    }
}
