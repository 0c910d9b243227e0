//! Enlarging the moment ellipsoid so it wraps the object (thesis Sec. 3.2.3): every
//! silhouette inside the ellipsoid's outline in every view, or every given point inside.

use grasp_core::{Ellipsoid, Point3, Vector3};

use crate::error::{PreshapeError, check_finite};

/// Parameters of [`enlarge_to_silhouettes`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnlargementParams {
    /// Safety factor applied on top of the required scale (≥ 1). Default `1.05`.
    pub margin: f64,
}

impl Default for EnlargementParams {
    fn default() -> Self {
        Self { margin: 1.05 }
    }
}

/// What an enlargement did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnlargementInfo {
    /// The scale applied to the input ellipsoid's semi-axes: `silhouette_factor × margin`
    /// from [`enlarge_to_silhouettes`]; [`crate::preshape`] applies
    /// `max(silhouette_factor × margin, polyhedron_factor × CONTAINMENT_MARGIN)`.
    pub factor: f64,
    /// `max(1, max_rays line_scale)`: the smallest scale ≥ 1 at which every silhouette
    /// boundary ray touches the ellipsoid (no margin).
    pub silhouette_factor: f64,
    /// The margin used.
    pub margin: f64,
    /// Number of boundary rays checked.
    pub rays_checked: usize,
    /// Index of the ray that needed the largest scale.
    pub worst_ray: usize,
    /// The scale (no margin, not clamped at 1) the input ellipsoid needs to contain every
    /// vertex of the polyhedron `P` (cut by the table when there is one; max normalised
    /// radius); `None` when not computed. [`crate::preshape`] fills it in and applies it.
    pub polyhedron_factor: Option<f64>,
}

/// What [`enlarge_to_contain`] did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContainmentInfo {
    /// The scale applied: `required_factor × margin`.
    pub factor: f64,
    /// `max_points normalized_radius` of the input ellipsoid (may be < 1).
    pub required_factor: f64,
    /// Number of points checked.
    pub points_checked: usize,
    /// Index of the farthest point (normalised).
    pub worst_point: usize,
}

fn check_margin(margin: f64) -> Result<(), PreshapeError> {
    if !(margin.is_finite() && margin >= 1.0) {
        return Err(PreshapeError::InvalidParameter {
            name: "margin",
            value: margin,
            expected: "finite, ≥ 1",
        });
    }
    Ok(())
}

/// Scales `e` about its centre so every silhouette-boundary ray meets it (Sec. 3.2.3), in
/// `world` (m).
///
/// Each ray is `(camera centre, direction)` through one silhouette boundary pixel of some
/// view. A ray meets the ellipsoid scaled by `s` iff `s ≥ e.line_scale(o, d)`; the factor is
/// `s = max(1, max_rays line_scale) × margin`, so every silhouette lies inside the scaled
/// ellipsoid's projected outline in every view (never shrinks).
///
/// Errors: no rays, NaN, zero-length direction, `margin` < 1 or not finite.
pub fn enlarge_to_silhouettes(
    e: &Ellipsoid,
    boundary_rays: &[(Point3, Vector3)],
    params: &EnlargementParams,
) -> Result<(Ellipsoid, EnlargementInfo), PreshapeError> {
    check_margin(params.margin)?;
    if boundary_rays.is_empty() {
        return Err(PreshapeError::EmptyInput {
            what: "silhouette boundary rays",
        });
    }
    let mut worst = (1.0_f64, 0usize);
    for (i, (o, d)) in boundary_rays.iter().enumerate() {
        check_finite("boundary ray", i, o.iter().chain(d.iter()))?;
        if d.norm() == 0.0 {
            return Err(PreshapeError::ZeroDirection {
                what: "boundary ray",
                index: i,
            });
        }
        let s = e.line_scale(o, d);
        if s > worst.0 {
            worst = (s, i);
        }
    }
    let factor = worst.0 * params.margin;
    Ok((
        e.scaled(factor)?,
        EnlargementInfo {
            factor,
            silhouette_factor: worst.0,
            margin: params.margin,
            rays_checked: boundary_rays.len(),
            worst_ray: worst.1,
            polyhedron_factor: None,
        },
    ))
}

/// Scales `e` about its centre so every point is inside: factor
/// `max_points normalized_radius × margin` (may shrink when all points are well inside), in
/// `world` (m). Errors: no points, NaN, `margin` < 1, or all points at the centre.
pub fn enlarge_to_contain(
    e: &Ellipsoid,
    points: &[Point3],
    margin: f64,
) -> Result<(Ellipsoid, ContainmentInfo), PreshapeError> {
    check_margin(margin)?;
    let (required, worst) = containment_factor(e, points)?;
    if required <= 0.0 {
        return Err(PreshapeError::InvalidParameter {
            name: "containment factor",
            value: required,
            expected: "> 0 (points must not all sit at the centre)",
        });
    }
    let factor = required * margin;
    Ok((
        e.scaled(factor)?,
        ContainmentInfo {
            factor,
            required_factor: required,
            points_checked: points.len(),
            worst_point: worst,
        },
    ))
}

/// `(max normalized_radius, argmax)` over `points`.
pub(crate) fn containment_factor(
    e: &Ellipsoid,
    points: &[Point3],
) -> Result<(f64, usize), PreshapeError> {
    if points.is_empty() {
        return Err(PreshapeError::EmptyInput { what: "points" });
    }
    let mut worst = (f64::NEG_INFINITY, 0usize);
    for (i, p) in points.iter().enumerate() {
        check_finite("point", i, p.iter())?;
        let r = e.normalized_radius(p);
        if r > worst.0 {
            worst = (r, i);
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_from_rays() {
        let e = Ellipsoid::sphere(Point3::new(0.0, 0.0, 1.0), 0.5).unwrap();
        // A ray through the centre needs nothing; one passing at 1.0 m needs scale 2.
        let rays = [
            (Point3::new(0.0, 0.0, -1.0), Vector3::z()),
            (Point3::new(1.0, 0.0, -1.0), Vector3::new(0.0, 0.0, 3.0)),
        ];
        let (big, info) = enlarge_to_silhouettes(&e, &rays, &EnlargementParams::default()).unwrap();
        assert!((info.silhouette_factor - 2.0).abs() < 1e-12 && info.worst_ray == 1);
        assert!((info.factor - 2.1).abs() < 1e-12 && info.rays_checked == 2);
        assert!((big.semi_axes[0] - 1.05).abs() < 1e-12);
        let (same, info) =
            enlarge_to_silhouettes(&e, &rays[..1], &EnlargementParams { margin: 1.0 }).unwrap();
        assert_eq!((info.factor, same.semi_axes), (1.0, e.semi_axes));
        assert!(matches!(
            enlarge_to_silhouettes(&e, &[], &EnlargementParams::default()),
            Err(PreshapeError::EmptyInput { .. })
        ));
        assert!(matches!(
            enlarge_to_contain(&e, &[e.center], 1.0),
            Err(PreshapeError::InvalidParameter { .. })
        ));
    }
}
