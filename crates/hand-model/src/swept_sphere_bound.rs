//! Conservative swept-sphere bounds of collision shapes: a cheap lower bound on the distance
//! between two shapes, so distance queries can skip pairs that cannot touch (or cannot beat
//! the best distance so far) without a parry query.

use crate::parry_bridge::from_parry_point;
use grasp_core::{Point3, Pose, Vector3};

use crate::collision_geometry::CollisionShape;

/// The points within `radius` (m) of the segment `a`–`b` (link frame, m): a set that holds
/// the shape it bounds. Exact for balls and capsules; for a cylinder, the capsule with the
/// cylinder's axis and radius (it holds the cylinder; it exceeds it only by the end caps);
/// for any other shape, its bounding sphere (`a = b`). Built by [`of`](Self::of) or
/// [`new`](Self::new) and moved by [`placed`](Self::placed); the fields are read through
/// accessors, so the enclosing-sphere extent kept beside them stays consistent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweptSphereBound {
    /// One end of the core segment (link frame, m).
    a: Point3,
    /// The other end (link frame, m).
    b: Point3,
    /// Radius around the segment (m).
    radius: f64,
    /// For a box: its frame (in the bound's frame) and half extents (m), for the tighter
    /// separating-axis bound of [`lower_bound_to`](Self::lower_bound_to).
    cuboid: Option<(Pose, Vector3)>,
    /// Half the segment's length plus the radius: the radius of the enclosing sphere about
    /// the segment's midpoint (m), kept so the screen's fast path needs one square root.
    extent: f64,
}

impl SweptSphereBound {
    /// How far (m) a computed bound may exceed the exact distance by rounding (about 1e-10
    /// for near-parallel segments): screens that skip a pair whose bound is above a limit
    /// allow this much, so shapes touching exactly are never screened out.
    pub const SLACK: f64 = 1e-9;

    /// The bound of `shape` in its link's frame.
    pub fn of(shape: &CollisionShape) -> Self {
        let s = shape.shape.as_ref();
        if let Some(c) = s.as_cylinder() {
            // parry cylinders run along their local y axis.
            let h = Vector3::new(0.0, c.half_height, 0.0);
            return Self::new(
                shape.origin * Point3::from(-h),
                shape.origin * Point3::from(h),
                c.radius,
                None,
            );
        }
        if let Some(c) = s.as_capsule() {
            return Self::new(
                shape.origin * from_parry_point(c.segment.a),
                shape.origin * from_parry_point(c.segment.b),
                c.radius,
                None,
            );
        }
        let sphere = s.compute_local_bounding_sphere();
        let centre = shape.origin * from_parry_point(sphere.center);
        let cuboid = s.as_cuboid().map(|c| {
            (
                shape.origin,
                Vector3::new(c.half_extents.x, c.half_extents.y, c.half_extents.z),
            )
        });
        Self::new(centre, centre, sphere.radius, cuboid)
    }

    /// The bound of segment `a`–`b` swept by a sphere of `radius`, with the box `cuboid`
    /// (frame, half extents) it holds, if any.
    pub fn new(a: Point3, b: Point3, radius: f64, cuboid: Option<(Pose, Vector3)>) -> Self {
        Self {
            a,
            b,
            radius,
            cuboid,
            extent: 0.5 * (b - a).norm() + radius,
        }
    }

    /// One end of the core segment (m, in the bound's frame).
    pub fn a(&self) -> Point3 {
        self.a
    }

    /// The other end of the core segment (m).
    pub fn b(&self) -> Point3 {
        self.b
    }

    /// The radius around the segment (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// For a box: its frame (in the bound's frame) and half extents (m).
    pub fn cuboid(&self) -> Option<(Pose, Vector3)> {
        self.cuboid
    }

    /// The lowest point along the unit direction `up` of the region the bound holds, as a
    /// point and a radius to subtract: for a box, its lowest corner (radius 0); otherwise the
    /// lower end of the core segment and the bound's radius. `p · up − r` is the region's
    /// lowest height along `up` (exact for boxes, balls and capsules; for other shapes the
    /// lowest point of their bound).
    pub fn lowest_along(&self, up: &Vector3) -> (Point3, f64) {
        match self.cuboid {
            Some((frame, half)) => {
                let mut lowest = frame * Point3::from(-half);
                for corner in 1..8 {
                    let s = |bit: usize| if corner >> bit & 1 == 1 { 1.0 } else { -1.0 };
                    let p = frame * Point3::new(s(0) * half.x, s(1) * half.y, s(2) * half.z);
                    if p.coords.dot(up) < lowest.coords.dot(up) {
                        lowest = p;
                    }
                }
                (lowest, 0.0)
            }
            None => {
                let end = if self.a.coords.dot(up) <= self.b.coords.dot(up) {
                    self.a
                } else {
                    self.b
                };
                (end, self.radius)
            }
        }
    }

    /// The bound moved by `pose` (e.g. from its link frame into the palm frame).
    pub fn placed(&self, pose: &Pose) -> Self {
        Self {
            a: pose * self.a,
            b: pose * self.b,
            radius: self.radius,
            cuboid: self.cuboid.map(|(frame, half)| (pose * frame, half)),
            // A rigid motion keeps the segment's length.
            extent: self.extent,
        }
    }

    /// A lower bound (m, ≥ 0) on the distance between the shapes two bounds in one frame
    /// hold: the distance between the core segments minus both radii; against a box, also
    /// the largest gap along one of the box's axes between the box and the other's segment
    /// (minus its radius) — a separating-axis bound, tight for a flat palm.
    pub fn lower_bound_to(&self, other: &Self) -> f64 {
        // The enclosing spheres first: if they are apart, their gap is a (weaker) bound and
        // the segment distance is not needed.
        let (ca, cb) = (
            Point3::from((self.a.coords + self.b.coords) * 0.5),
            Point3::from((other.a.coords + other.b.coords) * 0.5),
        );
        let gap = (ca - cb).norm() - self.extent - other.extent;
        if gap > 0.0 {
            return gap;
        }
        let mut lower =
            segment_distance(&self.a, &self.b, &other.a, &other.b) - self.radius - other.radius;
        for (bx, seg) in [(self, other), (other, self)] {
            if let Some((frame, half)) = bx.cuboid
                && seg.cuboid.is_none()
            {
                let inv = frame.inverse();
                let (a, b) = (inv * seg.a, inv * seg.b);
                for i in 0..3 {
                    let gap = (a[i].min(b[i]) - half[i]).max(-half[i] - a[i].max(b[i]));
                    lower = lower.max(gap - seg.radius);
                }
            }
        }
        lower.max(0.0)
    }
}

/// The distance (m) between segments `p1`–`q1` and `p2`–`q2` (degenerate segments are
/// points), by the clamped closest-point parameters of Ericson, *Real-Time Collision
/// Detection*, Sec. 5.1.9.
pub fn segment_distance(p1: &Point3, q1: &Point3, p2: &Point3, q2: &Point3) -> f64 {
    const EPS: f64 = 1e-18;
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parry_bridge::{parry, to_parry_pose};
    use grasp_core::{Translation3, UnitQuaternion};
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = Point3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
    }

    fn pose() -> impl Strategy<Value = Pose> {
        (point(), -3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64).prop_map(|(t, a, b, c)| {
            Pose::from_parts(
                Translation3::from(t.coords * 0.1),
                UnitQuaternion::from_euler_angles(a, b, c),
            )
        })
    }

    proptest! {
        #[test]
        fn segment_distance_is_the_sampled_minimum(p1 in point(), q1 in point(), p2 in point(), q2 in point()) {
            let d = segment_distance(&p1, &q1, &p2, &q2);
            let mut sampled = f64::INFINITY;
            let n = 200;
            for i in 0..=n {
                let x = p1 + (q1 - p1) * (i as f64 / n as f64);
                for j in 0..=n {
                    let y = p2 + (q2 - p2) * (j as f64 / n as f64);
                    sampled = sampled.min((x - y).norm());
                }
            }
            // Never above a sampled pair; the sampling step bounds the gap.
            prop_assert!(d <= sampled + 1e-12, "{} > {}", d, sampled);
            prop_assert!(sampled - d <= 2.0 * 2.0 * 3f64.sqrt() / n as f64, "{} vs {}", d, sampled);
            prop_assert!((d - segment_distance(&q2, &p2, &q1, &p1)).abs() < 1e-12);
        }

        #[test]
        fn the_bound_never_exceeds_parrys_distance(
            pa in pose(), pb in pose(),
            ra in 0.001..0.02f64, ha in 0.001..0.03f64,
            rb in 0.001..0.02f64, hb in 0.001..0.03f64,
            kinds in 0usize..9,
        ) {
            let make = |kind: usize, r: f64, h: f64| -> CollisionShape {
                // kinds: 0 cylinder, 1 ball, 2 flat box
                let shape = match kind {
                    0 => parry::shape::SharedShape::cylinder(h, r),
                    1 => parry::shape::SharedShape::ball(r),
                    _ => parry::shape::SharedShape::cuboid(r, h, 0.5 * r),
                };
                CollisionShape {
                    link: 0,
                    origin: Pose::translation(0.01, 0.0, 0.0),
                    shape,
                    source: crate::ShapeSource::Sphere { radius: 0.01 },
                }
            };
            let (sa, sb) = (make(kinds / 3, ra, ha), make(kinds % 3, rb, hb));
            let (ba, bb) = (SweptSphereBound::of(&sa), SweptSphereBound::of(&sb));
            let lower = ba.placed(&pa).lower_bound_to(&bb.placed(&pb));
            let exact = parry::query::distance(
                &to_parry_pose(&(pa * sa.origin)),
                sa.shape.as_ref(),
                &to_parry_pose(&(pb * sb.origin)),
                sb.shape.as_ref(),
            )
            .unwrap()
            .distance;
            prop_assert!(lower <= exact + 1e-9, "bound {} > distance {}", lower, exact);
        }
    }

    #[test]
    fn parallel_cylinders_are_bounded_exactly_beside_each_other() {
        let cyl = |x: f64| CollisionShape {
            link: 0,
            origin: Pose::translation(x, 0.0, 0.0),
            shape: parry::shape::SharedShape::cylinder(0.02, 0.0085),
            source: crate::ShapeSource::Sphere { radius: 0.01 },
        };
        let (a, b) = (
            SweptSphereBound::of(&cyl(0.0)),
            SweptSphereBound::of(&cyl(0.018)),
        );
        let d = a.lower_bound_to(&b);
        assert!((d - 0.001).abs() < 1e-12, "{d}");
    }

    #[test]
    fn lowest_along_is_the_box_corner_or_the_capsule_end() {
        let capsule = SweptSphereBound::new(
            Point3::new(0.0, 0.0, 0.1),
            Point3::new(0.0, 0.0, -0.2),
            0.01,
            None,
        );
        let (p, r) = capsule.lowest_along(&Vector3::z());
        assert!((p.z - r + 0.21).abs() < 1e-12);
        let tilted = Pose::from_parts(
            Translation3::new(0.0, 0.0, 1.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_4),
        );
        let boxed = SweptSphereBound::new(
            Point3::origin(),
            Point3::origin(),
            0.5,
            Some((tilted, Vector3::new(0.1, 0.2, 0.3))),
        );
        let (p, r) = boxed.lowest_along(&Vector3::z());
        // The lowest corner of a box turned 45° about x: z = 1 − (0.2 + 0.3) / √2.
        assert_eq!(r, 0.0);
        assert!((p.z - (1.0 - 0.5 / 2f64.sqrt())).abs() < 1e-12, "{p}");
    }
}
