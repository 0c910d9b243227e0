//! The quality conventions of the thesis' Table 3.1 comparison (Sec. 3.6), for the local
//! and the global planner alike.
//!
//! A planner's grasp is planar (its contacts lie near one grasp plane), so its classic
//! indices are taken in that plane: the plane is the least-squares plane of the contacts;
//! **Q1** (smallest singular value) and **Q2** (√det G Gᵀ) of the *planar frictionless*
//! grasp matrix (columns (f_x, f_y, τ_z) of the in-plane push −n, Li & Sastry), and **Q3**
//! the planar Ferrari–Canny epsilon with hard-finger contacts, **μ = 0.5** (cone edges −n ± μ t
//! in the plane). Torques are scaled by 1/ρ, ρ the largest distance from the centre of mass
//! to a contact (GraspIt!'s convention, docs/conventions.md, File contracts). The computations are grasp-quality's.

use std::cell::RefCell;

use grasp_core::{
    Contact, ContactModel, CoreError, GraspQualityIndex, GraspQuery, Point3, Unit, Vector3,
};
use grasp_quality::{
    DEFAULT_CONE_EDGES, GraspGeometry, PlanarFrame, QualityError, QualityWorkspace, epsilon_l1,
    li_sastry_measures,
};

use crate::palm_placement::plane_normal_toward;

/// μ of the Q3 convention.
pub const TABLE_FRICTION: f64 = 0.5;

/// One of the three Table 3.1 indices under the module's conventions (a
/// [`GraspQualityIndex`], so the global planner can search it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TableIndex {
    /// Q1, planar frictionless.
    MinSingularValue,
    /// Q2, planar frictionless.
    EllipsoidVolume,
    /// Q3, planar, μ = 0.5.
    Epsilon,
}

impl TableIndex {
    /// The three, in the table's order.
    pub const ALL: [TableIndex; 3] = [
        TableIndex::MinSingularValue,
        TableIndex::EllipsoidVolume,
        TableIndex::Epsilon,
    ];
}

/// Q1, Q2, Q3 of one grasp under the module's conventions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableQuality {
    /// Q1: smallest singular value of the planar frictionless grasp matrix.
    pub q1_min_singular_value: f64,
    /// Q2: √det(G Gᵀ) of the same matrix.
    pub q2_ellipsoid_volume: f64,
    /// Q3: planar Ferrari–Canny epsilon, μ = 0.5.
    pub q3_epsilon: f64,
}

thread_local! {
    static WORKSPACE: RefCell<QualityWorkspace> = RefCell::new(QualityWorkspace::new());
}

fn contacts_of(contacts: &[(Point3, Unit<Vector3>)]) -> Vec<Contact> {
    contacts
        .iter()
        .map(|(p, n)| Contact {
            position: *p,
            normal: *n,
            model: ContactModel::HardFinger {
                friction: TABLE_FRICTION,
            },
        })
        .collect()
}

/// How Table 3.1's indices are formed. The thesis states no convention for its Q1–Q3
/// (planar or spatial wrenches, the torque scale, friction), so the faithful table is
/// computed under each of these as a hypothesis and compared with the thesis' pattern.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "convention")]
#[non_exhaustive]
pub enum TableConvention {
    /// The module's convention: planar wrenches (f_x, f_y, τ_z) in the contacts'
    /// least-squares plane, projected normals re-normalised, Q1/Q2 frictionless, Q3 hard
    /// finger μ = 0.5; torques scaled by 1/ρ with ρ the largest centre-of-mass-to-contact
    /// distance **of each grasp**.
    PlanarGraspRadius,
    /// The same, with one ρ for every grasp of the object (m): a grasp near the centre of
    /// mass is no longer rescaled to the same torque arm as a wide one.
    PlanarObjectRadius {
        /// ρ (m, > 0), e.g. the largest centroid-to-point distance of the surface.
        radius: f64,
    },
    /// The same, torques unscaled (N·m per N of contact force, lengths in metres).
    PlanarUnscaled,
    /// Spatial wrenches (6-D): Q1 and Q2 of the 6 × 3n hard-finger grasp matrix (Li &
    /// Sastry: the normal and two tangents of every contact; a frictionless 6 × n matrix has
    /// rank ≤ n < 6 for n ≤ 5 fingers, so Q1 would vanish), Q3 the 6-D L1 Ferrari–Canny
    /// epsilon with μ = 0.5 cones of [`DEFAULT_CONE_EDGES`] edges; torques scaled by 1/ρ with
    /// one ρ for the object.
    SpatialObjectRadius {
        /// ρ (m, > 0).
        radius: f64,
    },
}

impl TableConvention {
    /// A short name for tables and logs.
    pub fn label(&self) -> &'static str {
        match self {
            TableConvention::PlanarGraspRadius => "planar, ρ per grasp",
            TableConvention::PlanarObjectRadius { .. } => "planar, ρ of the object",
            TableConvention::PlanarUnscaled => "planar, unscaled torques",
            TableConvention::SpatialObjectRadius { .. } => {
                "3-D with friction cones, ρ of the object"
            }
        }
    }
}

/// One Table 3.1 index under one [`TableConvention`] (a [`GraspQualityIndex`], so a search
/// can maximise it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConventionIndex {
    /// Which index.
    pub index: TableIndex,
    /// Under which convention.
    pub convention: TableConvention,
}

impl GraspQualityIndex for ConventionIndex {
    fn name(&self) -> &str {
        self.index.name()
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        value_under(
            self.index,
            self.convention,
            query.contacts,
            query.center_of_mass,
        )
        .map_err(|e| core_error(self.index.name(), e))
    }
}

fn core_error(name: &str, e: QualityError) -> CoreError {
    match e {
        QualityError::Core(c) => c,
        other => CoreError::QualityUndefined {
            index: name.into(),
            reason: other.to_string(),
        },
    }
}

fn geometry(
    contacts: &[Contact],
    com: Point3,
    convention: TableConvention,
) -> Result<GraspGeometry, QualityError> {
    let planar = || {
        let pts: Vec<Point3> = contacts.iter().map(|c| c.position).collect();
        let normal = plane_normal_toward(&pts, &Vector3::z_axis());
        PlanarFrame::new(normal.into_inner())
    };
    match convention {
        TableConvention::PlanarGraspRadius => {
            GraspGeometry::new(contacts, com, None, None, Some(planar()?))
        }
        TableConvention::PlanarObjectRadius { radius } => {
            GraspGeometry::new(contacts, com, Some(radius), None, Some(planar()?))
        }
        TableConvention::PlanarUnscaled => {
            GraspGeometry::new(contacts, com, None, Some(1.0), Some(planar()?))
        }
        TableConvention::SpatialObjectRadius { radius } => {
            GraspGeometry::new(contacts, com, Some(radius), None, None)
        }
    }
}

fn value(index: TableIndex, contacts: &[Contact], com: Point3) -> Result<f64, QualityError> {
    value_under(index, TableConvention::PlanarGraspRadius, contacts, com)
}

fn value_under(
    index: TableIndex,
    convention: TableConvention,
    contacts: &[Contact],
    com: Point3,
) -> Result<f64, QualityError> {
    let g = geometry(contacts, com, convention)?;
    let hard = ContactModel::HardFinger {
        friction: TABLE_FRICTION,
    };
    // Q1/Q2: frictionless in the plane; in 3-D the hard-finger basis (see the variant).
    let li_sastry_model = if matches!(convention, TableConvention::SpatialObjectRadius { .. }) {
        hard
    } else {
        ContactModel::Frictionless
    };
    WORKSPACE.with(|ws| {
        let ws = &mut ws.borrow_mut();
        match index {
            TableIndex::MinSingularValue => {
                Ok(li_sastry_measures(contacts, &g, Some(li_sastry_model), ws)?
                    .q1_min_singular_value)
            }
            TableIndex::EllipsoidVolume => {
                Ok(
                    li_sastry_measures(contacts, &g, Some(li_sastry_model), ws)?
                        .q2_ellipsoid_volume,
                )
            }
            TableIndex::Epsilon => epsilon_l1(contacts, &g, Some(hard), DEFAULT_CONE_EDGES, ws),
        }
    })
}

/// Q1, Q2 and Q3 of the contacts (points and outward normals, one frame) about the centre of
/// mass `com`, under the module's conventions.
pub fn table_quality(
    contacts: &[(Point3, Unit<Vector3>)],
    com: Point3,
) -> Result<TableQuality, QualityError> {
    let c = contacts_of(contacts);
    Ok(TableQuality {
        q1_min_singular_value: value(TableIndex::MinSingularValue, &c, com)?,
        q2_ellipsoid_volume: value(TableIndex::EllipsoidVolume, &c, com)?,
        q3_epsilon: value(TableIndex::Epsilon, &c, com)?,
    })
}

/// Q1, Q2 and Q3 of the contacts about `com` under `convention`.
pub fn table_quality_under(
    contacts: &[(Point3, Unit<Vector3>)],
    com: Point3,
    convention: TableConvention,
) -> Result<TableQuality, QualityError> {
    let c = contacts_of(contacts);
    Ok(TableQuality {
        q1_min_singular_value: value_under(TableIndex::MinSingularValue, convention, &c, com)?,
        q2_ellipsoid_volume: value_under(TableIndex::EllipsoidVolume, convention, &c, com)?,
        q3_epsilon: value_under(TableIndex::Epsilon, convention, &c, com)?,
    })
}

impl GraspQualityIndex for TableIndex {
    fn name(&self) -> &str {
        match self {
            TableIndex::MinSingularValue => "q1_min_singular_value",
            TableIndex::EllipsoidVolume => "q2_ellipsoid_volume",
            TableIndex::Epsilon => "q3_epsilon",
        }
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        value(*self, query.contacts, query.center_of_mass).map_err(|e| core_error(self.name(), e))
    }
}
