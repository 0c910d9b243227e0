//! Links of the kinematic tree.

use crate::collision_geometry::CollisionShape;

/// A rigid link. Its frame is the child frame of its parent joint (URDF convention); the
/// root link's frame is the reference of every pose this crate returns unless the hand's
/// palm is another link (then poses are in the palm, i.e. `base`, frame).
#[derive(Debug, Clone)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Index of the joint whose child this link is (`None` for the root).
    pub parent_joint: Option<usize>,
    /// Indices of the joints whose parent this link is.
    pub child_joints: Vec<usize>,
    /// Collision shapes, each with its pose in this link's frame.
    pub collision: Vec<CollisionShape>,
}
