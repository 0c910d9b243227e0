//! The reticulum's attraction centre (Sec. 3.3: the points are pulled towards the object's
//! centre), chosen inside the visual hull.

use grasp_core::{Ellipsoid, Point3, VisualHull};

/// The reticulum's attraction centre: the silhouettes' centroid, or — when it lies outside
/// the hull, as it can under a flat object where the table cuts the hull (the cameras see
/// the object from above, so the centroid of its silhouettes sinks towards the table) — the
/// first point straight above it that is inside, in 0.5 mm steps up to the ellipsoid's top.
/// Where none is, the centroid as it is (the reconstruction then says it is outside).
pub fn attraction_centre<H: VisualHull + ?Sized>(
    ellipsoid: &Ellipsoid,
    centroid: Point3,
    hull: &H,
) -> Point3 {
    if hull.contains(&centroid) {
        return centroid;
    }
    let top = ellipsoid.center.z + ellipsoid.semi_axes[0];
    let mut p = centroid;
    while p.z < top {
        p.z += 5e-4;
        if hull.contains(&p) {
            return p;
        }
    }
    centroid
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat slab as the hull: inside for 0.01 ≤ z ≤ 0.02, |x|, |y| ≤ 0.05 (m).
    struct Slab;
    impl VisualHull for Slab {
        fn contains(&self, p: &Point3) -> bool {
            (0.01..=0.02).contains(&p.z) && p.x.abs() <= 0.05 && p.y.abs() <= 0.05
        }
    }

    #[test]
    fn a_centroid_below_the_hull_is_raised_into_it() {
        let e = Ellipsoid::sphere(Point3::new(0.0, 0.0, 0.015), 0.08).unwrap();
        let inside = Point3::new(0.0, 0.0, 0.015);
        assert_eq!(attraction_centre(&e, inside, &Slab), inside);
        let below = Point3::new(0.01, 0.0, 0.002);
        let raised = attraction_centre(&e, below, &Slab);
        assert!(Slab.contains(&raised), "{raised}");
        assert!((raised.z - 0.01).abs() <= 5e-4 && raised.x == below.x);
        // Nothing inside above it: the centroid as it was.
        let aside = Point3::new(0.2, 0.0, 0.0);
        assert_eq!(attraction_centre(&e, aside, &Slab), aside);
    }
}
