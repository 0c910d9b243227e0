//! Which measures a quality request computes ([`QualityMeasures`], `grasp quality
//! --measures q1,q2,q3,force_closure`) and the report of such a selection
//! ([`MeasuredQuality`]).
//!
//! The measures differ widely in cost. On 4 hard-finger contacts with 8-edge cones (6-D
//! wrench space): Q1 and Q2 together about 1 µs (one 6 × 12 SVD), Q3 and force closure
//! about 90 µs (the hull's facets nearest the origin only), the GWS volume about 640 µs
//! (the whole hull). A dataset that needs Q1–Q3 and force closure should not pay for the
//! volume: leaving it out raises the batch throughput about 7-fold (`cargo bench -p
//! grasp-quality --bench quality`, group `quality_batch`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::QualityError;
use crate::request::QualityReport;

/// One measure of a quality report, named as on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum QualityMeasure {
    /// `q1`: smallest singular value of the grasp matrix (`q1_min_singular_value`).
    Q1,
    /// `q2`: volume of the grasp-matrix ellipsoid, √det(G Gᵀ) (`q2_ellipsoid_volume`).
    Q2,
    /// `q3`: the L1 Ferrari–Canny epsilon (`q3_epsilon`; 0 when not force closure).
    Q3,
    /// `q3_linf`: the L∞ epsilon (`q3_linf_epsilon`), also computed when the request sets
    /// `linf`.
    Q3Linf,
    /// `gws_volume`: the volume of the L1 grasp wrench space (the whole hull).
    GwsVolume,
    /// `force_closure`: the exact force-closure verdict (it needs Q3's hull).
    ForceClosure,
    /// `mirtich_canny`: the discretised Mirtich–Canny CEI and EEGI (three contacts only).
    MirtichCanny,
}

impl QualityMeasure {
    /// Every measure, in report order.
    pub const EVERY: [QualityMeasure; 7] = [
        Self::Q1,
        Self::Q2,
        Self::Q3,
        Self::Q3Linf,
        Self::GwsVolume,
        Self::ForceClosure,
        Self::MirtichCanny,
    ];

    /// The command-line name (`q1`, `q2`, `q3`, `q3_linf`, `gws_volume`, `force_closure`,
    /// `mirtich_canny`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Q1 => "q1",
            Self::Q2 => "q2",
            Self::Q3 => "q3",
            Self::Q3Linf => "q3_linf",
            Self::GwsVolume => "gws_volume",
            Self::ForceClosure => "force_closure",
            Self::MirtichCanny => "mirtich_canny",
        }
    }

    const fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// A set of [`QualityMeasure`]s. The default, [`QualityMeasures::FULL_REPORT`], is what a
/// request without a selection gets: every measure but `q3_linf` (which the request's
/// `linf` asks for), the fields of a [`QualityReport`].
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct QualityMeasures {
    bits: u8,
}

impl QualityMeasures {
    /// No measure.
    pub const NONE: Self = Self { bits: 0 };

    /// Q1, Q2, Q3, the GWS volume, force closure and the Mirtich–Canny index: the measures
    /// of a full [`QualityReport`] (the L∞ epsilon when the request sets `linf`).
    pub const FULL_REPORT: Self = Self { bits: 0b111_0111 };

    /// This set with `m` added.
    pub const fn with(self, m: QualityMeasure) -> Self {
        Self {
            bits: self.bits | m.bit(),
        }
    }

    /// Whether `m` is in the set.
    pub fn contains(self, m: QualityMeasure) -> bool {
        self.bits & m.bit() != 0
    }

    /// The measures in the set, in report order.
    pub fn iter(self) -> impl Iterator<Item = QualityMeasure> {
        QualityMeasure::EVERY
            .into_iter()
            .filter(move |m| self.contains(*m))
    }
}

impl Default for QualityMeasures {
    fn default() -> Self {
        Self::FULL_REPORT
    }
}

impl fmt::Debug for QualityMeasures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set()
            .entries(self.iter().map(|m| m.name()))
            .finish()
    }
}

impl fmt::Display for QualityMeasures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.iter().map(|m| m.name()).collect();
        f.write_str(&names.join(","))
    }
}

impl FromStr for QualityMeasures {
    type Err = QualityError;

    /// A comma-separated list of measure names (`q1,q2,q3,force_closure`; spaces around the
    /// names and repeats are allowed). Errors: an empty list or an unknown name, with the
    /// names that exist.
    fn from_str(s: &str) -> Result<Self, QualityError> {
        let mut set = Self::NONE;
        for name in s.split(',').map(str::trim) {
            let m = QualityMeasure::EVERY
                .into_iter()
                .find(|m| m.name() == name)
                .ok_or_else(|| QualityError::InvalidInput {
                    field: "measures".into(),
                    reason: format!(
                        "unknown measure {name:?}; the measures are {}",
                        QualityMeasure::EVERY.map(|m| m.name()).join(", ")
                    ),
                })?;
            set = set.with(m);
        }
        if set == Self::NONE {
            return Err(QualityError::InvalidInput {
                field: "measures".into(),
                reason: "no measure named".into(),
            });
        }
        Ok(set)
    }
}

/// The answer to a request evaluated for a [`QualityMeasures`] selection: the fields of a
/// [`QualityReport`] (same names, units and conventions, same order), each present only
/// when its measure was computed. For [`QualityMeasures::FULL_REPORT`] it serialises
/// exactly as the [`QualityReport`] does.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredQuality {
    /// Q1 ([`QualityMeasure::Q1`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q1_min_singular_value: Option<f64>,
    /// Q2 ([`QualityMeasure::Q2`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q2_ellipsoid_volume: Option<f64>,
    /// Q3, the L1 epsilon ([`QualityMeasure::Q3`]); 0 when not force closure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q3_epsilon: Option<f64>,
    /// The L∞ epsilon ([`QualityMeasure::Q3Linf`] or the request's `linf`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q3_linf_epsilon: Option<f64>,
    /// The L1 grasp wrench space's volume ([`QualityMeasure::GwsVolume`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gws_volume: Option<f64>,
    /// Force closure ([`QualityMeasure::ForceClosure`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_closure: Option<bool>,
    /// Mirtich–Canny CEI (deg; [`QualityMeasure::MirtichCanny`], three contacts only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cei_deg: Option<f64>,
    /// Mirtich–Canny EEGI (deg; [`QualityMeasure::MirtichCanny`], three contacts only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eegi_deg: Option<f64>,
}

impl TryFrom<MeasuredQuality> for QualityReport {
    type Error = QualityError;

    /// The full report, when every measure of [`QualityMeasures::FULL_REPORT`] that a
    /// report always carries was computed (Q1, Q2, Q3, GWS volume, force closure); an
    /// [`QualityError::InvalidInput`] naming the first missing one otherwise.
    fn try_from(m: MeasuredQuality) -> Result<Self, QualityError> {
        let missing = |what: &str| QualityError::InvalidInput {
            field: "measures".into(),
            reason: format!("{what} was not measured, so the report is not a full one"),
        };
        Ok(QualityReport {
            q1_min_singular_value: m.q1_min_singular_value.ok_or_else(|| missing("q1"))?,
            q2_ellipsoid_volume: m.q2_ellipsoid_volume.ok_or_else(|| missing("q2"))?,
            q3_epsilon: m.q3_epsilon.ok_or_else(|| missing("q3"))?,
            q3_linf_epsilon: m.q3_linf_epsilon,
            gws_volume: m.gws_volume.ok_or_else(|| missing("gws_volume"))?,
            force_closure: m.force_closure.ok_or_else(|| missing("force_closure"))?,
            cei_deg: m.cei_deg,
            eegi_deg: m.eegi_deg,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_refuses_unknown_ones() {
        let m: QualityMeasures = " q1, q3 ,force_closure,q3".parse().unwrap();
        assert_eq!(m.to_string(), "q1,q3,force_closure");
        assert!(m.contains(QualityMeasure::Q3) && !m.contains(QualityMeasure::GwsVolume));
        let e = "q1,volume"
            .parse::<QualityMeasures>()
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"volume\"") && e.contains("gws_volume"), "{e}");
        assert!("".parse::<QualityMeasures>().is_err());
        let full: QualityMeasures = "q1,q2,q3,gws_volume,force_closure,mirtich_canny"
            .parse()
            .unwrap();
        assert_eq!(full, QualityMeasures::FULL_REPORT);
        assert_eq!(QualityMeasures::default(), QualityMeasures::FULL_REPORT);
        assert!(!QualityMeasures::FULL_REPORT.contains(QualityMeasure::Q3Linf));
    }
}
