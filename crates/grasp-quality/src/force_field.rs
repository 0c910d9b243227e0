//! The thesis' force-field grasp index (Sec. 3.4.2, eq. (3.2)): virtual forces on the
//! fingers' target points that vanish, tangentially, at a planar, equilateral grasp around
//! the centre of mass; the local planner moves each target along its tangential force.

use std::f64::consts::TAU;

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Point3, Unit, Vector3};

use crate::error::QualityError;
use crate::grasp_plane::{GEOMETRY_TOLERANCE, GraspPlane, check_point, check_vector, size_about};
use crate::kinematic_barrier::{KinematicBarrier, NoBarrier};

/// Gains and threshold of the force field, eq. (3.2). Defaults are the thesis' experiment
/// values (Sec. 3.4.2): `k_Π = k_cm = k_e = k_a = 1`, `σ_f = 0.002 N`.
///
/// Units as in the thesis, where every term is read as a force in N: `k_plane` and `k_cm`
/// multiply a length (N/m), `k_equilateral` an angle (N/rad), `k_area` a unit vector (N).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForceFieldParams {
    /// `k_Π` (N/m, default 1): pulls each contact onto the least-squares plane Π.
    pub k_plane: f64,
    /// `k_cm` (N/m, default 1): pulls Π onto the centre of mass. With `k_cm = 0` the grasp
    /// plane is free to move away from it to enlarge the polygon (Sec. 3.6).
    pub k_cm: f64,
    /// `k_e` (N/rad, default 1): spreads the fingers to equal angles `2π/n_f` about `c_m^Π`.
    pub k_equilateral: f64,
    /// `k_a` (N, default 1): pushes each contact away from `c_m^Π` (enlarges the polygon).
    pub k_area: f64,
    /// `σ_f` (N, default 0.002): the grasp is at rest (a local optimum) when every
    /// tangential force `‖f'_i‖ ≤ σ_f`.
    pub sigma_f: f64,
    /// Saturation of each contour point's total barrier magnitude (N, default 1000, ≫ the
    /// other terms, which are O(1) N with the default gains). Not in the thesis: it keeps
    /// the forces finite when a [`KinematicBarrier`] reports an unreachable (`+∞`) point,
    /// which then pushes the finger away with this dominant magnitude.
    pub barrier_saturation: f64,
}

impl Default for ForceFieldParams {
    fn default() -> Self {
        Self {
            k_plane: 1.0,
            k_cm: 1.0,
            k_equilateral: 1.0,
            k_area: 1.0,
            sigma_f: 0.002,
            barrier_saturation: 1e3,
        }
    }
}

impl ForceFieldParams {
    /// Checks that the gains and `σ_f` are finite and `≥ 0` and `barrier_saturation` is
    /// finite and `> 0`.
    pub fn validate(&self) -> Result<(), QualityError> {
        for (name, value) in [
            ("k_plane", self.k_plane),
            ("k_cm", self.k_cm),
            ("k_equilateral", self.k_equilateral),
            ("k_area", self.k_area),
            ("sigma_f", self.sigma_f),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(QualityError::InvalidParameter {
                    name,
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        if !self.barrier_saturation.is_finite() || self.barrier_saturation <= 0.0 {
            return Err(QualityError::InvalidParameter {
                name: "barrier_saturation",
                value: self.barrier_saturation,
                expected: "finite and > 0",
            });
        }
        Ok(())
    }
}

/// A contour point of a finger (Fig. 3.9): a neighbour of its current target on the
/// discretised surface, with its outward unit normal (frame of the input, m).
pub type ContourPoint = (Point3, Unit<Vector3>);

/// What the force field is evaluated on. All geometry in one frame (normally `object` or
/// `world`), metres; normals are outward unit surface normals `v_i`.
///
/// The fingers must be listed **in their order around the grasp polygon** (either
/// direction): finger `i`'s equilateral term looks at finger `i + 1` (wrapping).
#[derive(Debug, Clone, Copy)]
pub struct ForceFieldInput<'a> {
    /// The current contact (target) points `p_i`, `n_f ≥ 3` of them.
    pub positions: &'a [Point3],
    /// The outward unit surface normals `v_i` at the contacts (same length).
    pub normals: &'a [Unit<Vector3>],
    /// The surface's centre of mass `c_m`.
    pub center_of_mass: Point3,
    /// For each finger, its contour: the neighbour points of its target (Fig. 3.9) where
    /// the barrier `f_b` is evaluated. Either empty (no barrier term at all) or one slice
    /// per finger (a finger's slice may be empty). Contour points coinciding with the
    /// finger's own point are skipped (the direction from them is undefined).
    pub contours: &'a [&'a [ContourPoint]],
}

/// The five terms of eq. (3.2) acting on one finger (N, frame of the input).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceComponents {
    /// `f_Πi = k_Π (p_i^Π − p_i)`: toward the grasp plane.
    pub plane: Vector3,
    /// `f_cm = k_cm (c_m − c_m^Π)`: the plane toward the centre of mass, the same for all
    /// fingers.
    pub center_of_mass: Vector3,
    /// `f_ei = k_e (θ_i − 2π/n_f) t_i`: toward equal angles.
    pub equilateral: Vector3,
    /// `f_ai = k_a (p_i^Π − c_m^Π)/‖p_i^Π − c_m^Π‖`: away from the projected centre of mass.
    pub area: Vector3,
    /// `f_bi = Σ_k b_k (p_i − p_k)/‖p_i − p_k‖` over the contour points `p_k`, `b_k` their
    /// total (saturated) barrier magnitude: away from hard-to-reach neighbours.
    pub barrier: Vector3,
}

impl ForceComponents {
    /// The total force `f_i`, eq. (3.2).
    pub fn total(&self) -> Vector3 {
        self.plane + self.center_of_mass + self.equilateral + self.area + self.barrier
    }
}

/// The force field's result, a caller-owned buffer reused across evaluations (it only
/// allocates when the number of fingers grows). Vectors are indexed by finger; forces in N,
/// frame of the input.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceFieldOutput {
    /// The total forces `f_i` of eq. (3.2).
    pub forces: Vec<Vector3>,
    /// The tangential parts `f'_i = f_i − (f_iᵀ v_i) v_i`: the planner moves target `i` to
    /// the neighbour this points at when `‖f'_i‖ > σ_f` (Fig. 3.9).
    pub tangential: Vec<Vector3>,
    /// The five terms of each `f_i`.
    pub components: Vec<ForceComponents>,
    /// The angles `θ_i ∈ [0, 2π)` (rad) from `p_i^Π − c_m^Π` to `p_{i+1}^Π − c_m^Π`,
    /// counter-clockwise about the plane normal. They sum to `2π` when the ordered polygon
    /// winds once around `c_m^Π` (a convex ordered layout around it).
    pub angles: Vec<f64>,
    /// The projections `p_i^Π` of the contacts on Π.
    pub projections: Vec<Point3>,
    /// `c_m^Π`, the projection of the centre of mass on Π.
    pub center_of_mass_projection: Point3,
    /// The least-squares grasp plane Π (see [`GraspPlane::fit`] for its orientation).
    pub plane: GraspPlane,
}

impl ForceFieldOutput {
    /// An output buffer sized for `n` fingers.
    pub fn with_fingers(n: usize) -> Self {
        let mut out = Self::default();
        out.resize(n);
        out
    }

    /// The number of fingers the buffer currently holds.
    pub fn len(&self) -> usize {
        self.forces.len()
    }

    /// Whether the buffer holds no finger.
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    fn resize(&mut self, n: usize) {
        self.forces.resize(n, Vector3::zeros());
        self.tangential.resize(n, Vector3::zeros());
        self.components.resize(n, ForceComponents::default());
        self.angles.resize(n, 0.0);
        self.projections.resize(n, Point3::origin());
    }
}

/// Scalar summary of a force-field evaluation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceFieldInfo {
    /// `max_i ‖f'_i‖` (N): the largest tangential force.
    pub residual: f64,
    /// `Σ_i ‖f'_i‖` (N).
    pub total_tangential: f64,
    /// `residual ≤ σ_f`: the configuration is a rest point (local optimum) of the planner.
    pub at_rest: bool,
    /// How many contour points the barrier was evaluated at.
    pub barrier_evaluations: usize,
    /// How many of them reported a total magnitude above `barrier_saturation` (including
    /// unreachable, `+∞`, points) and were saturated.
    pub saturated_barriers: usize,
}

/// Evaluates the force field of eq. (3.2) on `input` into the caller's `out` buffer
/// (allocation-free once `out` holds `n_f` fingers), with the user's kinematic `barrier`
/// (use [`NoBarrier`] for none).
///
/// With Π the least-squares plane of the contacts ([`GraspPlane::fit`], normal `n`),
/// `p_i^Π` and `c_m^Π` the projections on Π of the contacts and of the centre of mass,
/// `u_i = (p_i^Π − c_m^Π)/‖p_i^Π − c_m^Π‖`, and `j = i + 1` (wrapping):
///
/// ```text
/// f_i  = f_Πi + f_cm + f_ei + f_ai + f_bi                              (3.2)
/// f_Πi = k_Π (p_i^Π − p_i)          f_cm = k_cm (c_m − c_m^Π)
/// f_ei = k_e (θ_i − 2π/n_f) t_i     f_ai = k_a u_i
/// f_bi = Σ_k min(b_k, b_sat) (p_i − p_k)/‖p_i − p_k‖,   b_k = (f_j + f_s + f_c)(p_k)
/// f'_i = f_i − (f_iᵀ v_i) v_i
/// ```
///
/// * `θ_i ∈ [0, 2π)` is the angle from `u_i` to `u_j` measured counter-clockwise about `n`;
///   since `n` orients the fingers counter-clockwise, the `θ_i` sum to `2π` for an ordered
///   layout winding once around `c_m^Π`.
/// * `t_i = n × u_i` is the unit tangent in Π normal to `c_m^Π − p_i^Π` on the side of the
///   next finger: it points toward `p_j^Π` whenever `θ_i < π` (always the case near the
///   equilateral layout for `n_f ≥ 3`). Beyond `π` the thesis' "pointing toward `p_j^Π`"
///   would flip the sign and make the gap grow; this keeps the counter-clockwise tangent,
///   so a too-large gap always shrinks.
/// * `f_bi` sums over finger `i`'s contour ([`ForceFieldInput::contours`]); each contour
///   point pushes the finger away from itself with its barrier magnitude.
///
/// # Errors
/// [`QualityError::InvalidParameter`] for bad `params`; [`QualityError::TooFewContacts`]
/// for `n_f < 3` (two contacts have no least-squares plane); [`QualityError::LengthMismatch`]
/// for normals or contours of the wrong length; [`QualityError::NonFinite`] for a
/// non-finite input; [`QualityError::CoincidentContacts`] and [`QualityError::Degenerate`]
/// (collinear contacts, no unique least-squares plane) from the plane fit; [`QualityError::ContactAtCenterOfMass`] when a
/// contact projects onto `c_m^Π`; [`QualityError::InvalidBarrier`] when the barrier
/// returns NaN or a negative magnitude. On error `out` holds unspecified values.
pub fn evaluate_force_field<B: KinematicBarrier + ?Sized>(
    params: &ForceFieldParams,
    input: &ForceFieldInput<'_>,
    barrier: &B,
    out: &mut ForceFieldOutput,
) -> Result<ForceFieldInfo, QualityError> {
    params.validate()?;
    let positions = input.positions;
    let n = positions.len();
    if n < 3 {
        return Err(QualityError::TooFewContacts {
            found: n,
            min: 3,
            why: "the force field needs a least-squares grasp plane",
        });
    }
    if input.normals.len() != n {
        return Err(QualityError::LengthMismatch {
            what: "normals",
            expected: n,
            found: input.normals.len(),
        });
    }
    if !input.contours.is_empty() && input.contours.len() != n {
        return Err(QualityError::LengthMismatch {
            what: "contours (empty or one per finger)",
            expected: n,
            found: input.contours.len(),
        });
    }
    for (i, v) in input.normals.iter().enumerate() {
        check_vector("contact normal", i, v)?;
    }
    check_point("center of mass", 0, &input.center_of_mass)?;
    for (i, contour) in input.contours.iter().enumerate() {
        for (q, v) in contour.iter() {
            check_point("contour point of finger", i, q)?;
            check_vector("contour normal of finger", i, v)?;
        }
    }

    let plane = GraspPlane::fit(positions)?;
    let size = size_about(positions, &plane.point);
    let tol = GEOMETRY_TOLERANCE * size;
    let normal = plane.normal.into_inner();
    let cm = input.center_of_mass;
    let cm_proj = plane.project(&cm);
    let f_cm = (cm - cm_proj) * params.k_cm;

    out.resize(n);
    out.plane = plane;
    out.center_of_mass_projection = cm_proj;
    for (i, p) in positions.iter().enumerate() {
        out.projections[i] = plane.project(p);
    }

    // Unit radial directions u_i, stored temporarily in `area` (scaled below).
    for i in 0..n {
        let r = out.projections[i] - cm_proj;
        let len = r.norm();
        if len <= tol {
            return Err(QualityError::ContactAtCenterOfMass { finger: i });
        }
        out.components[i].area = r / len;
    }

    let target = TAU / n as f64;
    let mut info = ForceFieldInfo {
        residual: 0.0,
        total_tangential: 0.0,
        at_rest: false,
        barrier_evaluations: 0,
        saturated_barriers: 0,
    };
    // `components[0].area` is overwritten in the first iteration: keep u_0 for the last.
    let u_first = out.components[0].area;
    for (i, p_i) in positions.iter().enumerate() {
        let u_i = out.components[i].area;
        let u_j = if i + 1 == n {
            u_first
        } else {
            out.components[i + 1].area
        };
        let mut theta = normal.dot(&u_i.cross(&u_j)).atan2(u_i.dot(&u_j));
        if theta < 0.0 {
            theta += TAU;
        }
        out.angles[i] = theta;
        let tangent = normal.cross(&u_i);

        let mut f_b = Vector3::zeros();
        if let Some(contour) = input.contours.get(i) {
            for (k, (q, v)) in contour.iter().enumerate() {
                let d = p_i - q;
                let dist = d.norm();
                if dist <= tol {
                    continue;
                }
                let mut b = barrier.barrier(i, q, v).total(i, k)?;
                info.barrier_evaluations += 1;
                if b > params.barrier_saturation {
                    b = params.barrier_saturation;
                    info.saturated_barriers += 1;
                }
                f_b += d * (b / dist);
            }
        }

        let c = ForceComponents {
            plane: (out.projections[i] - p_i) * params.k_plane,
            center_of_mass: f_cm,
            equilateral: tangent * (params.k_equilateral * (theta - target)),
            area: u_i * params.k_area,
            barrier: f_b,
        };
        let f = c.total();
        let v = input.normals[i].into_inner();
        let ft = f - v * f.dot(&v);
        let ft_norm = ft.norm();
        out.components[i] = c;
        out.forces[i] = f;
        out.tangential[i] = ft;
        info.residual = info.residual.max(ft_norm);
        info.total_tangential += ft_norm;
    }
    // The tangential parts are finite for finite inputs; guard the invariant anyway.
    if !info.total_tangential.is_finite() {
        return Err(QualityError::Degenerate {
            reason: ("the force field is not finite (inputs too large)").into(),
        });
    }
    info.at_rest = info.residual <= params.sigma_f;
    Ok(info)
}

/// The force field as a swappable [`GraspQualityIndex`] (Sec. 3.4: "any index … can
/// replace the proposed one"): the value is `−Σ_i ‖f'_i‖` (N) without barriers — larger
/// is better, `0` exactly at a rest point of the field, negative elsewhere.
///
/// The query's contacts are taken as the fingers, in order around the polygon (see
/// [`ForceFieldInput`]); their contact models are ignored. Each call allocates its
/// buffers; a planner's inner loop should call [`evaluate_force_field`] with a reused
/// [`ForceFieldOutput`] instead.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceFieldIndex {
    /// The gains (`σ_f` and the barrier saturation are not used by the value).
    pub params: ForceFieldParams,
}

impl GraspQualityIndex for ForceFieldIndex {
    fn name(&self) -> &str {
        "force_field"
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let positions: Vec<Point3> = query.contacts.iter().map(|c| c.position).collect();
        let normals: Vec<Unit<Vector3>> = query.contacts.iter().map(|c| c.normal).collect();
        let input = ForceFieldInput {
            positions: &positions,
            normals: &normals,
            center_of_mass: query.center_of_mass,
            contours: &[],
        };
        let mut out = ForceFieldOutput::with_fingers(positions.len());
        evaluate_force_field(&self.params, &input, &NoBarrier, &mut out)
            .map(|info| -info.total_tangential)
            .map_err(|e| match e {
                QualityError::Core(c) => c,
                other => CoreError::QualityUndefined {
                    index: self.name().into(),
                    reason: other.to_string(),
                },
            })
    }
}
