//! The grasp matrix G (Li & Sastry 1988; thesis Sec. 3.6) and the primitive wrenches of the
//! linearised friction cones (Ferrari & Canny 1992), in 3-D (6 rows) or planar (3 rows).
//!
//! Frames and units: contact positions, normals and the centre are in one frame (usually
//! `object`); normals point **out of** the object and a finger pushes along −normal. A wrench
//! column is `[f; s·(p − c) × f]` with `f` a force direction (N per unit contact force) and
//! the torque about the centre `c` multiplied by the **torque scale** `s` (1/m, default 1/ρ,
//! [`GraspGeometry::new`]), so every row is in newtons. Planar grasps use
//! `(f·e₁, f·e₂, s·((p − c) × f)·k)` in the grasp plane with unit normal `k` — see
//! [`PlanarFrame`].

use grasp_core::{Contact, ContactModel, Point3, Unit, Vector3};
use nalgebra::DMatrix;

use crate::convex_hull::MAX_DIM;
use crate::error::QualityError;

/// Default number of edges of the linearised friction cone (m = 8).
pub const DEFAULT_CONE_EDGES: usize = 8;

/// The grasp plane of a planar grasp: unit normal `k` and the in-plane orthonormal basis
/// `(e₁, e₂)` with `e₁ × e₂ = k`.
///
/// The basis is `e₁ = normalise(a × k)`, `a` the world axis least aligned with `k` (the rule of
/// [`Contact::tangents`]), `e₂ = k × e₁`. Any other in-plane basis differs by a rotation about
/// `k`, which rotates the force rows and leaves every singular value, hull distance and
/// volume unchanged, so the choice does not affect any index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarFrame {
    /// Unit normal `k` of the grasp plane; planar torques are about `k`.
    pub normal: Unit<Vector3>,
    /// First in-plane axis.
    pub e1: Unit<Vector3>,
    /// Second in-plane axis, `k × e₁`.
    pub e2: Unit<Vector3>,
}

impl PlanarFrame {
    /// The frame of the plane with normal `normal` (any length > 0). Errors on a zero or
    /// non-finite normal (field `plane_normal`).
    pub fn new(normal: Vector3) -> Result<Self, QualityError> {
        let bad = || QualityError::InvalidInput {
            field: "plane_normal".into(),
            reason: "must be a finite non-zero vector".into(),
        };
        if !normal.iter().all(|x| x.is_finite()) {
            return Err(bad());
        }
        let k = Unit::try_new(normal, 1e-12).ok_or_else(bad)?;
        let c = Contact::new(Point3::origin(), k.into_inner(), ContactModel::Frictionless)?;
        let (e1, e2) = c.tangents();
        Ok(Self { normal: k, e1, e2 })
    }
}

/// How wrenches are formed: torque reference, torque scale and (optionally) the grasp plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspGeometry {
    /// Torque reference point, normally the object's centre of mass (m, contacts' frame).
    pub center: Point3,
    /// Multiplies every torque (1/m); GraspIt!'s convention is 1/ρ.
    pub torque_scale: f64,
    /// `Some` for a planar grasp (3-D wrench space `(f_x, f_y, τ_z)`), `None` for 3-D (6-D).
    pub plane: Option<PlanarFrame>,
}

impl GraspGeometry {
    /// The geometry of docs/conventions.md, File contracts: `torque_scale` if given, else 1/ρ with ρ =
    /// `object_radius` if given, else the largest distance from `center` to a contact
    /// (GraspIt!'s convention; 1 when every contact sits at the centre, where every torque
    /// vanishes whatever the scale). Errors on non-finite or non-positive values.
    pub fn new(
        contacts: &[Contact],
        center: Point3,
        object_radius: Option<f64>,
        torque_scale: Option<f64>,
        plane: Option<PlanarFrame>,
    ) -> Result<Self, QualityError> {
        if !center.iter().all(|x| x.is_finite()) {
            return Err(QualityError::InvalidInput {
                field: "center".into(),
                reason: "must be finite".into(),
            });
        }
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(QualityError::InvalidInput {
                    field: field.into(),
                    reason: format!("must be finite and > 0, got {v}"),
                })
            }
        };
        let scale = if let Some(s) = torque_scale {
            positive("torque_scale", s)?
        } else {
            let rho = match object_radius {
                Some(r) => positive("object_radius", r)?,
                None => contacts
                    .iter()
                    .map(|c| (c.position - center).norm())
                    .fold(0.0, f64::max),
            };
            if rho.is_finite() && rho > 0.0 {
                1.0 / rho
            } else {
                // Every contact at the centre: every torque is zero, any scale gives the
                // same wrenches; take 1.
                1.0
            }
        };
        Ok(Self {
            center,
            torque_scale: scale,
            plane,
        })
    }

    /// Wrench-space dimension: 3 (planar) or 6.
    pub fn dim(&self) -> usize {
        if self.plane.is_some() { 3 } else { 6 }
    }

    /// The scaled wrench of a unit-magnitude force direction `f` at `p` plus a pure torque
    /// `m` (N·m per unit contact force), packed in the first [`Self::dim`] entries.
    pub fn wrench(&self, p: &Point3, f: &Vector3, m: &Vector3) -> [f64; MAX_DIM] {
        let tau = ((p - self.center).cross(f) + m) * self.torque_scale;
        match &self.plane {
            None => [f.x, f.y, f.z, tau.x, tau.y, tau.z],
            Some(pl) => [
                f.dot(&pl.e1),
                f.dot(&pl.e2),
                tau.dot(&pl.normal),
                0.0,
                0.0,
                0.0,
            ],
        }
    }

    /// The contact normal used for wrenches: the normal itself in 3-D; in a planar grasp its
    /// projection on the plane, normalised (errors when the normal is perpendicular to it).
    pub fn effective_normal(&self, c: &Contact, index: usize) -> Result<Vector3, QualityError> {
        let n = c.normal.into_inner();
        match &self.plane {
            None => Ok(n),
            Some(pl) => {
                let k = pl.normal.into_inner();
                let np = n - k * n.dot(&k);
                let len = np.norm();
                if len < 1e-9 {
                    return Err(QualityError::InvalidInput {
                        field: format!("contacts[{index}].normal"),
                        reason: "is perpendicular to the grasp plane (planar grasp)".into(),
                    });
                }
                Ok(np / len)
            }
        }
    }

    /// Contact tangents used for wrenches: `(t₁, t₂)` of [`Contact::tangents`] in 3-D; in a
    /// planar grasp the single in-plane tangent `k × n` (second entry `None`).
    fn tangents(&self, c: &Contact, n: &Vector3) -> (Vector3, Option<Vector3>) {
        match &self.plane {
            None => {
                let (t1, t2) = c.tangents();
                (t1.into_inner(), Some(t2.into_inner()))
            }
            Some(pl) => (pl.normal.cross(n), None),
        }
    }
}

/// Appends the grasp-matrix columns of Li & Sastry in the contact basis (unit columns):
/// frictionless `−n`; hard finger `−n, t₁, t₂` (planar: `−n` and the in-plane tangent);
/// soft finger additionally the torsion column `[0; γ·n]` — the normal moment a unit normal
/// force can sustain, γ = `torsional` (m) — which has no planar component. `model_override`
/// replaces each contact's own model when `Some`.
pub fn basis_columns(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    out: &mut Vec<[f64; MAX_DIM]>,
) -> Result<(), QualityError> {
    out.clear();
    let zero = Vector3::zeros();
    for (i, c) in contacts.iter().enumerate() {
        let model = model_override.unwrap_or(c.model);
        let n = geometry.effective_normal(c, i)?;
        out.push(geometry.wrench(&c.position, &(-n), &zero));
        if matches!(model, ContactModel::Frictionless) {
            continue;
        }
        let (t1, t2) = geometry.tangents(c, &n);
        out.push(geometry.wrench(&c.position, &t1, &zero));
        if let Some(t2) = t2 {
            out.push(geometry.wrench(&c.position, &t2, &zero));
        }
        if let ContactModel::SoftFinger { torsional, .. } = model
            && geometry.plane.is_none()
        {
            out.push(geometry.wrench(&c.position, &zero, &(n * torsional)));
        }
    }
    Ok(())
}

/// Appends the primitive wrenches whose convex hull is the L1 grasp wrench space (Ferrari &
/// Canny): per contact the edges `−n + μ(cos θⱼ t₁ + sin θⱼ t₂)`, θⱼ = 2πj/m, j < m, with
/// `t₁` the motion-equivariant tangent of `cone_tangents` (`cone_edges` = m ≥ 3; planar: the two edges `−n ± μ t`); frictionless or μ = 0: `−n`
/// alone; soft finger additionally the two torsion edges `−n` with a normal moment `±γ n`.
/// Each edge has unit normal component (unit normal force). Errors on no contacts (the
/// wrench space of an empty grasp is empty) and on `cone_edges < 3`.
pub fn primitive_wrenches(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
    cone_edges: usize,
    out: &mut Vec<[f64; MAX_DIM]>,
) -> Result<(), QualityError> {
    if contacts.is_empty() {
        return Err(QualityError::InvalidInput {
            field: "contacts".into(),
            reason: "no contacts".into(),
        });
    }
    if cone_edges < 3 {
        return Err(QualityError::InvalidInput {
            field: "cone_edges".into(),
            reason: format!("must be >= 3, got {cone_edges}"),
        });
    }
    out.clear();
    let zero = Vector3::zeros();
    let centroid = contacts
        .iter()
        .fold(Vector3::zeros(), |a, c| a + c.position.coords)
        / contacts.len() as f64;
    for (i, c) in contacts.iter().enumerate() {
        let model = model_override.unwrap_or(c.model);
        model.validate()?;
        let n = geometry.effective_normal(c, i)?;
        let mu = model.friction();
        if mu == 0.0 {
            out.push(geometry.wrench(&c.position, &(-n), &zero));
        } else {
            let (t1, t2) = match &geometry.plane {
                Some(_) => geometry.tangents(c, &n),
                None => {
                    let (t1, t2) = cone_tangents(c, &n, geometry, &centroid);
                    (t1, Some(t2))
                }
            };
            match t2 {
                None => {
                    out.push(geometry.wrench(&c.position, &(t1 * mu - n), &zero));
                    out.push(geometry.wrench(&c.position, &(-t1 * mu - n), &zero));
                }
                Some(t2) => {
                    for j in 0..cone_edges {
                        let th = std::f64::consts::TAU * j as f64 / cone_edges as f64;
                        let f = (t1 * th.cos() + t2 * th.sin()) * mu - n;
                        out.push(geometry.wrench(&c.position, &f, &zero));
                    }
                }
            }
        }
        if let ContactModel::SoftFinger { torsional, .. } = model
            && torsional > 0.0
            && geometry.plane.is_none()
        {
            out.push(geometry.wrench(&c.position, &(-n), &(n * torsional)));
            out.push(geometry.wrench(&c.position, &(-n), &(-n * torsional)));
        }
    }
    Ok(())
}

/// The tangent pair `(t₁, t₂ = n × t₁)` that orients a contact's linearised cone: `t₁` is the
/// tangential part of `p − c` (contact minus torque centre), else of `p − centroid of the
/// contacts`, else [`Contact::tangents`]. Both geometric choices move with the grasp, so Q3,
/// the GWS volume and force closure are invariant under rigid motions and permutations of
/// the contacts (the fixed world-axis rule of [`Contact::tangents`] would turn an m-edge cone
/// by a motion-dependent angle about its axis); the last fallback (every contact radial to
/// both points) is not motion-equivariant.
fn cone_tangents(
    c: &Contact,
    n: &Vector3,
    geometry: &GraspGeometry,
    centroid: &Vector3,
) -> (Vector3, Vector3) {
    for d in [c.position - geometry.center, c.position.coords - centroid] {
        let t = d - n * d.dot(n);
        let len = t.norm();
        if len > 1e-6 * d.norm() && len > 0.0 {
            let t1 = t / len;
            return (t1, n.cross(&t1));
        }
    }
    let (t1, t2) = c.tangents();
    (t1.into_inner(), t2.into_inner())
}

/// The grasp matrix G (`dim × k`, columns of [`basis_columns`]) as a dense matrix.
pub fn grasp_matrix(
    contacts: &[Contact],
    geometry: &GraspGeometry,
    model_override: Option<ContactModel>,
) -> Result<DMatrix<f64>, QualityError> {
    let mut cols = Vec::new();
    basis_columns(contacts, geometry, model_override, &mut cols)?;
    let d = geometry.dim();
    Ok(DMatrix::from_fn(d, cols.len(), |r, c| cols[c][r]))
}
