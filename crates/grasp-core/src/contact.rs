//! Point contacts between a fingertip and an object.

use crate::error::{CoreError, finite};
use crate::math::{Point3, Unit, Vector3};

/// How a contact transmits wrenches (Mason & Salisbury; thesis Sec. 4.2 contact models).
///
/// Friction coefficients are dimensionless Coulomb coefficients `μ ≥ 0`; the torsional
/// coefficient of a soft finger is in metres (maximum normal torque per unit normal force).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ContactModel {
    /// Point contact without friction: only a push along −normal.
    Frictionless,
    /// Point contact with Coulomb friction `friction` (hard finger): a force in the cone.
    HardFinger {
        /// Coulomb friction coefficient μ (≥ 0).
        friction: f64,
    },
    /// Soft finger: a force in the friction cone plus a torque about the normal bounded by
    /// `torsional · f_n`.
    SoftFinger {
        /// Coulomb friction coefficient μ (≥ 0).
        friction: f64,
        /// Torsional friction coefficient (m, ≥ 0).
        torsional: f64,
    },
}

impl ContactModel {
    /// Number of independent wrench components the contact transmits (1, 3 or 4).
    pub fn wrench_dimension(&self) -> usize {
        match self {
            ContactModel::Frictionless => 1,
            ContactModel::HardFinger { .. } => 3,
            ContactModel::SoftFinger { .. } => 4,
        }
    }

    /// The Coulomb friction coefficient (0 for a frictionless contact).
    pub fn friction(&self) -> f64 {
        match *self {
            ContactModel::Frictionless => 0.0,
            ContactModel::HardFinger { friction } | ContactModel::SoftFinger { friction, .. } => {
                friction
            }
        }
    }

    /// Checks that every coefficient is finite and non-negative.
    pub fn validate(&self) -> Result<(), CoreError> {
        let check = |what, v: f64| {
            finite(what, v)?;
            if v < 0.0 {
                return Err(CoreError::OutOfRange {
                    what,
                    value: v,
                    expected: ">= 0",
                });
            }
            Ok(())
        };
        match *self {
            ContactModel::Frictionless => Ok(()),
            ContactModel::HardFinger { friction } => check("friction", friction),
            ContactModel::SoftFinger {
                friction,
                torsional,
            } => {
                check("friction", friction)?;
                check("torsional friction", torsional)
            }
        }
    }
}

/// A point contact on an object's surface.
///
/// `position` (m) and the unit `normal` are expressed in one frame named where the contact is
/// stored (usually `object`); the normal points **out of** the object, so the finger pushes
/// along [`Contact::push_direction`] = −normal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// Contact point (m).
    pub position: Point3,
    /// Outward unit surface normal at the contact.
    pub normal: Unit<Vector3>,
    /// How the contact transmits wrenches.
    pub model: ContactModel,
}

impl Contact {
    /// A contact; `normal` is normalised. Errors on a non-finite position, a zero or
    /// non-finite normal, or an invalid contact model.
    pub fn new(position: Point3, normal: Vector3, model: ContactModel) -> Result<Self, CoreError> {
        for (i, v) in position.iter().enumerate() {
            finite(["position.x", "position.y", "position.z"][i], *v)?;
        }
        for (i, v) in normal.iter().enumerate() {
            finite(["normal.x", "normal.y", "normal.z"][i], *v)?;
        }
        model.validate()?;
        let normal = Unit::try_new(normal, 1e-12).ok_or(CoreError::ZeroVector {
            what: "contact normal",
        })?;
        Ok(Self {
            position,
            normal,
            model,
        })
    }

    /// The direction a finger pushes: −normal (into the object).
    pub fn push_direction(&self) -> Unit<Vector3> {
        -self.normal
    }

    /// Two unit tangents `(t1, t2)` such that `(t1, t2, normal)` is a right-handed
    /// orthonormal frame; deterministic in the normal (the contact basis of Li & Sastry).
    pub fn tangents(&self) -> (Unit<Vector3>, Unit<Vector3>) {
        let n = self.normal.into_inner();
        // Pick the world axis least aligned with n to avoid a degenerate cross product.
        let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
            Vector3::x()
        } else if n.y.abs() <= n.z.abs() {
            Vector3::y()
        } else {
            Vector3::z()
        };
        let t1 = Unit::new_normalize(a.cross(&n));
        let t2 = Unit::new_normalize(n.cross(&t1));
        (t1, t2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_orthonormal_and_right_handed() {
        for n in [
            Vector3::x(),
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(-1.0, 1.0, 0.0),
        ] {
            let c = Contact::new(Point3::origin(), n, ContactModel::Frictionless).unwrap();
            let (t1, t2) = c.tangents();
            assert!(t1.dot(&c.normal).abs() < 1e-14);
            assert!(t2.dot(&c.normal).abs() < 1e-14);
            assert!(t1.dot(&t2).abs() < 1e-14);
            assert!((t1.cross(&t2) - c.normal.into_inner()).norm() < 1e-14);
        }
    }

    #[test]
    fn bad_contacts_are_rejected() {
        let p = Point3::origin();
        assert_eq!(
            Contact::new(p, Vector3::zeros(), ContactModel::Frictionless),
            Err(CoreError::ZeroVector {
                what: "contact normal"
            })
        );
        assert!(matches!(
            Contact::new(p, Vector3::x(), ContactModel::HardFinger { friction: -0.1 }),
            Err(CoreError::OutOfRange {
                what: "friction",
                ..
            })
        ));
        assert!(matches!(
            Contact::new(
                Point3::new(f64::NAN, 0.0, 0.0),
                Vector3::x(),
                ContactModel::Frictionless
            ),
            Err(CoreError::NonFinite {
                what: "position.x",
                ..
            })
        ));
        assert_eq!(
            ContactModel::SoftFinger {
                friction: 0.4,
                torsional: 0.01
            }
            .wrench_dimension(),
            4
        );
    }
}
