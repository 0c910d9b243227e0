//! A planar gripper: a 3-joint trunk carrying two 2-joint branches (7 revolute joints,
//! links of equal length), the gripper of the Sec. 4.5 case study.
//!
//! Frame: the `base` (world) plane `(x, y)`, angles counter-clockwise (rad) from `+x`.
//! Joint `k` of a chain sits at the end of link `k − 1` (joint 1 at the gripper base) and
//! rotates every link after it; link `k` points along the cumulative angle
//! `φ_k = β + q_1 + … + q_k`. A finger is the chain `trunk (q_1, q_2, q_3)` + `branch b`
//! (`q_{4+2b}, q_{5+2b}`); its tip pose is `(p_5, φ_5)` and its 3 × 5 Jacobian
//! `[ẋ; ẏ; φ̇] = J q̇` has columns `[−(p_tip − p_{k−1})_y; (p_tip − p_{k−1})_x; 1]`
//! (planar eq. (4.1)).

use nalgebra::Matrix3x5;

/// Joints in a trunk.
pub const TRUNK_JOINTS: usize = 3;
/// Joints in a branch.
pub const BRANCH_JOINTS: usize = 2;
/// Joints in a gripper (`3 + 2 + 2`).
pub const GRIPPER_JOINTS: usize = TRUNK_JOINTS + 2 * BRANCH_JOINTS;

/// One planar gripper (m, rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanarGripper {
    /// Base position (m, `base` frame).
    pub base: [f64; 2],
    /// Base angle `β` (rad): the direction of link 1 at `q_1 = 0`.
    pub base_angle: f64,
    /// Length of every link (m). The case study: 1 m.
    pub link_length: f64,
}

/// Tip pose and Jacobian of one finger (trunk + branch).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerKinematics {
    /// Tip position (m, `base` frame).
    pub tip: [f64; 2],
    /// Tip angle `φ_5` (rad).
    pub tip_angle: f64,
    /// `[ẋ; ẏ; φ̇] = J q̇_chain`, columns in chain order (trunk then branch).
    pub jacobian: Matrix3x5<f64>,
}

impl PlanarGripper {
    /// Indices into the gripper's 7 joints of finger `branch` (0 or 1): trunk then branch.
    pub fn chain(branch: usize) -> [usize; 5] {
        let b = TRUNK_JOINTS + BRANCH_JOINTS * branch.min(1);
        [0, 1, 2, b, b + 1]
    }

    /// FK and Jacobian of finger `branch` for gripper joints `q` (7).
    pub fn finger(&self, q: &[f64], branch: usize) -> FingerKinematics {
        let chain = Self::chain(branch);
        let mut phi = self.base_angle;
        let mut p = self.base;
        let mut joints = [[0.0; 2]; 5];
        for (k, &qi) in chain.iter().enumerate() {
            joints[k] = p;
            phi += q[qi];
            p = [
                p[0] + self.link_length * phi.cos(),
                p[1] + self.link_length * phi.sin(),
            ];
        }
        let mut jac = Matrix3x5::zeros();
        for k in 0..5 {
            jac[(0, k)] = -(p[1] - joints[k][1]);
            jac[(1, k)] = p[0] - joints[k][0];
            jac[(2, k)] = 1.0;
        }
        FingerKinematics {
            tip: p,
            tip_angle: phi,
            jacobian: jac,
        }
    }

    /// Closed-form inverse kinematics of a 2-link branch: the branch joint angles that put the
    /// tip at `target` from the trunk end `(start, start_angle)`; `elbow` = +1 or −1 picks the
    /// solution. `None` when the target is out of reach.
    pub fn branch_ik(
        &self,
        start: [f64; 2],
        start_angle: f64,
        target: [f64; 2],
        elbow: f64,
    ) -> Option<[f64; 2]> {
        let l = self.link_length;
        let dx = target[0] - start[0];
        let dy = target[1] - start[1];
        let d2 = dx * dx + dy * dy;
        let c2 = (d2 - 2.0 * l * l) / (2.0 * l * l);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let q2 = elbow.signum() * c2.acos();
        let a = dy.atan2(dx) - (l * q2.sin()).atan2(l + l * q2.cos());
        Some([clik::wrap_angle(a - start_angle), q2])
    }

    /// End of the trunk `(point, angle)` for trunk joints `q[0..3]`.
    pub fn trunk_end(&self, q: &[f64]) -> ([f64; 2], f64) {
        let mut phi = self.base_angle;
        let mut p = self.base;
        for &qi in &q[..TRUNK_JOINTS] {
            phi += qi;
            p = [
                p[0] + self.link_length * phi.cos(),
                p[1] + self.link_length * phi.sin(),
            ];
        }
        (p, phi)
    }
}
