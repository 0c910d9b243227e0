//! Via points: the filtered target sequence decimated by arc length (thesis Sec. 3.5:
//! "only the last must be reached exactly").
//!
//! Walking along the polyline of the filtered points, a point is kept when the arc length
//! since the last kept one reaches `spacing`. The first and the last points are always
//! kept; if the last kept point lies within `spacing / 2` (arc length) of the end, it is
//! replaced by the end, so no via segment is shorter than half the spacing (except a
//! sequence whose whole length is).

use grasp_core::Point3;

use crate::error::PlannerError;

/// Indices (into `points`, increasing) of the via points for `spacing` (m, > 0); written
/// into `out` (cleared first). An empty `points` gives an empty `out`.
pub fn via_point_indices(
    points: &[Point3],
    spacing: f64,
    out: &mut Vec<usize>,
) -> Result<(), PlannerError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "via_spacing",
            value: spacing,
            expected: "finite and > 0 m",
        });
    }
    out.clear();
    if points.is_empty() {
        return Ok(());
    }
    out.push(0);
    let last = points.len() - 1;
    let mut since = 0.0;
    let mut arc_at_kept = 0.0;
    let mut arc = 0.0;
    for i in 1..=last {
        let d = (points[i] - points[i - 1]).norm();
        arc += d;
        since += d;
        if i < last && since >= spacing {
            out.push(i);
            arc_at_kept = arc;
            since = 0.0;
        }
    }
    if last > 0 {
        if out.len() > 1 && arc - arc_at_kept < 0.5 * spacing {
            *out.last_mut().expect("non-empty") = last;
        } else {
            out.push(last);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_by_arc_length() {
        let pts: Vec<Point3> = (0..=20)
            .map(|i| Point3::new(0.001 * i as f64, 0.0, 0.0))
            .collect();
        let mut out = vec![];
        via_point_indices(&pts, 0.0045, &mut out).unwrap();
        assert_eq!(out, vec![0, 5, 10, 15, 20]);
        via_point_indices(&pts, 0.0055, &mut out).unwrap();
        // 0, 6, 12, 18 — then 18 is 2 mm (< 2.75 mm) from the end and is replaced by 20.
        assert_eq!(out, vec![0, 6, 12, 20]);
        via_point_indices(&pts[..1], 0.005, &mut out).unwrap();
        assert_eq!(out, vec![0]);
        via_point_indices(&pts[..3], 0.005, &mut out).unwrap();
        assert_eq!(out, vec![0, 2]);
        assert!(via_point_indices(&pts, 0.0, &mut out).is_err());
    }
}
