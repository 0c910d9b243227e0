//! Forward kinematics and geometric Jacobians of all fingertips, allocation-free.
//!
//! For finger `i` with chain joints `1..n` (palm to tip), the fingertip pose in `base` is
//! `T = Π_k (O_k · M_k(q_k)) · T_tip` and the geometric Jacobian (thesis eq. (4.1),
//! `v_f = J(q) q̇`, `J = [J_P; J_O]`, 6 × n, linear rows then angular rows, `base` frame)
//! has columns
//!
//! * revolute / continuous joint `k`: `[z_k × (p − o_k); z_k]`,
//! * prismatic joint `k`: `[z_k; 0]`,
//!
//! with `z_k` the joint axis and `o_k` the joint origin in `base`, and `p` the fingertip
//! position. The *actuated-reduced* Jacobian is `J · C`, `C` the chain's coupling matrix
//! (`C[k, a] = multiplier` when chain joint `k` follows actuated joint `a`): one column per
//! entry of [`Finger::actuated`](crate::Finger::actuated).
//!
//! The kernel pre-rotates every joint so that its axis is the local z axis; one step is then
//! a 3×3 product, a column rotation and a sine/cosine — no branches on the axis direction.

use grasp_core::{Matrix3, Point3, Pose, Vector3};
use nalgebra::Matrix6xX;

use crate::error::HandError;
use crate::finger::{Finger, Frame};
use crate::hand::Hand;

/// Results and workspace of [`Hand::fingertip_kinematics`]: fingertip poses and full
/// Jacobians of every finger, in `base`. Build it once per hand and reuse it: evaluation
/// does not allocate.
#[derive(Debug, Clone)]
pub struct FingertipKinematics {
    tips: Vec<Frame>,
    jacobians: Vec<Matrix6xX<f64>>,
    axes: Vec<Vector3>,
    origins: Vec<Vector3>,
}

impl FingertipKinematics {
    /// A workspace sized for `hand` (all fingertips at the identity until evaluated).
    pub fn new(hand: &Hand) -> Self {
        let n = hand.max_chain_len();
        Self {
            tips: vec![Frame::IDENTITY; hand.fingers().len()],
            jacobians: hand
                .fingers()
                .iter()
                .map(|f| Matrix6xX::zeros(f.chain_len()))
                .collect(),
            axes: vec![Vector3::zeros(); n],
            origins: vec![Vector3::zeros(); n],
        }
    }

    /// Fingertip position of finger `f` in `base` (m). Panics if `f` is out of range.
    pub fn tip_position(&self, f: usize) -> Point3 {
        self.tips[f].t.into()
    }

    /// Fingertip orientation of finger `f` (rotation matrix `R_base_tip`).
    pub fn tip_rotation(&self, f: usize) -> &Matrix3 {
        &self.tips[f].r
    }

    /// Fingertip pose `T_base_tip` of finger `f`.
    pub fn tip_pose(&self, f: usize) -> Pose {
        self.tips[f].to_pose()
    }

    /// Full geometric Jacobian (6 × chain length) of finger `f`.
    pub fn jacobian(&self, f: usize) -> &Matrix6xX<f64> {
        &self.jacobians[f]
    }

    /// The actuated-reduced Jacobian `J · C` of finger `f`, written into `out`
    /// (resized to 6 × `finger.actuated.len()` if needed).
    pub fn actuated_jacobian(&self, finger: &Finger, f: usize, out: &mut Matrix6xX<f64>) {
        let n = finger.actuated.len();
        if out.ncols() != n {
            *out = Matrix6xX::zeros(n);
        } else {
            out.fill(0.0);
        }
        let j = &self.jacobians[f];
        for (k, &(a, m)) in finger.coupling.iter().enumerate() {
            for r in 0..6 {
                out[(r, a)] += m * j[(r, k)];
            }
        }
    }
}

impl Hand {
    /// The chain kernel: fingertip frame of `finger` for the full configuration `q`, writing
    /// each chain joint's axis and origin (in `base`) into `axes` / `origins`.
    #[inline]
    pub(crate) fn chain_fk(
        &self,
        finger: &Finger,
        q: &[f64],
        axes: &mut [Vector3],
        origins: &mut [Vector3],
    ) -> Frame {
        let mut t = Frame::IDENTITY;
        for (k, step) in finger.steps.iter().enumerate() {
            let f = t.compose(&step.origin);
            let z: Vector3 = f.r.column(2).into();
            axes[k] = z;
            origins[k] = f.t;
            let v = q[step.dof];
            if step.rotational {
                let (s, c) = v.sin_cos();
                let c0: Vector3 = f.r.column(0).into();
                let c1: Vector3 = f.r.column(1).into();
                t.r.set_column(0, &(c0 * c + c1 * s));
                t.r.set_column(1, &(c1 * c - c0 * s));
                t.r.set_column(2, &z);
                t.t = f.t;
            } else {
                t.r = f.r;
                t.t = f.t + z * v;
            }
        }
        t.compose(&finger.tip_offset)
    }

    /// Fills the full Jacobian columns of `finger` from the kernel's axes and origins.
    #[inline]
    pub(crate) fn fill_jacobian(
        finger: &Finger,
        tip: &Vector3,
        axes: &[Vector3],
        origins: &[Vector3],
        jac: &mut Matrix6xX<f64>,
    ) {
        for (k, step) in finger.steps.iter().enumerate() {
            let z = axes[k];
            let (lin, ang) = if step.rotational {
                (z.cross(&(tip - origins[k])), z)
            } else {
                (z, Vector3::zeros())
            };
            let mut col = jac.column_mut(k);
            col[0] = lin.x;
            col[1] = lin.y;
            col[2] = lin.z;
            col[3] = ang.x;
            col[4] = ang.y;
            col[5] = ang.z;
        }
    }

    /// FK and full geometric Jacobians of every fingertip for the full configuration `q`,
    /// into `out` (no allocation).
    ///
    /// ```
    /// use hand_model::{FingertipKinematics, Hand, HandOptions};
    /// let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    /// let mut kin = FingertipKinematics::new(&hand);
    /// hand.fingertip_kinematics(&hand.mid_configuration(), &mut kin).unwrap();
    /// let index = hand.finger_index("index").unwrap();
    /// assert_eq!(kin.jacobian(index).shape(), (6, 4));
    /// ```
    pub fn fingertip_kinematics(
        &self,
        q: &[f64],
        out: &mut FingertipKinematics,
    ) -> Result<(), HandError> {
        self.check_configuration(q)?;
        if out.tips.len() != self.fingers().len() || out.axes.len() < self.max_chain_len() {
            *out = FingertipKinematics::new(self);
        }
        let FingertipKinematics {
            tips,
            jacobians,
            axes,
            origins,
        } = out;
        for (f, finger) in self.fingers().iter().enumerate() {
            let tip = self.chain_fk(finger, q, axes, origins);
            Self::fill_jacobian(finger, &tip.t, axes, origins, &mut jacobians[f]);
            tips[f] = tip;
        }
        Ok(())
    }

    /// The fingertip pose `T_base_tip` of finger `f` for the full configuration `q`.
    pub fn fingertip_pose(&self, f: usize, q: &[f64]) -> Result<Pose, HandError> {
        self.check_configuration(q)?;
        let finger = self.finger(f)?;
        // Hand chains are short: a stack buffer; longer ones fall back to the heap.
        const STACK: usize = 16;
        if finger.chain_len() <= STACK {
            let mut a = [Vector3::zeros(); STACK];
            let mut o = [Vector3::zeros(); STACK];
            return Ok(self.chain_fk(finger, q, &mut a, &mut o).to_pose());
        }
        let mut a = vec![Vector3::zeros(); finger.chain_len()];
        let mut o = vec![Vector3::zeros(); finger.chain_len()];
        Ok(self.chain_fk(finger, q, &mut a, &mut o).to_pose())
    }
}
