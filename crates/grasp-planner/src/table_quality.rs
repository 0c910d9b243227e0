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

fn geometry(contacts: &[Contact], com: Point3) -> Result<GraspGeometry, QualityError> {
    let pts: Vec<Point3> = contacts.iter().map(|c| c.position).collect();
    let normal = plane_normal_toward(&pts, &Vector3::z_axis());
    GraspGeometry::new(
        contacts,
        com,
        None,
        None,
        Some(PlanarFrame::new(normal.into_inner())?),
    )
}

fn value(index: TableIndex, contacts: &[Contact], com: Point3) -> Result<f64, QualityError> {
    let g = geometry(contacts, com)?;
    WORKSPACE.with(|ws| {
        let ws = &mut ws.borrow_mut();
        match index {
            TableIndex::MinSingularValue => {
                Ok(
                    li_sastry_measures(contacts, &g, Some(ContactModel::Frictionless), ws)?
                        .q1_min_singular_value,
                )
            }
            TableIndex::EllipsoidVolume => {
                Ok(
                    li_sastry_measures(contacts, &g, Some(ContactModel::Frictionless), ws)?
                        .q2_ellipsoid_volume,
                )
            }
            TableIndex::Epsilon => epsilon_l1(
                contacts,
                &g,
                Some(ContactModel::HardFinger {
                    friction: TABLE_FRICTION,
                }),
                DEFAULT_CONE_EDGES,
                ws,
            ),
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

impl GraspQualityIndex for TableIndex {
    fn name(&self) -> &str {
        match self {
            TableIndex::MinSingularValue => "q1_min_singular_value",
            TableIndex::EllipsoidVolume => "q2_ellipsoid_volume",
            TableIndex::Epsilon => "q3_epsilon",
        }
    }

    fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
        value(*self, query.contacts, query.center_of_mass).map_err(|e| match e {
            QualityError::Core(c) => c,
            other => CoreError::QualityUndefined {
                index: self.name().into(),
                reason: other.to_string(),
            },
        })
    }
}
