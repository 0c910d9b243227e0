//! The JSON contract of `grasp quality` (docs/conventions.md, File contracts): [`QualityRequest`] in,
//! [`QualityReport`] out.
//!
//! ```json
//! {"contacts": [{"position": [1, 0, 0], "normal": [1, 0, 0]}, ...],
//!  "contact_model": "hard_finger", "friction": 0.5, "cone_edges": 8,
//!  "center": [0, 0, 0], "planar": true, "plane_normal": [0, 0, 1]}
//! ```

use crate::WrenchSpace;
use grasp_core::{Contact, ContactModel, Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::QualityError;
use crate::ferrari_canny::{WrenchSpaceNorm, ferrari_canny, gws_volume};
use crate::force_closure::wrenches_span;
use crate::grasp_matrix::{DEFAULT_CONE_EDGES, GraspGeometry, PlanarFrame};
use crate::li_sastry::li_sastry_measures;
use crate::mirtich_canny::{MirtichCannyParams, evaluate_mirtich_canny};
use crate::quality_measures::{MeasuredQuality, QualityMeasure, QualityMeasures};
use crate::workspace::QualityWorkspace;

/// Distance (m) at or below which two contacts count as duplicates (same position).
pub const DUPLICATE_DISTANCE: f64 = 1e-9;

/// Most contacts one request may have.
pub const MAX_CONTACTS: usize = 64;

/// Most edges of a linearised friction cone.
pub const MAX_CONE_EDGES: usize = 64;

/// Most primitive wrenches of one request: contacts × (1 frictionless, `cone_edges` hard
/// finger, `cone_edges` + 2 soft finger). Q3's convex hull grows fast with them: 1,024 take
/// about 2 s and 90 MB, 2,048 about 10 s and 340 MB, 4,096 about 29 s and 730 MB (measured
/// on random contacts of a sphere).
pub const MAX_PRIMITIVE_WRENCHES: usize = 1024;

/// Largest friction coefficient μ (and torsional coefficient γ, m) a request may give:
/// measured coefficients of solids stay below about 2; beyond 100 the cones are half-spaces
/// for every purpose and the scale of Q3 is meaningless.
pub const MAX_FRICTION: f64 = 100.0;

/// One contact of a request, in the object frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Contact point (m).
    pub position: [f64; 3],
    /// Outward surface normal (any non-zero length; normalised).
    pub normal: [f64; 3],
}

/// A quality request (docs/conventions.md, File contracts). Unknown fields are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityRequest {
    /// The contacts (object frame, normals outward).
    pub contacts: Vec<ContactSpec>,
    /// `frictionless` | `hard_finger` | `soft_finger` (default `hard_finger`).
    #[serde(default = "default_model")]
    pub contact_model: String,
    /// Coulomb friction coefficient μ ≥ 0 (default 0.5; ignored for `frictionless`).
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Soft-finger torsional coefficient γ ≥ 0 (m): the largest moment about the normal per
    /// unit normal force, `|τₙ| ≤ γ fₙ` (default 0; used only by `soft_finger`).
    #[serde(default)]
    pub torsional_friction: f64,
    /// Edges m ≥ 3 of the linearised friction cone for Q3 and force closure (default 8).
    #[serde(default = "default_edges")]
    pub cone_edges: usize,
    /// Object centre of mass, the torque reference (m, default origin).
    #[serde(default)]
    pub center: [f64; 3],
    /// Object radius ρ (m) for the default torque scale 1/ρ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_radius: Option<f64>,
    /// Torque scale (1/m); default 1/ρ, ρ = `object_radius` or the largest distance from
    /// `center` to a contact (GraspIt!'s convention).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_scale: Option<f64>,
    /// Planar grasp: wrenches `(f_x, f_y, τ_z)` in the plane with normal `plane_normal`.
    #[serde(default)]
    pub planar: bool,
    /// Normal of the grasp plane (default `[0, 0, 1]`; used only when `planar`).
    #[serde(default = "default_plane")]
    pub plane_normal: [f64; 3],
    /// Also compute the L∞ Ferrari–Canny epsilon (Minkowski-sum GWS; slower). Default false.
    #[serde(default)]
    pub linf: bool,
}

fn default_model() -> String {
    "hard_finger".into()
}
fn default_friction() -> f64 {
    0.5
}
fn default_edges() -> usize {
    DEFAULT_CONE_EDGES
}
fn default_plane() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// The answer to a [`QualityRequest`] (field names of docs/conventions.md, File contracts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityReport {
    /// Q1, [`crate::SingularValueMeasures::q1_min_singular_value`].
    pub q1_min_singular_value: f64,
    /// Q2, [`crate::SingularValueMeasures::q2_ellipsoid_volume`].
    pub q2_ellipsoid_volume: f64,
    /// Q3, the L1 Ferrari–Canny epsilon ([`crate::ferrari_canny`]); 0 when not
    /// `force_closure`.
    pub q3_epsilon: f64,
    /// The L∞ epsilon, when the request asked for it (`linf`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q3_linf_epsilon: Option<f64>,
    /// Volume of the L1 grasp wrench space (GraspIt!'s "volume" quality).
    pub gws_volume: f64,
    /// Force closure, decided exactly: the primitive wrenches span the wrench space (the
    /// rank rule of [`crate::force_closure`]) and the origin is strictly inside their hull
    /// (ε > the hull's tolerance). `q3_epsilon` is 0 whenever this is false, so the two
    /// always agree; the LP of [`crate::force_closure`] gives the same verdict (its margin
    /// and ε are tied by the bounds of [`crate::closure_agreement`]).
    pub force_closure: bool,
    /// Mirtich–Canny CEI (deg), three contacts only ([`mirtich_canny_hook`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cei_deg: Option<f64>,
    /// Mirtich–Canny EEGI (deg), three contacts only ([`mirtich_canny_hook`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eegi_deg: Option<f64>,
}

/// A validated request: contacts and geometry ready for the measures.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidatedRequest {
    /// The contacts with the request's model.
    pub contacts: Vec<Contact>,
    /// The contact model.
    pub model: ContactModel,
    /// Wrench geometry (centre, torque scale, plane).
    pub geometry: GraspGeometry,
    /// Cone edges m.
    pub cone_edges: usize,
    /// Whether to compute the L∞ epsilon.
    pub linf: bool,
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> QualityError {
    QualityError::InvalidInput {
        field: field.into(),
        reason: reason.into(),
    }
}

impl QualityRequest {
    /// Parses one request from JSON (unknown fields rejected).
    pub fn from_json(text: &str) -> Result<Self, QualityError> {
        Ok(serde_json::from_str(text)?)
    }

    /// Checks every field; errors name the field: no contacts, zero or non-finite
    /// normals/positions, μ outside `0..=`[`MAX_FRICTION`], unknown model, duplicate
    /// contacts, cone edges outside `3..=`[`MAX_CONE_EDGES`], more than [`MAX_CONTACTS`]
    /// contacts or [`MAX_PRIMITIVE_WRENCHES`] primitive wrenches, bad centre, radius, torque
    /// scale or plane normal.
    pub fn validate(&self) -> Result<ValidatedRequest, QualityError> {
        if self.contacts.is_empty() {
            return Err(invalid("contacts", "no contacts"));
        }
        if self.contacts.len() > MAX_CONTACTS {
            return Err(invalid(
                "contacts",
                format!(
                    "{} contacts; at most {MAX_CONTACTS} (MAX_CONTACTS)",
                    self.contacts.len()
                ),
            ));
        }
        let check_mu = |field: &str, v: f64| {
            if !v.is_finite() || v < 0.0 {
                Err(invalid(field, format!("must be finite and >= 0, got {v}")))
            } else if v > MAX_FRICTION {
                Err(invalid(
                    field,
                    format!(
                        "{v} is above {MAX_FRICTION} (MAX_FRICTION): not a physical coefficient"
                    ),
                ))
            } else {
                Ok(v)
            }
        };
        let model = match self.contact_model.as_str() {
            "frictionless" => ContactModel::Frictionless,
            "hard_finger" => ContactModel::HardFinger {
                friction: check_mu("friction", self.friction)?,
            },
            "soft_finger" => ContactModel::SoftFinger {
                friction: check_mu("friction", self.friction)?,
                torsional: check_mu("torsional_friction", self.torsional_friction)?,
            },
            other => {
                return Err(invalid(
                    "contact_model",
                    format!(
                        "unknown model `{other}`; expected frictionless, hard_finger or soft_finger"
                    ),
                ));
            }
        };
        if !(3..=MAX_CONE_EDGES).contains(&self.cone_edges) {
            return Err(invalid(
                "cone_edges",
                format!(
                    "must be in 3..={MAX_CONE_EDGES} (MAX_CONE_EDGES), got {}",
                    self.cone_edges
                ),
            ));
        }
        let per_contact = match model {
            ContactModel::Frictionless => 1,
            ContactModel::HardFinger { .. } => self.cone_edges,
            _ => self.cone_edges + 2,
        };
        let wrenches = per_contact * self.contacts.len();
        if wrenches > MAX_PRIMITIVE_WRENCHES {
            return Err(invalid(
                "contacts",
                format!(
                    "{} contacts × {per_contact} cone wrenches = {wrenches} primitive wrenches; at \
                     most {MAX_PRIMITIVE_WRENCHES} (MAX_PRIMITIVE_WRENCHES): fewer contacts or \
                     cone_edges",
                    self.contacts.len()
                ),
            ));
        }
        let mut contacts = Vec::with_capacity(self.contacts.len());
        for (i, c) in self.contacts.iter().enumerate() {
            if !c.position.iter().all(|x| x.is_finite()) {
                return Err(invalid(format!("contacts[{i}].position"), "must be finite"));
            }
            if !c.normal.iter().all(|x| x.is_finite()) {
                return Err(invalid(format!("contacts[{i}].normal"), "must be finite"));
            }
            let n = Vector3::from(c.normal);
            if n.norm() < 1e-12 {
                return Err(invalid(format!("contacts[{i}].normal"), "has zero length"));
            }
            let contact = Contact::new(Point3::from(c.position), n, model)?;
            for (j, prev) in contacts.iter().enumerate() {
                let prev: &Contact = prev;
                if (prev.position - contact.position).norm() <= DUPLICATE_DISTANCE {
                    return Err(invalid(
                        format!("contacts[{i}]"),
                        format!("duplicates contacts[{j}]"),
                    ));
                }
            }
            contacts.push(contact);
        }
        let plane = if self.planar {
            Some(PlanarFrame::new(Vector3::from(self.plane_normal))?)
        } else {
            None
        };
        let geometry = GraspGeometry::new(
            &contacts,
            Point3::from(self.center),
            self.object_radius,
            self.torque_scale,
            plane,
        )?;
        for (i, c) in contacts.iter().enumerate() {
            geometry.effective_normal(c, i)?;
        }
        Ok(ValidatedRequest {
            contacts,
            model,
            geometry,
            cone_edges: self.cone_edges,
            linf: self.linf,
        })
    }

    /// Validates and evaluates every measure.
    pub fn evaluate(&self, ws: &mut QualityWorkspace) -> Result<QualityReport, QualityError> {
        self.validate()?.evaluate(ws)
    }

    /// Validates and evaluates the measures of `measures` only
    /// ([`ValidatedRequest::evaluate_measures`]).
    pub fn evaluate_measures(
        &self,
        measures: QualityMeasures,
        ws: &mut QualityWorkspace,
    ) -> Result<MeasuredQuality, QualityError> {
        self.validate()?.evaluate_measures(measures, ws)
    }
}

impl ValidatedRequest {
    /// Q1, Q2, Q3 (+ L∞), the GWS volume and force closure: the full report
    /// ([`QualityMeasures::FULL_REPORT`]). No step needs a solver to converge (force closure
    /// is decided by rank and the hull); the one error is a measure that overflows `f64`
    /// ([`QualityError::NonFiniteResult`], inputs near 1e150 m).
    pub fn evaluate(&self, ws: &mut QualityWorkspace) -> Result<QualityReport, QualityError> {
        self.evaluate_measures(QualityMeasures::FULL_REPORT, ws)?
            .try_into()
    }

    /// The measures of `measures` only (and the L∞ epsilon when the request sets `linf`),
    /// each as [`evaluate`](Self::evaluate) computes it; the others are `None`, and cost
    /// nothing (the GWS volume's whole hull is built only when it is asked for). Errors as
    /// [`evaluate`](Self::evaluate).
    pub fn evaluate_measures(
        &self,
        measures: QualityMeasures,
        ws: &mut QualityWorkspace,
    ) -> Result<MeasuredQuality, QualityError> {
        use QualityMeasure as M;
        let g = &self.geometry;
        let c = &self.contacts;
        let mut report = MeasuredQuality::default();
        if measures.contains(M::Q1) || measures.contains(M::Q2) {
            let sv = li_sastry_measures(c, g, None, ws)?;
            report.q1_min_singular_value =
                measures.contains(M::Q1).then_some(sv.q1_min_singular_value);
            report.q2_ellipsoid_volume = measures.contains(M::Q2).then_some(sv.q2_ellipsoid_volume);
        }
        if measures.contains(M::Q3) || measures.contains(M::ForceClosure) {
            let fc = ferrari_canny(
                c,
                g,
                &WrenchSpace {
                    cone_edges: self.cone_edges,
                    ..WrenchSpace::default()
                },
                ws,
            )?;
            // The one force-closure rule (module `force_closure`): spanning wrenches and the
            // origin strictly inside their hull; Q3 is 0 otherwise, so the fields agree.
            let closure = fc.epsilon > 0.0 && wrenches_span(g.dim(), &ws.wrenches);
            report.q3_epsilon =
                measures
                    .contains(M::Q3)
                    .then_some(if closure { fc.epsilon } else { 0.0 });
            report.force_closure = measures.contains(M::ForceClosure).then_some(closure);
        }
        if self.linf || measures.contains(M::Q3Linf) {
            report.q3_linf_epsilon = Some(
                ferrari_canny(
                    c,
                    g,
                    &WrenchSpace {
                        cone_edges: self.cone_edges,
                        norm: WrenchSpaceNorm::LInf,
                        ..WrenchSpace::default()
                    },
                    ws,
                )?
                .epsilon,
            );
        }
        if measures.contains(M::GwsVolume) {
            report.gws_volume = Some(gws_volume(c, g, None, self.cone_edges, ws)?);
        }
        if measures.contains(M::MirtichCanny) {
            (report.cei_deg, report.eegi_deg) = mirtich_canny_hook(self);
        }
        // Every reported number is finite: a non-finite one is an error, never `null`.
        for (measure, value) in [
            ("q1_min_singular_value", report.q1_min_singular_value),
            ("q2_ellipsoid_volume", report.q2_ellipsoid_volume),
            ("q3_epsilon", report.q3_epsilon),
            ("q3_linf_epsilon", report.q3_linf_epsilon),
            ("gws_volume", report.gws_volume),
            ("cei_deg", report.cei_deg),
            ("eegi_deg", report.eegi_deg),
        ] {
            if let Some(v) = value
                && !v.is_finite()
            {
                return Err(QualityError::NonFiniteResult { measure, value: v });
            }
        }
        Ok(report)
    }
}

/// The discretised Mirtich–Canny index (thesis App. A.2, [`evaluate_mirtich_canny`] with the
/// default [`MirtichCannyParams`]) of a request: `(Some(cei_deg), Some(eegi_deg))` for
/// exactly three contacts, in degrees (CEI = mean |ϑⱼ − 90°|, EEGI = mean |φⱼ − 120°|).
/// Any other contact count, and three contacts on which the index is undefined (collinear
/// contacts, a normal parallel to the grip-plane normal), give `(None, None)`, and the
/// report omits both fields.
pub fn mirtich_canny_hook(request: &ValidatedRequest) -> (Option<f64>, Option<f64>) {
    if request.contacts.len() != 3 {
        return (None, None);
    }
    let positions: [Point3; 3] = std::array::from_fn(|j| request.contacts[j].position);
    let normals: [Unit<Vector3>; 3] = std::array::from_fn(|j| request.contacts[j].normal);
    match evaluate_mirtich_canny(&MirtichCannyParams::default(), &positions, &normals) {
        Ok(e) => (Some(e.cei_deg), Some(e.eegi_deg)),
        Err(_) => (None, None),
    }
}
