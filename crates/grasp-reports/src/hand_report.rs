//! The `grasp hand` JSON report (field names of docs/conventions.md, File contracts).

use std::collections::BTreeMap;

use hand_model::{FingertipKinematics, Hand, singularity_measures};
use nalgebra::Matrix6xX;
use serde::Serialize;

use grasp_pipeline::PipelineError;

/// One finger of a [`HandReport`]. Positions in `base` (the palm frame), metres; angles in
/// radians; unbounded (continuous) limits are `null`.
#[derive(Debug, Clone, Serialize)]
pub struct FingerReport {
    /// Finger name.
    pub name: String,
    /// Fingertip link name.
    pub tip_link: String,
    /// The chain's movable joints, palm to tip.
    pub joints: Vec<String>,
    /// Lower limits, one per chain joint.
    pub lower: Vec<Option<f64>>,
    /// Upper limits, one per chain joint.
    pub upper: Vec<Option<f64>>,
    /// The chain's joint values used.
    pub q: Vec<f64>,
    /// Fingertip position in `base` (m).
    pub tip_position: [f64; 3],
    /// Fingertip rotation `R_base_tip`, three rows.
    pub tip_rotation: [[f64; 3]; 3],
    /// Geometric Jacobian: 6 rows (linear then angular, `base` frame), one column per chain
    /// joint in chain order.
    pub jacobian: Vec<Vec<f64>>,
    /// The actuated joints moving this finger (mimic masters), in column order of
    /// `jacobian_actuated`.
    pub actuated_joints: Vec<String>,
    /// The actuated-reduced Jacobian `J · C` (6 rows).
    pub jacobian_actuated: Vec<Vec<f64>>,
    /// `√det(J_P J_Pᵀ)`.
    pub manipulability: f64,
    /// Smallest singular value of `J_P`.
    pub min_singular_value: f64,
    /// Smallest normalised joint-limit distance over the chain (1 mid-range, 0 on a limit).
    pub limit_distance: f64,
}

/// The JSON report of `grasp hand`.
#[derive(Debug, Clone, Serialize)]
pub struct HandReport {
    /// URDF robot name.
    pub name: String,
    /// Palm (`base`) link.
    pub palm_link: String,
    /// Number of movable joints.
    pub dof: usize,
    /// Number of actuated joints (movable joints that mimic nothing).
    pub actuated_dof: usize,
    /// The full configuration used, joint name → value.
    pub configuration: BTreeMap<String, f64>,
    /// The fingers.
    pub fingers: Vec<FingerReport>,
    /// Loader warnings (missing meshes, skipped shapes).
    pub warnings: Vec<String>,
}

fn rows(m: &Matrix6xX<f64>) -> Vec<Vec<f64>> {
    (0..6).map(|r| m.row(r).iter().copied().collect()).collect()
}

fn bound(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl HandReport {
    /// The report of `hand` at the full configuration `q`.
    pub fn new(hand: &Hand, q: &[f64]) -> Result<Self, PipelineError> {
        let mut kin = FingertipKinematics::new(hand);
        hand.fingertip_kinematics(q, &mut kin)?;
        let mut reduced = Matrix6xX::zeros(0);
        let fingers = hand
            .fingers()
            .iter()
            .enumerate()
            .map(|(f, finger)| {
                let chain: Vec<_> = finger.joints.iter().map(|&j| &hand.joints()[j]).collect();
                let p = kin.tip_position(f);
                let r = kin.tip_rotation(f);
                kin.actuated_jacobian(finger, f, &mut reduced);
                let sm = singularity_measures(kin.jacobian(f));
                Ok(FingerReport {
                    name: finger.name.clone(),
                    tip_link: hand.links()[finger.tip_link].name.clone(),
                    joints: chain.iter().map(|j| j.name.clone()).collect(),
                    lower: chain.iter().map(|j| bound(j.limits.lower)).collect(),
                    upper: chain.iter().map(|j| bound(j.limits.upper)).collect(),
                    q: chain.iter().map(|j| q[j.dof.expect("movable")]).collect(),
                    tip_position: [p.x, p.y, p.z],
                    tip_rotation: [
                        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                    ],
                    jacobian: rows(kin.jacobian(f)),
                    actuated_joints: finger
                        .actuated
                        .iter()
                        .map(|&a| hand.dof_joint(hand.actuated_joints()[a]).name.clone())
                        .collect(),
                    jacobian_actuated: rows(&reduced),
                    manipulability: sm.manipulability,
                    min_singular_value: sm.min_singular_value,
                    limit_distance: hand.finger_limit_distance(f, q)?,
                })
            })
            .collect::<Result<Vec<_>, PipelineError>>()?;
        Ok(Self {
            name: hand.name().to_string(),
            palm_link: hand.links()[hand.palm_link()].name.clone(),
            dof: hand.dof(),
            actuated_dof: hand.actuated_joints().len(),
            configuration: hand
                .joint_names()
                .iter()
                .map(|n| n.to_string())
                .zip(q.iter().copied())
                .collect(),
            fingers,
            warnings: hand.warnings().iter().map(ToString::to_string).collect(),
        })
    }
}
