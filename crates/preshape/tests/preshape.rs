//! End-to-end tests of the preshape stage (thesis Sec. 3.2.3, 3.4.1) on analytic scenes:
//! boxes, a sphere and an elongated ellipsoid seen from pinhole cameras.

mod common;

use common::{Cam, box_corners, ellipsoid_scene, points_view, rotation, stations13};
use grasp_core::{Ellipsoid, Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use preshape::{
    EnlargementParams, PolyhedronParams, PreshapeError, PreshapeParams, ViewCone, bounding_planes,
    enlarge_to_contain, enlarge_to_silhouettes, initial_grasp, polyhedron_vertices, preshape,
};
use proptest::prelude::*;

const R: f64 = 0.05;

fn sphere_center() -> Point3 {
    Point3::new(0.02, -0.01, 0.10)
}

fn box_views(center: Point3, half: Vector3, dist: f64, six: bool) -> Vec<ViewCone> {
    let corners = box_corners(center, half);
    let mut dirs = vec![Vector3::x(), Vector3::y(), Vector3::z()];
    if six {
        dirs.extend([-Vector3::x(), -Vector3::y(), -Vector3::z()]);
    }
    dirs.iter()
        .map(|d| {
            let up = if d.z.abs() > 0.5 {
                Vector3::x()
            } else {
                Vector3::z()
            };
            points_view(&Cam::look_at(center + d * dist, center, up), &corners)
        })
        .collect()
}

#[test]
fn box_three_views_contains_corners() {
    let (c, half) = (Point3::new(0.1, -0.2, 0.3), Vector3::new(0.05, 0.04, 0.03));
    let views = box_views(c, half, 0.8, false);
    let h = bounding_planes(&views).unwrap();
    assert_eq!(h.len(), 12);
    for n in &h.normals {
        assert!((n.norm() - 1.0).abs() < 1e-14);
    }
    let p = polyhedron_vertices(&h, &PolyhedronParams::default()).unwrap();
    for corner in box_corners(c, half) {
        assert!(
            h.max_violation(&corner) <= 1e-12,
            "corner {corner} outside P"
        );
    }
    assert!(p.info.max_violation <= 1e-9 * p.info.extent);
    for v in &p.vertices {
        assert!(h.max_violation(v) <= 1e-9 * p.info.extent);
    }
    assert!(h.max_violation(&p.interior_point) < -0.5 * p.info.inscribed_radius);
    assert!(
        p.info.inscribed_radius > 0.02,
        "{}",
        p.info.inscribed_radius
    );
    assert!(p.vertices.len() >= 8);
}

#[test]
fn box_far_cameras_polyhedron_approaches_box() {
    let (c, half) = (Point3::new(0.1, -0.2, 0.3), Vector3::new(0.05, 0.04, 0.03));
    let corners = box_corners(c, half);
    for (six, dist, tol) in [
        (true, 50.0, 2e-4),
        (true, 5000.0, 2e-6),
        (false, 5000.0, 2e-6),
    ] {
        let views = box_views(c, half, dist, six);
        let h = bounding_planes(&views).unwrap();
        let p = polyhedron_vertices(&h, &PolyhedronParams::default()).unwrap();
        // Box ⊂ P, every vertex of P is within `tol` of the box and every box corner within
        // `tol` of a vertex: P → the box (Hausdorff distance → 0).
        let lo = c - half;
        let hi = c + half;
        for v in &p.vertices {
            let clamped = Point3::new(
                v.x.clamp(lo.x, hi.x),
                v.y.clamp(lo.y, hi.y),
                v.z.clamp(lo.z, hi.z),
            );
            let d = (v - clamped).norm();
            assert!(
                d < tol,
                "six={six} dist={dist}: vertex {v} is {d} m from the box"
            );
        }
        for k in &corners {
            assert!(h.max_violation(k) <= 1e-12);
            let d = p
                .vertices
                .iter()
                .map(|v| (k - v).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < tol,
                "six={six} dist={dist}: corner {k} is {d} m from P's vertices"
            );
        }
    }
}

#[test]
fn sphere_thirteen_stations() {
    let c = sphere_center();
    let sphere = Ellipsoid::sphere(c, R).unwrap();
    let cams = stations13(c, 0.6);
    let (views, rays) = ellipsoid_scene(&cams, &sphere, 160);
    let out = preshape(&views, &rays, &PreshapeParams::default()).unwrap();
    let h = &out.halfspaces;
    assert_eq!(h.len(), 52);
    // Every bounding plane is tangent to the sphere: the sphere is inside P.
    for (a, d) in h.normals.iter().zip(&h.offsets) {
        let dist = d - a.dot(&c.coords);
        assert!(dist >= R - 1e-9, "plane at {dist} m from the centre");
        assert!((dist - R).abs() < 1e-9, "plane at {dist} m, not tangent");
    }
    let p = &out.polyhedron;
    for v in &p.vertices {
        assert!(h.max_violation(v) <= 1e-9 * p.info.extent);
        assert!((v - c).norm() > R);
    }
    let e = &out.raw_ellipsoid;
    let off = e.center - c;
    assert!(off.xy().norm() < 1e-6 * R, "centre offset {off}");
    // All 13 cameras look from above: P is not symmetric about the sphere's equator, so
    // the vertex mean sits slightly high (measured 0.076 R).
    assert!(off.z > 0.0 && off.z < 0.1 * R, "centre offset {off}");
    let a = e.semi_axes;
    let mean = a.mean();
    assert!(
        a.iter().all(|x| (x / mean - 1.0).abs() < 0.05),
        "semi-axes {a}"
    );
    assert!(a[0] / a[2] < 1.08, "semi-axes {a}");
    // After enlargement the ellipsoid contains the sphere (sample its surface).
    let big = &out.ellipsoid;
    assert!(out.enlargement.factor >= 1.05 && out.enlargement.rays_checked == 13 * 160);
    let pf = out.enlargement.polyhedron_factor.unwrap();
    assert!(pf > out.enlargement.silhouette_factor, "{pf}");
    for i in 0..40 {
        for j in 0..20 {
            let u = std::f64::consts::TAU * f64::from(i) / 40.0;
            let v = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(j) / 19.0;
            let q = c + Vector3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin()) * R;
            assert!(big.normalized_radius(&q) < 1.0, "sphere point {q} outside");
        }
    }
    // Every silhouette boundary ray meets the enlarged ellipsoid.
    for (o, d) in &rays {
        assert!(big.line_scale(o, d) <= 1.0 / 1.05 + 1e-12);
    }
    // JSON round trip for the CLI's preshape.json.
    let json = serde_json::to_string(&out).unwrap();
    let back: preshape::Preshape = serde_json::from_str(&json).unwrap();
    assert_eq!(
        back.polyhedron.vertices.len(),
        out.polyhedron.vertices.len()
    );
}

#[test]
fn sphere_six_axis_views_symmetric() {
    // Views along ±x, ±y, ±z: P has the cube's symmetry, so its vertex mean is the sphere's
    // centre and its pseudo-inertia tensor is isotropic.
    let c = sphere_center();
    let sphere = Ellipsoid::sphere(c, R).unwrap();
    let cams: Vec<Cam> = [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        -Vector3::x(),
        -Vector3::y(),
        -Vector3::z(),
    ]
    .iter()
    .map(|d| {
        Cam::look_at(
            c + d * 0.6,
            c,
            if d.z.abs() > 0.5 {
                Vector3::x()
            } else {
                Vector3::z()
            },
        )
    })
    .collect();
    let (views, rays) = ellipsoid_scene(&cams, &sphere, 64);
    let out = preshape(&views, &rays, &PreshapeParams::default()).unwrap();
    assert!((out.raw_ellipsoid.center - c).norm() < 1e-6 * R);
    let a = out.raw_ellipsoid.semi_axes;
    assert!((a[0] - a[2]).abs() < 1e-9 * R, "semi-axes {a}");
    assert!(out.ellipsoid.semi_axes[2] > R);
}

fn elongated() -> Ellipsoid {
    let rot = rotation(Vector3::new(0.3, -0.7, 1.1));
    Ellipsoid::new(
        Point3::new(-0.03, 0.04, 0.12),
        rot,
        Vector3::new(0.1, 0.05, 0.03),
    )
    .unwrap()
}

#[test]
fn elongated_ellipsoid_major_axis() {
    let truth = elongated();
    let cams = stations13(truth.center, 0.8);
    let (views, rays) = ellipsoid_scene(&cams, &truth, 150);
    let out = preshape(&views, &rays, &PreshapeParams::default()).unwrap();
    let major: Vector3 = out.ellipsoid.axes.column(0).into_owned();
    let true_major: Vector3 = truth.axes.column(0).into_owned();
    let angle = major.dot(&true_major).abs().min(1.0).acos().to_degrees();
    assert!(angle < 2.0, "major axis off by {angle}°");
    assert!((out.ellipsoid.center - truth.center).norm() < 0.2 * 0.03);
    // The enlarged ellipsoid contains the true one (sample its surface).
    for i in 0..30 {
        for j in 0..15 {
            let q = truth.point_at(
                std::f64::consts::TAU * f64::from(i) / 30.0,
                -1.5 + 3.0 * f64::from(j) / 14.0,
            );
            assert!(out.ellipsoid.contains(&q));
        }
    }
}

#[test]
fn errors_are_typed() {
    let c = sphere_center();
    let sphere = Ellipsoid::sphere(c, R).unwrap();
    let cams = stations13(c, 0.6);
    let (views, rays) = ellipsoid_scene(&cams, &sphere, 16);
    let params = PreshapeParams::default();
    // One view.
    let err = preshape(&views[..1], &rays, &params).unwrap_err();
    match &err {
        PreshapeError::UnboundedPolyhedron {
            views: 1,
            needed_more: 1,
        } => {}
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("1 view") && msg.contains("at least 2") && msg.contains("1 more"),
        "{msg}"
    );
    // All cameras at one place with the same box.
    let same = vec![views[3]; 5];
    let err = preshape(&same, &rays, &params).unwrap_err();
    assert!(
        matches!(
            err,
            PreshapeError::UnboundedPolyhedron {
                views: 5,
                needed_more: 0
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("different direction"));
    // Same centre, different boxes: still a cone.
    let mut shifted = views[3];
    shifted.corner_rays = shifted
        .corner_rays
        .map(|r| r + Vector3::new(0.01, 0.0, 0.0));
    assert!(matches!(
        preshape(&[views[3], shifted], &rays, &params),
        Err(PreshapeError::UnboundedPolyhedron { .. })
    ));
    // NaN in a corner ray and in a boundary ray; zero-length ray.
    let mut bad = views.clone();
    bad[2].corner_rays[1].x = f64::NAN;
    assert!(matches!(
        preshape(&bad, &rays, &params),
        Err(PreshapeError::NonFinite { index: 2, .. })
    ));
    let mut bad_rays = rays.clone();
    bad_rays[7].1.y = f64::NAN;
    assert!(matches!(
        preshape(&views, &bad_rays, &params),
        Err(PreshapeError::NonFinite { index: 7, .. })
    ));
    bad_rays[7].1 = Vector3::zeros();
    assert!(matches!(
        preshape(&views, &bad_rays, &params),
        Err(PreshapeError::ZeroDirection { index: 7, .. })
    ));
    let mut zero = views.clone();
    zero[0].corner_rays[0] = Vector3::zeros();
    assert!(matches!(
        bounding_planes(&zero),
        Err(PreshapeError::ZeroDirection { index: 0, .. })
    ));
    // Empty inputs.
    assert!(matches!(
        preshape(&[], &rays, &params),
        Err(PreshapeError::EmptyInput { .. })
    ));
    assert!(matches!(
        preshape(&views, &[], &params),
        Err(PreshapeError::EmptyInput { .. })
    ));
    // Corner rays out of order (a bow-tie, not a box).
    let mut bow = views[0];
    bow.corner_rays.swap(1, 2);
    assert!(matches!(
        bounding_planes(&[bow]),
        Err(PreshapeError::DegenerateView { view: 0, .. })
    ));
    // Finger counts.
    for n in [0, 1, 6] {
        assert!(matches!(
            initial_grasp(&sphere, n),
            Err(PreshapeError::FingerCount { .. })
        ));
    }
    // Bad margin.
    let e = EnlargementParams { margin: 0.9 };
    assert!(matches!(
        enlarge_to_silhouettes(&sphere, &rays, &e),
        Err(PreshapeError::InvalidParameter { .. })
    ));
    assert!(matches!(
        enlarge_to_contain(&sphere, &[], 1.0),
        Err(PreshapeError::EmptyInput { .. })
    ));
}

#[test]
fn corner_order_does_not_matter() {
    let c = sphere_center();
    let sphere = Ellipsoid::sphere(c, R).unwrap();
    let (views, _) = ellipsoid_scene(&stations13(c, 0.6), &sphere, 4);
    let reversed: Vec<ViewCone> = views
        .iter()
        .map(|v| {
            let mut w = *v;
            w.corner_rays.reverse();
            w.corner_rays.rotate_left(1);
            w
        })
        .collect();
    let h1 = bounding_planes(&views).unwrap();
    let h2 = bounding_planes(&reversed).unwrap();
    for (a1, d1) in h1.normals.iter().zip(&h1.offsets) {
        assert!(
            h2.normals
                .iter()
                .zip(&h2.offsets)
                .any(|(a2, d2)| (a1 - a2).norm() < 1e-12 && (d1 - d2).abs() < 1e-12)
        );
    }
}

#[test]
fn initial_grasp_on_sphere_and_ellipsoid() {
    let c = sphere_center();
    let sphere = Ellipsoid::sphere(c, R).unwrap();
    let g = initial_grasp(&sphere, 3).unwrap();
    let major: Vector3 = sphere.axes.column(0).into_owned();
    for (k, (p, n)) in g.iter().enumerate() {
        assert!(((p - c).norm() - R).abs() < 1e-12);
        assert!(
            (p - c).dot(&major).abs() < 1e-12,
            "finger {k} off the equator plane"
        );
        assert!((n - (p - c) / R).norm() < 1e-12);
        let (q, _) = g[(k + 1) % 3];
        let angle = (p - c).angle(&(q - c)).to_degrees();
        assert!((angle - 120.0).abs() < 1e-9, "{angle}");
    }
    let e = elongated();
    let g = initial_grasp(&e, 4).unwrap();
    let e1: Vector3 = e.axes.column(1).into_owned();
    let e2: Vector3 = e.axes.column(2).into_owned();
    let expect = [e1 * 0.05, e2 * 0.03, -e1 * 0.05, -e2 * 0.03];
    for ((p, n), x) in g.iter().zip(expect) {
        assert!((e.normalized_radius(p) - 1.0).abs() < 1e-12);
        assert!((p - e.center).dot(&e.axes.column(0)).abs() < 1e-12);
        assert!((p - (e.center + x)).norm() < 1e-12);
        assert!((n.norm() - 1.0).abs() < 1e-12 && n.dot(&(p - e.center)) > 0.0);
    }
    let g5 = initial_grasp(&e, 5).unwrap();
    assert_eq!(g5.len(), 5);
    assert!((g5[0].0 - (e.center + e1 * 0.05)).norm() < 1e-12);
}

#[test]
fn enlarge_to_contain_points() {
    let e = Ellipsoid::new(
        Point3::new(1.0, 2.0, 3.0),
        Matrix3::identity(),
        Vector3::new(0.3, 0.2, 0.1),
    )
    .unwrap();
    let pts = [Point3::new(1.0, 2.0, 3.2), Point3::new(1.1, 2.0, 3.0)];
    let (big, info) = enlarge_to_contain(&e, &pts, 1.1).unwrap();
    assert!((info.required_factor - 2.0).abs() < 1e-12 && info.worst_point == 0);
    assert!((big.semi_axes - e.semi_axes * 2.2).norm() < 1e-12);
    assert!(pts.iter().all(|p| big.contains(p)));
}

fn iso_strategy() -> impl Strategy<Value = Isometry3> {
    (
        prop::array::uniform3(-3.0..3.0f64),
        prop::array::uniform3(-2.0..2.0f64),
    )
        .prop_map(|(aa, t)| {
            Isometry3::from_parts(
                Translation3::new(t[0], t[1], t[2]),
                UnitQuaternion::from_scaled_axis(Vector3::from(aa)),
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Moving every view rigidly moves P's vertices and the ellipsoid the same way.
    #[test]
    fn frame_invariance(iso in iso_strategy()) {
        let truth = elongated();
        let (views, rays) = ellipsoid_scene(&stations13(truth.center, 0.8), &truth, 24);
        let params = PreshapeParams::default();
        let a = preshape(&views, &rays, &params).unwrap();
        let moved: Vec<ViewCone> = views.iter().map(|v| v.transformed(&iso)).collect();
        let moved_rays: Vec<_> = rays.iter().map(|(o, d)| (iso * o, iso * d)).collect();
        let b = preshape(&moved, &moved_rays, &params).unwrap();
        let tol = 1e-8 * a.polyhedron.info.extent;
        prop_assert_eq!(a.polyhedron.vertices.len(), b.polyhedron.vertices.len());
        for v in &a.polyhedron.vertices {
            let w = iso * v;
            let d = b.polyhedron.vertices.iter().map(|u| (u - w).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!(d < tol, "vertex moved by {d}");
        }
        prop_assert!((iso * a.ellipsoid.center - b.ellipsoid.center).norm() < tol);
        prop_assert!((a.ellipsoid.semi_axes - b.ellipsoid.semi_axes).norm() < 1e-8 * a.ellipsoid.semi_axes[0]);
        let ra = iso.rotation.to_rotation_matrix().into_inner() * a.ellipsoid.axes;
        for k in 0..3 {
            prop_assert!(ra.column(k).dot(&b.ellipsoid.axes.column(k)).abs() > 1.0 - 1e-8);
        }
    }
}
