//! Where the (ideal) arm puts the palm for a set of floating fingertip targets.
//!
//! The thesis plans contacts for a hand carried by an arm and leaves the palm pose to the
//! arm. floatgrasp's documented choice, an *ideal arm*: the palm pose `T_world_palm` and
//! the joints of the used fingers are solved **together** so that every fingertip reaches its
//! target. The start is the rigid least-squares fit (Kabsch) of the fingertips at the
//! reference configuration onto the targets, plus a virtual pair that ties the palm origin to
//! a point at the reference stand-off `h` above the targets' centre along the grasp plane's
//! normal turned toward `approach` — so the palm faces the grasp plane from the approach side
//! ("the palm parallel to the grasp plane at a stand-off", made precise). Then damped
//! Gauss–Newton on the 6 palm DOFs (left perturbation in `world`) and the fingers' actuated
//! joints: `Δx = Jᵀ(JJᵀ + λ²I)⁻¹ r + (I − J⁺J) z`, `z` pulling every joint toward mid-range
//! (the redundancy — 6 + Σ n_i unknowns for 3 n_f equations — is spent on comfortable
//! joints), steps capped, joints clamped to their limits. Palm–object clearance is not
//! checked: the arm is ideal, as in the thesis' simulations.

use grasp_core::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use hand_model::{FingertipKinematics, Hand};
use nalgebra::{DMatrix, DVector};

use crate::error::PlannerError;

/// Parameters of [`place_palm`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PalmPlacementParams {
    /// Gauss–Newton iterations of the joint palm + fingers solve (default 60). A solve that
    /// has not reached its targets stops earlier when its worst residual improved by less
    /// than 1 % of itself plus 10 µm in the last 8 rounds.
    pub max_rounds: usize,
    /// A target counts as reached when the tip is within this distance (m, default 1e-4).
    pub reach_tolerance: f64,
    /// Weight of the virtual palm-origin pair in the initial fit, relative to one fingertip
    /// (default 0.5).
    pub stand_off_weight: f64,
    /// A table plane `z = h` in `world` (m) the palm must stay above, with
    /// [`TABLE_CLEARANCE`]: while the lowest point of the palm link's collision bounds is
    /// below it, one more least-squares row lifts that point (weighted like a fingertip), so
    /// the palm tilts or rises instead of standing beside a low object through the table.
    /// `None` (the default): no table. The planner sets it from its ground height.
    pub table_height: Option<f64>,
}

/// Clearance (m) the palm keeps above [`PalmPlacementParams::table_height`].
pub const TABLE_CLEARANCE: f64 = 0.002;

impl Default for PalmPlacementParams {
    fn default() -> Self {
        Self {
            max_rounds: 60,
            reach_tolerance: 1e-4,
            stand_off_weight: 0.5,
            table_height: None,
        }
    }
}

/// The result of [`place_palm`].
#[derive(Debug, Clone, PartialEq)]
pub struct PalmPlacement {
    /// `T_world_palm`: the hand's base (palm) frame in `world`.
    pub palm_pose: Isometry3,
    /// The full hand configuration (one value per DOF, `Hand::dof` order) that reaches the
    /// targets as well as the fingers can; fingers not used keep their start values.
    pub q: Vec<f64>,
    /// Per used finger, the distance (m) between its tip and its target.
    pub residuals: Vec<f64>,
    /// Rounds performed.
    pub rounds: usize,
    /// Whether every residual is within [`PalmPlacementParams::reach_tolerance`].
    pub reachable: bool,
}

/// Weighted rigid least-squares fit (Kabsch/Umeyama without scale): the pose `T` minimising
/// `Σ w_k ‖T s_k − d_k‖²`, with a proper rotation (det = +1). Returns `None` when the
/// weights sum to zero or the points are non-finite.
pub fn rigid_fit(source: &[Point3], target: &[Point3], weights: &[f64]) -> Option<Isometry3> {
    let wsum: f64 = weights.iter().sum();
    if source.len() != target.len() || source.len() != weights.len() || wsum <= 0.0 {
        return None;
    }
    let mut cs = Vector3::zeros();
    let mut ct = Vector3::zeros();
    for ((s, t), w) in source.iter().zip(target).zip(weights) {
        cs += s.coords * *w;
        ct += t.coords * *w;
    }
    cs /= wsum;
    ct /= wsum;
    let mut h = Matrix3::zeros();
    for ((s, t), w) in source.iter().zip(target).zip(weights) {
        h += (s.coords - cs) * (t.coords - ct).transpose() * *w;
    }
    if h.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let v = vt.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v
        * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, if d == 0.0 { 1.0 } else { d }))
        * u.transpose();
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let t = ct - rot * cs;
    Some(Isometry3::from_parts(Translation3::from(t), rot))
}

/// The unit normal of the least-squares plane of `points`, turned toward `approach`; for
/// fewer than three points (or collinear ones) `approach` itself.
pub fn plane_normal_toward(points: &[Point3], approach: &Unit<Vector3>) -> Unit<Vector3> {
    if points.len() < 3 {
        return *approach;
    }
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64;
    let mut s = Matrix3::zeros();
    for p in points {
        let d = p.coords - c;
        s += d * d.transpose();
    }
    let eig = s.symmetric_eigen();
    let (mut imin, mut imid) = (0, 0);
    for i in 0..3 {
        if eig.eigenvalues[i] < eig.eigenvalues[imin] {
            imin = i;
        }
    }
    for i in 0..3 {
        if i != imin && (imid == imin || eig.eigenvalues[i] < eig.eigenvalues[imid]) {
            imid = i;
        }
    }
    // Collinear: the two smallest eigenvalues coincide; the plane is undefined.
    if eig.eigenvalues[imid] <= 1e-12 * eig.eigenvalues.max().max(1e-300) {
        return *approach;
    }
    let n: Vector3 = eig.eigenvectors.column(imin).into_owned();
    let n = if n.dot(approach) < 0.0 { -n } else { n };
    Unit::new_normalize(n)
}

/// `fingers` (hand finger indices) sorted into the **polygon order** the planners use:
/// counter-clockwise about the grasp-plane normal that points from the object toward the
/// palm, i.e. about the palm's −z axis, judged by the fingertips at the hand's
/// mid-range configuration (angles about their centroid in the palm's xy plane). Ties keep
/// the given order.
pub fn polygon_order(hand: &Hand, fingers: &[usize]) -> Result<Vec<usize>, PlannerError> {
    let q = hand.mid_configuration();
    let mut tips = Vec::with_capacity(fingers.len());
    for &f in fingers {
        tips.push(hand.fingertip_pose(f, &q)?.translation.vector);
    }
    let c = tips.iter().fold(Vector3::zeros(), |a, t| a + t) / tips.len().max(1) as f64;
    // Counter-clockwise about −z = clockwise in the palm's (x, y): angle atan2(−y, x).
    let mut keyed: Vec<(f64, usize)> = fingers
        .iter()
        .zip(&tips)
        .map(|(&f, t)| ((-(t.y - c.y)).atan2(t.x - c.x), f))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(keyed.into_iter().map(|(_, f)| f).collect())
}

/// Places the palm for `targets` (world, m; one per entry of `fingers`, which are hand finger
/// indices) and solves the fingers' IK, starting from `q_start` (full configuration).
/// See the module doc for the method. `approach` is the side the palm comes from (world).
///
/// Errors: mismatched lengths, a finger index out of range, a repeated finger, non-finite
/// targets, and hand errors. An unreachable target is not an error: it shows in
/// [`PalmPlacement::reachable`] and the residuals.
pub fn place_palm(
    hand: &Hand,
    fingers: &[usize],
    targets: &[Point3],
    approach: &Unit<Vector3>,
    q_start: &[f64],
    params: &PalmPlacementParams,
) -> Result<PalmPlacement, PlannerError> {
    check_inputs(hand, fingers, targets, q_start)?;
    let mut q = q_start.to_vec();
    let n = fingers.len();
    let mut pose = initial_palm_pose(hand, fingers, targets, approach, &q, params)?;
    let dofs = used_dofs(hand, fingers)?;
    let mut step = PalmStep::new(hand, &dofs, &q, 3 * n + 1);
    let palm_bounds = match params.table_height {
        Some(_) => hand.shape_bounds(hand.palm_link()),
        None => &[],
    };
    let mut kin = FingertipKinematics::new(hand);
    let mut jac_a = nalgebra::Matrix6xX::<f64>::zeros(0);
    let mut residuals = vec![f64::INFINITY; n];
    let mut rounds = 0;
    // The worst residual of recent rounds: an unreachable assignment stops once it has
    // improved by less than 1 % of itself plus 10 µm in `STALL` rounds, instead of running
    // all `max_rounds`.
    const STALL: usize = 8;
    let mut history: Vec<f64> = Vec::with_capacity(params.max_rounds.max(1));
    for _ in 0..params.max_rounds.max(1) {
        rounds += 1;
        hand.fingertip_kinematics(&q, &mut kin)?;
        step.fingertip_rows(
            hand,
            fingers,
            targets,
            &pose,
            &kin,
            &mut jac_a,
            &mut residuals,
        )?;
        if let Some(h) = params.table_height {
            step.table_row(n, h, &pose, palm_bounds);
        }
        let reached =
            residuals.iter().all(|x| *x <= params.reach_tolerance) && step.r[3 * n] <= 0.0;
        let worst = residuals.iter().copied().fold(0.0, f64::max);
        if !reached && history.len() >= STALL {
            let before = history[history.len() - STALL];
            if before - worst < 0.01 * before + 1e-5 {
                break;
            }
        }
        history.push(worst);
        step.solve(hand, &q)?;
        let m = step.dx.len();
        // Reached, and the joints have settled toward mid-range in the null space.
        if reached && step.dx.rows(6, m - 6).amax() < 2e-3 {
            break;
        }
        step.apply(hand, &mut pose, &mut q);
    }
    let reachable = residuals.iter().all(|r| *r <= params.reach_tolerance);
    Ok(PalmPlacement {
        palm_pose: pose,
        q,
        residuals,
        rounds,
        reachable,
    })
}

/// The input checks of [`place_palm`].
fn check_inputs(
    hand: &Hand,
    fingers: &[usize],
    targets: &[Point3],
    q_start: &[f64],
) -> Result<(), PlannerError> {
    if fingers.len() != targets.len() || fingers.is_empty() {
        return Err(PlannerError::LengthMismatch {
            what: "targets per finger",
            expected: fingers.len(),
            found: targets.len(),
        });
    }
    for (k, &f) in fingers.iter().enumerate() {
        hand.finger(f)?;
        if fingers[..k].contains(&f) {
            return Err(PlannerError::RepeatedFinger { finger: f });
        }
    }
    if targets.iter().any(|t| t.iter().any(|v| !v.is_finite())) {
        return Err(PlannerError::NonFinite {
            what: "palm placement target",
        });
    }
    hand.check_configuration(q_start)?;
    Ok(())
}

/// The palm pose the iteration starts from: the weighted rigid fit of the tips at `q` (and
/// the palm origin) onto the targets (and a stand-off point above their centre, along the
/// grasp plane's normal toward `approach`, at the tips' mean height in front of the palm).
fn initial_palm_pose(
    hand: &Hand,
    fingers: &[usize],
    targets: &[Point3],
    approach: &Unit<Vector3>,
    q: &[f64],
    params: &PalmPlacementParams,
) -> Result<Isometry3, PlannerError> {
    let n = fingers.len();
    let mut src: Vec<Point3> = fingers
        .iter()
        .map(|&f| Ok(Point3::from(hand.fingertip_pose(f, q)?.translation.vector)))
        .collect::<Result<_, PlannerError>>()?;
    let h = src.iter().map(|p| p.z).sum::<f64>() / n as f64;
    let normal = plane_normal_toward(targets, approach);
    let centre = targets.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
    let palm_target = Point3::from(centre + normal.into_inner() * h);
    let mut dst: Vec<Point3> = targets.to_vec();
    dst.push(palm_target);
    let mut weights = vec![1.0; n];
    weights.push(params.stand_off_weight);
    src.push(Point3::origin());
    rigid_fit(&src, &dst, &weights).ok_or(PlannerError::NonFinite { what: "palm fit" })
}

/// The actuated DOFs of the used fingers, in finger order (mimic-coupled joints follow
/// their leaders).
fn used_dofs(hand: &Hand, fingers: &[usize]) -> Result<Vec<usize>, PlannerError> {
    let mut dofs: Vec<usize> = Vec::new();
    for &f in fingers {
        for &a in &hand.finger(f)?.actuated {
            let d = hand.actuated_joints()[a];
            if !dofs.contains(&d) {
                dofs.push(d);
            }
        }
    }
    Ok(dofs)
}

/// One round's linear system over `x = (v, ω, q_dofs)` (palm twist in `world`, then the
/// used DOFs): the fingertip rows, the palm's table row (all zero while it is inactive),
/// and the buffers of its solve, allocated once per placement.
struct PalmStep {
    dofs: Vec<usize>,
    /// Mid-range and range of each DOF (an unbounded one: its start value and 1).
    mid: Vec<f64>,
    range: Vec<f64>,
    /// The Jacobian `∂r/∂x` and the residual `r` (m).
    jm: DMatrix<f64>,
    r: DVector<f64>,
    /// DOFs locked at a limit for this round's step.
    locked: Vec<bool>,
    /// J with locked columns, its transpose, J Jᵀ + λ²I (its storage goes through the
    /// Cholesky factor and back), the step, the secondary task, and two solves'
    /// right-hand sides.
    ja: DMatrix<f64>,
    jat: DMatrix<f64>,
    jjt: DMatrix<f64>,
    dx: DVector<f64>,
    z: DVector<f64>,
    back: DVector<f64>,
    sol: DVector<f64>,
}

impl PalmStep {
    fn new(hand: &Hand, dofs: &[usize], q: &[f64], rows: usize) -> Self {
        let m = 6 + dofs.len();
        let (mid, range): (Vec<f64>, Vec<f64>) = dofs
            .iter()
            .map(|&d| {
                let l = hand.dof_joint(d).limits;
                if l.is_bounded() {
                    (0.5 * (l.lower + l.upper), (l.upper - l.lower).max(1e-9))
                } else {
                    (q[d], 1.0)
                }
            })
            .unzip();
        Self {
            dofs: dofs.to_vec(),
            mid,
            range,
            jm: DMatrix::zeros(rows, m),
            r: DVector::zeros(rows),
            locked: vec![false; dofs.len()],
            ja: DMatrix::zeros(rows, m),
            jat: DMatrix::zeros(m, rows),
            jjt: DMatrix::zeros(rows, rows),
            dx: DVector::zeros(m),
            z: DVector::zeros(m),
            back: DVector::zeros(m),
            sol: DVector::zeros(rows),
        }
    }

    /// The fingertip rows `e_k = target_k − T·p_k(q)` and their Jacobian; writes each
    /// finger's residual norm. Clears the table row.
    #[allow(clippy::too_many_arguments)]
    fn fingertip_rows(
        &mut self,
        hand: &Hand,
        fingers: &[usize],
        targets: &[Point3],
        pose: &Isometry3,
        kin: &FingertipKinematics,
        jac_a: &mut nalgebra::Matrix6xX<f64>,
        residuals: &mut [f64],
    ) -> Result<(), PlannerError> {
        self.jm.fill(0.0);
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        for (k, &f) in fingers.iter().enumerate() {
            let tip = pose * kin.tip_position(f);
            let e = targets[k] - tip;
            residuals[k] = e.norm();
            for i in 0..3 {
                self.r[3 * k + i] = e[i];
                self.jm[(3 * k + i, i)] = 1.0;
            }
            // ω × p = −[p]× ω (left perturbation of the palm pose in `world`).
            let sk = grasp_core::skew(&tip.coords);
            for i in 0..3 {
                for j in 0..3 {
                    self.jm[(3 * k + i, 3 + j)] = -sk[(i, j)];
                }
            }
            let finger = hand.finger(f)?;
            kin.actuated_jacobian(finger, f, jac_a);
            let jw = rot * jac_a.fixed_rows::<3>(0);
            for (c, &a) in finger.actuated.iter().enumerate() {
                let d = hand.actuated_joints()[a];
                let col = 6 + self.dofs.iter().position(|&x| x == d).unwrap_or(0);
                for i in 0..3 {
                    self.jm[(3 * k + i, col)] += jw[(i, c)];
                }
            }
        }
        self.r[3 * fingers.len()] = 0.0;
        Ok(())
    }

    /// The table row (row `3 n`): while the palm's lowest point is less than
    /// [`TABLE_CLEARANCE`] above `table_height`, the lift it needs and its Jacobian.
    fn table_row(
        &mut self,
        n: usize,
        table_height: f64,
        pose: &Isometry3,
        palm_bounds: &[hand_model::SweptSphereBound],
    ) {
        let Some((p, radius)) = palm_bounds
            .iter()
            .map(|b| b.placed(pose).lowest_along(&Vector3::z()))
            .min_by(|a, b| (a.0.z - a.1).total_cmp(&(b.0.z - b.1)))
        else {
            return;
        };
        let lift = table_height + TABLE_CLEARANCE - (p.z - radius);
        if lift > 0.0 {
            // d(p_z) = v_z + (ω × p)_z = v_z + ω_x p_y − ω_y p_x.
            self.r[3 * n] = lift;
            self.jm[(3 * n, 2)] = 1.0;
            self.jm[(3 * n, 3)] = p.y;
            self.jm[(3 * n, 4)] = -p.x;
        }
    }

    /// The step `dx` at `q`: damped least squares with a joint-centring secondary task in
    /// the null space, Δx = Jᵀ(JJᵀ + λ²I)⁻¹ r + (I − J⁺J) z, z = −k ∂/∂q Σ((q − q_mid)/range)².
    /// Joints at a limit whose step points outward are locked (their columns removed) and
    /// the step is solved again: a small active set. The products are nalgebra's, into the
    /// buffers.
    fn solve(&mut self, hand: &Hand, q: &[f64]) -> Result<(), PlannerError> {
        let (rows, m) = self.jm.shape();
        self.locked.fill(false);
        for _ in 0..=self.dofs.len() {
            self.ja.copy_from(&self.jm);
            for (c, l) in self.locked.iter().enumerate() {
                if *l {
                    self.ja.column_mut(6 + c).fill(0.0);
                }
            }
            self.ja.transpose_to(&mut self.jat);
            self.ja.mul_to(&self.jat, &mut self.jjt);
            for i in 0..rows {
                self.jjt[(i, i)] += 1e-6;
            }
            let Some(chol) =
                nalgebra::Cholesky::new(std::mem::replace(&mut self.jjt, DMatrix::zeros(0, 0)))
            else {
                return Err(PlannerError::NonFinite {
                    what: "palm placement Jacobian",
                });
            };
            self.sol.copy_from(&self.r);
            chol.solve_mut(&mut self.sol);
            self.jat.mul_to(&self.sol, &mut self.dx);
            self.z.fill(0.0);
            for (c, &d) in self.dofs.iter().enumerate() {
                if !self.locked[c] {
                    self.z[6 + c] = -(q[d] - self.mid[c]) / (self.range[c] * self.range[c]) * 0.5;
                }
            }
            self.ja.mul_to(&self.z, &mut self.sol);
            chol.solve_mut(&mut self.sol);
            self.jat.mul_to(&self.sol, &mut self.back);
            for i in 0..m {
                self.dx[i] += self.z[i] - self.back[i];
            }
            self.jjt = chol.unpack_dirty();
            let mut changed = false;
            for (c, &d) in self.dofs.iter().enumerate() {
                let l = hand.dof_joint(d).limits;
                let out = (q[d] <= l.lower + 1e-9 && self.dx[6 + c] < 0.0)
                    || (q[d] >= l.upper - 1e-9 && self.dx[6 + c] > 0.0);
                if out && !self.locked[c] {
                    self.locked[c] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        for (c, l) in self.locked.iter().enumerate() {
            if *l {
                self.dx[6 + c] = 0.0;
            }
        }
        Ok(())
    }

    /// Takes the step, capped at 2 cm and 0.2 rad for the palm and 0.2 rad per joint: the
    /// palm by a left perturbation in `world` (T ← (R_δ, v) · T), the joints clamped to
    /// their limits, mimic joints following.
    fn apply(&mut self, hand: &Hand, pose: &mut Isometry3, q: &mut [f64]) {
        let m = self.dx.len();
        let dx = &mut self.dx;
        let tn = dx.fixed_rows::<3>(0).norm();
        let wn = dx.fixed_rows::<3>(3).norm();
        let qn = dx.rows(6, m - 6).amax();
        let scale = 1.0f64
            .min(0.02 / tn.max(1e-300))
            .min(0.2 / wn.max(1e-300))
            .min(0.2 / qn.max(1e-300));
        *dx *= scale;
        let v = Vector3::new(dx[0], dx[1], dx[2]);
        let w = Vector3::new(dx[3], dx[4], dx[5]);
        let dr = UnitQuaternion::from_scaled_axis(w);
        *pose = Isometry3::from_parts(
            Translation3::from(dr * pose.translation.vector + v),
            dr * pose.rotation,
        );
        for (c, &d) in self.dofs.iter().enumerate() {
            let l = hand.dof_joint(d).limits;
            q[d] = (q[d] + dx[6 + c]).clamp(l.lower, l.upper);
        }
        hand.apply_mimic(q);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hand_model::HandOptions;

    #[test]
    fn rigid_fit_recovers_a_known_pose() {
        let truth = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, -0.5, 0.9));
        let src = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 2.0, 0.0),
            Point3::new(0.3, 0.1, 1.0),
        ];
        let dst: Vec<Point3> = src.iter().map(|p| truth * p).collect();
        let fit = rigid_fit(&src, &dst, &[1.0; 4]).unwrap();
        assert!((fit.translation.vector - truth.translation.vector).norm() < 1e-12);
        assert!(fit.rotation.angle_to(&truth.rotation) < 1e-12);
        assert!(rigid_fit(&src, &dst, &[0.0; 4]).is_none());
    }

    #[test]
    fn placement_reaches_targets_made_by_the_hand_itself() {
        let hand =
            Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
        let fingers: Vec<usize> = ["thumb", "index", "middle"]
            .iter()
            .map(|n| hand.finger_index(n).unwrap())
            .collect();
        // Targets: the tips of a flexed configuration, moved by a known palm pose.
        let mut q = hand.mid_configuration();
        for (k, name) in hand.joint_names().iter().enumerate() {
            if name.ends_with("_pip") {
                q[k] += 0.2;
            }
        }
        let palm = Isometry3::new(Vector3::new(0.4, 0.1, 0.3), Vector3::new(3.0, 0.2, 0.1));
        let targets: Vec<Point3> = fingers
            .iter()
            .map(|&f| palm * Point3::from(hand.fingertip_pose(f, &q).unwrap().translation.vector))
            .collect();
        let approach = Unit::new_normalize(palm.rotation * -Vector3::z());
        let fit = place_palm(
            &hand,
            &fingers,
            &targets,
            &approach,
            &hand.mid_configuration(),
            &PalmPlacementParams::default(),
        )
        .unwrap();
        assert!(fit.reachable, "residuals {:?}", fit.residuals);
        for (k, &f) in fingers.iter().enumerate() {
            let tip = fit.palm_pose
                * Point3::from(hand.fingertip_pose(f, &fit.q).unwrap().translation.vector);
            assert!((tip - targets[k]).norm() < 1e-4);
        }
        // The palm faces the targets from the approach side.
        let z_palm = fit.palm_pose.rotation * Vector3::z();
        assert!(z_palm.dot(&approach) < 0.0);
        // Far-away targets are reported unreachable, not an error.
        let far: Vec<Point3> = targets
            .iter()
            .enumerate()
            .map(|(k, t)| t + Vector3::x() * (k as f64))
            .collect();
        let bad = place_palm(
            &hand,
            &fingers,
            &far,
            &approach,
            &hand.mid_configuration(),
            &PalmPlacementParams::default(),
        )
        .unwrap();
        assert!(!bad.reachable);
    }

    /// The lowest point of the palm link's bounds (world z) at `pose`.
    fn palm_bottom(hand: &Hand, pose: &Isometry3) -> f64 {
        hand.shape_bounds(hand.palm_link())
            .iter()
            .map(|b| {
                let (p, r) = b.placed(pose).lowest_along(&Vector3::z());
                p.z - r
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A steep grasp low on a 9 cm sphere resting on the table (the layout that put the palm
    /// through the table): with the table set, the palm's lowest point stays above it and
    /// the fingertips still reach the targets.
    #[test]
    fn the_table_keeps_the_palm_above_it() {
        let hand =
            Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
        let fingers: Vec<usize> = ["thumb", "index", "little"]
            .iter()
            .map(|n| hand.finger_index(n).unwrap())
            .collect();
        let centre = Point3::new(0.0, 0.0, 0.045);
        let targets: Vec<Point3> = [(0.0f64, -0.35f64), (2.1, 0.9), (4.2, -0.5)]
            .iter()
            .map(|&(az, el)| {
                centre + Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * 0.045
            })
            .collect();
        let run = |table: Option<f64>| {
            place_palm(
                &hand,
                &fingers,
                &targets,
                &Vector3::z_axis(),
                &hand.mid_configuration(),
                &PalmPlacementParams {
                    table_height: table,
                    ..PalmPlacementParams::default()
                },
            )
            .unwrap()
        };
        let free = run(None);
        let tabled = run(Some(0.0));
        let (low_free, low_tabled) = (
            palm_bottom(&hand, &free.palm_pose),
            palm_bottom(&hand, &tabled.palm_pose),
        );
        assert!(
            low_free < 0.0,
            "this layout puts the free palm below z = 0: {low_free}"
        );
        assert!(low_tabled >= -1e-4, "{low_tabled}");
        assert!(tabled.reachable, "residuals {:?}", tabled.residuals);
        // No table: nothing changes from the default.
        let default = place_palm(
            &hand,
            &fingers,
            &targets,
            &Vector3::z_axis(),
            &hand.mid_configuration(),
            &PalmPlacementParams::default(),
        )
        .unwrap();
        assert_eq!(default.palm_pose, free.palm_pose);
    }
}
