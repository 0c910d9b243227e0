//! Q1, Q2 and Q3 as swappable [`GraspQualityIndex`] implementations (thesis Sec. 3.4: any
//! index on a discretised surface can replace the proposed one).

use crate::WrenchSpace;
use std::sync::Mutex;

use grasp_core::{ContactModel, CoreError, GraspQualityIndex, GraspQuery, Unit, Vector3};

use crate::error::QualityError;
use crate::ferrari_canny::ferrari_canny;
use crate::grasp_matrix::{DEFAULT_CONE_EDGES, GraspGeometry, PlanarFrame};
use crate::li_sastry::li_sastry_measures;
use crate::workspace::QualityWorkspace;

/// How the classic indices build their wrenches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityConfig {
    /// Contact model for every contact; `None` (default) uses each contact's own
    /// [`grasp_core::Contact::model`] (which carries μ and the torsional coefficient).
    pub contact_model: Option<ContactModel>,
    /// Edges m of the linearised friction cone for Q3 (default 8).
    pub cone_edges: usize,
    /// Torque scale s (1/m); `None` (default) = 1/ρ, see [`GraspGeometry::new`].
    pub torque_scale: Option<f64>,
    /// Object radius ρ (m) for the default torque scale; `None` (default) = the largest
    /// distance from the centre of mass to a contact.
    pub object_radius: Option<f64>,
    /// `Some(k)` for a planar grasp in the plane with normal `k`; `None` (default) = 3-D.
    pub plane_normal: Option<Unit<Vector3>>,
}

impl Default for QualityConfig {
    fn default() -> Self {
        Self {
            contact_model: None,
            cone_edges: DEFAULT_CONE_EDGES,
            torque_scale: None,
            object_radius: None,
            plane_normal: None,
        }
    }
}

impl QualityConfig {
    /// The wrench geometry of `query` under this configuration.
    pub fn geometry(&self, query: &GraspQuery<'_>) -> Result<GraspGeometry, QualityError> {
        let plane = self
            .plane_normal
            .map(|k| PlanarFrame::new(k.into_inner()))
            .transpose()?;
        GraspGeometry::new(
            query.contacts,
            query.center_of_mass,
            self.object_radius,
            self.torque_scale,
            plane,
        )
    }
}

fn undefined(index: &str, e: QualityError) -> CoreError {
    match e {
        QualityError::Core(c) => c,
        other => CoreError::QualityUndefined {
            index: index.into(),
            reason: other.to_string(),
        },
    }
}

macro_rules! classic_index {
    ($(#[$doc:meta])* $name:ident, $label:literal, |$cfg:ident, $q:ident, $g:ident, $ws:ident| $body:expr) => {
        $(#[$doc])*
        #[derive(Debug, Default)]
        pub struct $name {
            /// How wrenches are built.
            pub config: QualityConfig,
            workspace: Mutex<QualityWorkspace>,
        }

        impl $name {
            /// The index with this configuration.
            pub fn new(config: QualityConfig) -> Self {
                Self {
                    config,
                    workspace: Mutex::new(QualityWorkspace::new()),
                }
            }
        }

        impl GraspQualityIndex for $name {
            fn name(&self) -> &str {
                $label
            }

            fn evaluate(&self, query: &GraspQuery<'_>) -> Result<f64, CoreError> {
                let run = || -> Result<f64, QualityError> {
                    let $cfg = &self.config;
                    let $q = query;
                    let $g = $cfg.geometry($q)?;
                    let mut guard = self.workspace.lock().unwrap_or_else(|p| p.into_inner());
                    let $ws: &mut QualityWorkspace = &mut guard;
                    $body
                };
                run().map_err(|e| undefined($label, e))
            }
        }
    };
}

classic_index!(
    /// Q1 = σ_min(G) (Li & Sastry), see [`crate::li_sastry_measures`].
    MinSingularValue,
    "q1_min_singular_value",
    |cfg, q, g, ws| Ok(li_sastry_measures(q.contacts, &g, cfg.contact_model, ws)?.q1_min_singular_value)
);

classic_index!(
    /// Q2 = √det(G Gᵀ) (Li & Sastry), see [`crate::li_sastry_measures`].
    EllipsoidVolume,
    "q2_ellipsoid_volume",
    |cfg, q, g, ws| Ok(li_sastry_measures(q.contacts, &g, cfg.contact_model, ws)?.q2_ellipsoid_volume)
);

classic_index!(
    /// Q3 = Ferrari–Canny epsilon of the L1 grasp wrench space, see [`crate::ferrari_canny`].
    FerrariCannyEpsilon,
    "q3_epsilon",
    |cfg, q, g, ws| Ok(ferrari_canny(q.contacts, &g, &WrenchSpace::l1(cfg.contact_model, cfg.cone_edges), ws)?
    .epsilon)
);
