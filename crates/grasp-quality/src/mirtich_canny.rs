//! The discretised Mirtich–Canny index for three fingers (thesis App. A.2): the coplanarity
//! error index CEI, the equilateral-equiangular grasp index EEGI, and the circumscribing
//! prism (the outer triangle of the lines through the contacts perpendicular to the normals)
//! as the objective.

use grasp_core::{CoreError, GraspQualityIndex, GraspQuery, Point3, Unit, Vector3};

use crate::error::QualityError;
use crate::grasp_plane::{GEOMETRY_TOLERANCE, GraspPlane, check_vector, size_about};

/// Thresholds of the discretised Mirtich–Canny index (App. A.2); defaults are the thesis'
/// experiment values `Φ_CEI = 15°`, `Φ_EEGI = 10°`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MirtichCannyParams {
    /// `Φ_CEI` (degrees, default 15, admissible `[0, 90]`): grasps with `CEI > Φ_CEI` are
    /// discarded.
    pub phi_cei_deg: f64,
    /// `Φ_EEGI` (degrees, default 10, admissible `[0, 40)`): grasps with `EEGI > Φ_EEGI`
    /// are discarded. Below 40° every grasp that passes has a bounded outer triangle (two
    /// of its lines are parallel only if some `φ_j` is 0° or 180°, which needs
    /// `EEGI ≥ 40°`), so an admissible grasp always has a prism area.
    pub phi_eegi_deg: f64,
}

impl Default for MirtichCannyParams {
    fn default() -> Self {
        Self {
            phi_cei_deg: 15.0,
            phi_eegi_deg: 10.0,
        }
    }
}

impl MirtichCannyParams {
    /// Checks `Φ_CEI ∈ [0, 90]` and `Φ_EEGI ∈ [0, 40)` (degrees).
    pub fn validate(&self) -> Result<(), QualityError> {
        if !(0.0..=90.0).contains(&self.phi_cei_deg) {
            return Err(QualityError::InvalidParameter {
                name: "phi_cei_deg",
                value: self.phi_cei_deg,
                expected: "in [0, 90] degrees",
            });
        }
        if !(0.0..40.0).contains(&self.phi_eegi_deg) {
            return Err(QualityError::InvalidParameter {
                name: "phi_eegi_deg",
                value: self.phi_eegi_deg,
                expected: "in [0, 40) degrees",
            });
        }
        Ok(())
    }
}

/// The discretised Mirtich–Canny evaluation of a three-finger grasp (App. A.2). Angles in
/// degrees, the area in m², the plane in the frame of the contacts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MirtichCannyEvaluation {
    /// `CEI = (1/3) Σ |ϑ_j − 90°|` (deg), the coplanarity error.
    pub cei_deg: f64,
    /// `EEGI = (1/3) Σ |φ_j − 120°|` (deg), the equiangularity error.
    pub eegi_deg: f64,
    /// `ϑ_j ∈ [0°, 180°]`, the angle between normal `j` and the grip-plane normal.
    pub normal_plane_angles_deg: [f64; 3],
    /// `φ_j ∈ [0°, 360°)`, the angle from projected normal `j` to projected normal `j + 1`
    /// (wrapping), counter-clockwise about the grip-plane normal (see
    /// [`evaluate_mirtich_canny`]).
    pub projected_normal_angles_deg: [f64; 3],
    /// The area (m²) of the outer triangle — the cross-section of the circumscribing prism
    /// — or `None` when two of its lines are parallel (no bounded triangle).
    pub prism_area: Option<f64>,
    /// `CEI ≤ Φ_CEI` and `EEGI ≤ Φ_EEGI` (which, for `Φ_EEGI < 40°`, implies a bounded
    /// prism).
    pub admissible: bool,
    /// The grip plane through the three contacts (oriented so that they run
    /// counter-clockwise about its normal, see [`GraspPlane::fit`]).
    pub grip_plane: GraspPlane,
}

impl MirtichCannyEvaluation {
    /// The scalar of [`MirtichCannyIndex`]: the prism area (m², ≥ 0) when admissible;
    /// otherwise `−(max(0, CEI − Φ_CEI) + max(0, EEGI − Φ_EEGI))` (degrees, < 0), the
    /// total excess over the thresholds, so that every admissible grasp beats every
    /// discarded one and, among discarded ones, a hill-climber is led toward admissibility.
    pub fn value(&self, params: &MirtichCannyParams) -> f64 {
        match (self.admissible, self.prism_area) {
            (true, Some(area)) => area,
            _ => {
                let excess = (self.cei_deg - params.phi_cei_deg).max(0.0)
                    + (self.eegi_deg - params.phi_eegi_deg).max(0.0);
                // An inadmissible grasp exceeds a threshold; keep the value strictly negative.
                -excess.max(f64::MIN_POSITIVE)
            }
        }
    }
}

/// The discretised Mirtich–Canny index of three contacts `positions` with outward unit
/// normals `normals` (App. A.2; Mirtich & Canny 1994).
///
/// * The grip plane is the plane through the three contacts, oriented so that they run
///   counter-clockwise about its normal `n` ([`GraspPlane::fit`]).
/// * `ϑ_j = ∠(v_j, n) ∈ [0°, 180°]`; `CEI = (1/3) Σ |ϑ_j − 90°|` (0 when every normal lies
///   in the grip plane; the sign of `n` does not matter).
/// * `m_j` = the normal `v_j` projected on the grip plane, normalised; `φ_j ∈ [0°, 360°)` the
///   angle from `m_j` to `m_{j+1}` counter-clockwise about `n` (contacts in the given order,
///   wrapping). On a convex object the outward normals turn with the contacts, so the `φ_j`
///   sum to 360° and `EEGI = (1/3) Σ |φ_j − 120°|` is 0 for normals 120° apart. The result
///   does not depend on the order of the contacts (reversing it flips `n` and maps the
///   `φ_j` onto themselves).
/// * The prism: the lines `L_j = {x ∈ plane : m_jᵀ(x − p_j) = 0}` through each contact
///   perpendicular to its projected normal form the outer triangle; its area is the
///   objective. When two lines are parallel (`|m_a × m_b| ≤ 1e-9`, e.g. two opposed
///   normals) the triangle is unbounded or undefined and the area is `None`.
///
/// # Errors
/// [`QualityError::TooFewContacts`] / [`QualityError::LengthMismatch`] unless exactly three
/// contacts and three normals; [`QualityError::NonFinite`], [`QualityError::CoincidentContacts`],
/// [`QualityError::Degenerate`] (collinear contacts); [`QualityError::ProjectedNormalUndefined`]
/// when a normal is perpendicular to the grip plane (then `CEI ≥ 30°` anyway);
/// [`QualityError::InvalidParameter`] for bad thresholds.
///
/// ```
/// use grasp_core::{Point3, Unit, Vector3};
/// use grasp_quality::{evaluate_mirtich_canny, MirtichCannyParams};
///
/// // Three contacts on a circle of radius r, 120° apart, radial normals: the ideal grasp.
/// let r = 0.05;
/// let (p, v): (Vec<Point3>, Vec<Unit<Vector3>>) = (0..3)
///     .map(|j| {
///         let a = std::f64::consts::FRAC_PI_2 + j as f64 * 2.0 * std::f64::consts::PI / 3.0;
///         let d = Vector3::new(a.cos(), a.sin(), 0.0);
///         (Point3::from(d * r), Unit::new_normalize(d))
///     })
///     .unzip();
/// let e = evaluate_mirtich_canny(&MirtichCannyParams::default(), &p, &v).unwrap();
/// assert!(e.cei_deg < 1e-12 && e.eegi_deg < 1e-12 && e.admissible);
/// // The outer triangle has inradius r: area 3√3 r².
/// assert!((e.prism_area.unwrap() - 3.0 * 3f64.sqrt() * r * r).abs() < 1e-15);
/// ```
pub fn evaluate_mirtich_canny(
    params: &MirtichCannyParams,
    positions: &[Point3],
    normals: &[Unit<Vector3>],
) -> Result<MirtichCannyEvaluation, QualityError> {
    params.validate()?;
    if positions.len() < 3 {
        return Err(QualityError::TooFewContacts {
            found: positions.len(),
            min: 3,
            why: "the Mirtich-Canny index is defined for three contacts",
        });
    }
    if positions.len() != 3 {
        return Err(QualityError::LengthMismatch {
            what: "contacts (the Mirtich-Canny index takes exactly three)",
            expected: 3,
            found: positions.len(),
        });
    }
    if normals.len() != 3 {
        return Err(QualityError::LengthMismatch {
            what: "normals",
            expected: 3,
            found: normals.len(),
        });
    }
    for (j, v) in normals.iter().enumerate() {
        check_vector("contact normal", j, v)?;
    }
    let plane = GraspPlane::fit(positions)?;
    let n = plane.normal.into_inner();

    let mut theta = [0.0; 3];
    let mut m = [Vector3::zeros(); 3];
    for j in 0..3 {
        let v = normals[j].into_inner();
        theta[j] = v.cross(&n).norm().atan2(v.dot(&n)).to_degrees();
        let proj = v - n * v.dot(&n);
        let len = proj.norm();
        if len <= GEOMETRY_TOLERANCE {
            return Err(QualityError::ProjectedNormalUndefined { contact: j });
        }
        m[j] = proj / len;
    }
    let mut phi = [0.0; 3];
    for j in 0..3 {
        let (a, b) = (m[j], m[(j + 1) % 3]);
        let mut angle = n.dot(&a.cross(&b)).atan2(a.dot(&b)).to_degrees();
        if angle < 0.0 {
            angle += 360.0;
        }
        // atan2 of a vanishing negative sine can round to exactly 360 after the shift.
        if angle >= 360.0 {
            angle -= 360.0;
        }
        phi[j] = angle;
    }
    let cei = theta.iter().map(|t| (t - 90.0).abs()).sum::<f64>() / 3.0;
    let eegi = phi.iter().map(|f| (f - 120.0).abs()).sum::<f64>() / 3.0;

    let size = size_about(positions, &plane.point);
    let prism_area = outer_triangle_area(&plane, positions, &m, size);
    let admissible =
        cei <= params.phi_cei_deg && eegi <= params.phi_eegi_deg && prism_area.is_some();
    Ok(MirtichCannyEvaluation {
        cei_deg: cei,
        eegi_deg: eegi,
        normal_plane_angles_deg: theta,
        projected_normal_angles_deg: phi,
        prism_area,
        admissible,
        grip_plane: plane,
    })
}

/// Area of the triangle bounded by the lines through `p[j]` perpendicular to `m[j]` (all in
/// the plane), `None` if two lines are parallel.
fn outer_triangle_area(
    plane: &GraspPlane,
    p: &[Point3],
    m: &[Vector3; 3],
    size: f64,
) -> Option<f64> {
    // In-plane orthonormal basis (e1, e2) with e1 × e2 = n, coordinates about plane.point.
    let n = plane.normal.into_inner();
    let e1 = m[0];
    let e2 = n.cross(&e1);
    let to2 = |v: &Vector3| (v.dot(&e1), v.dot(&e2));
    let line = |j: usize| {
        let (a, b) = to2(&m[j]);
        let (x, y) = to2(&(p[j] - plane.point));
        (a, b, a * x + b * y)
    };
    let lines = [line(0), line(1), line(2)];
    let meet = |i: usize, k: usize| {
        let (a1, b1, c1) = lines[i];
        let (a2, b2, c2) = lines[k];
        let det = a1 * b2 - a2 * b1;
        if det.abs() <= 1e-9 {
            return None;
        }
        Some(((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det))
    };
    let v01 = meet(0, 1)?;
    let v12 = meet(1, 2)?;
    let v20 = meet(2, 0)?;
    let area = 0.5 * ((v12.0 - v01.0) * (v20.1 - v01.1) - (v12.1 - v01.1) * (v20.0 - v01.0)).abs();
    // Snap round-off of concurrent lines to an exact zero area.
    if area <= GEOMETRY_TOLERANCE * size * size {
        Some(0.0)
    } else {
        Some(area)
    }
}

/// The discretised Mirtich–Canny index as a swappable [`GraspQualityIndex`]: the value is
/// [`MirtichCannyEvaluation::value`] — the prism area (m²) for an admissible grasp, the
/// negated excess over the thresholds (degrees) for a discarded one. Needs exactly three
/// contacts (their contact models are ignored).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MirtichCannyIndex {
    /// The thresholds.
    pub params: MirtichCannyParams,
}

impl GraspQualityIndex for MirtichCannyIndex {
    fn name(&self) -> &str {
        "mirtich_canny"
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        let undefined = |e: QualityError| match e {
            QualityError::Core(c) => c,
            other => CoreError::QualityUndefined {
                index: "mirtich_canny".into(),
                reason: other.to_string(),
            },
        };
        if query.contacts.len() != 3 {
            return Err(undefined(QualityError::LengthMismatch {
                what: "contacts (the Mirtich-Canny index takes exactly three)",
                expected: 3,
                found: query.contacts.len(),
            }));
        }
        let positions = [0, 1, 2].map(|j| query.contacts[j].position);
        let normals = [0, 1, 2].map(|j| query.contacts[j].normal);
        evaluate_mirtich_canny(&self.params, &positions, &normals)
            .map(|e| e.value(&self.params))
            .map_err(undefined)
    }
}
