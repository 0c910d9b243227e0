//! Integration tests of the reticulum reconstruction against analytic hull oracles
//! (sphere, axis-aligned ellipsoid, axis-aligned box) with exact membership tests.

use std::sync::Arc;
use std::time::Duration;

use grasp_core::{Ellipsoid, Matrix3, Point3, SurfaceGrid, Vector3, VisualHull};
use proptest::prelude::*;
use recon::{
    Observers, ReconError, ReconInfo, ReconParams, ReconReport, Reconstruction, Reticulum,
    SnapshotSlot, SpringIntegration, StopReason, bisect_to_hull, mesh_export,
};

/// A solid sphere.
struct Sphere {
    c: Point3,
    r: f64,
}
impl VisualHull for Sphere {
    fn contains(&self, p: &Point3) -> bool {
        (p - self.c).norm_squared() <= self.r * self.r
    }
}
impl Sphere {
    fn distance(&self, p: &Point3) -> f64 {
        ((p - self.c).norm() - self.r).abs()
    }
}

/// A solid axis-aligned ellipsoid with semi-axes `a`.
struct AxisEllipsoid {
    c: Point3,
    a: Vector3,
}
impl VisualHull for AxisEllipsoid {
    fn contains(&self, p: &Point3) -> bool {
        (p - self.c).component_div(&self.a).norm_squared() <= 1.0
    }
}
impl AxisEllipsoid {
    /// First-order distance |g| / |∇g|, g = Σ (x_i/a_i)² − 1 (exact to O(d²)).
    fn distance(&self, p: &Point3) -> f64 {
        let x = p - self.c;
        let g = x.component_div(&self.a).norm_squared() - 1.0;
        let grad = 2.0 * x.component_div(&self.a.component_mul(&self.a));
        g.abs() / grad.norm()
    }
}

/// A solid axis-aligned box with half extents `h`.
struct AxisBox {
    c: Point3,
    h: Vector3,
}
impl VisualHull for AxisBox {
    fn contains(&self, p: &Point3) -> bool {
        let x = p - self.c;
        (0..3).all(|i| x[i].abs() <= self.h[i])
    }
}
impl AxisBox {
    /// Exact unsigned distance to the box surface.
    fn distance(&self, p: &Point3) -> f64 {
        let x = p - self.c;
        let q = x.abs() - self.h;
        let outside = q.map(|v| v.max(0.0)).norm();
        let inside = q.max().min(0.0);
        (outside + inside).abs()
    }
}

/// A hull with nothing inside.
struct Nothing;
impl VisualHull for Nothing {
    fn contains(&self, _: &Point3) -> bool {
        false
    }
}

fn run<H: VisualHull>(
    start: &Ellipsoid,
    centroid: Point3,
    hull: &H,
    params: ReconParams,
) -> (Reconstruction, ReconInfo) {
    let mut r = Reconstruction::new(start, centroid, hull, params).expect("valid input");
    let info = r.run(hull, Observers::default());
    (r, info)
}

fn mean_max(d: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut s, mut m, mut n) = (0.0, 0.0f64, 0usize);
    for v in d {
        s += v;
        m = m.max(v);
        n += 1;
    }
    (s / n as f64, m)
}

fn sphere_case() -> (Sphere, Ellipsoid) {
    let c = Point3::new(0.01, -0.02, 0.3);
    (Sphere { c, r: 0.05 }, Ellipsoid::sphere(c, 0.07).unwrap())
}

#[test]
fn sphere_converges_onto_the_hull_with_thesis_parameters() {
    let (hull, start) = sphere_case();
    let (rec, info) = run(&start, hull.c, &hull, ReconParams::default());
    assert!(info.converged, "{info:?}");
    assert_eq!(info.reason, StopReason::Equilibrium);
    assert_eq!((info.requested_points, info.points), (1500, 1523));
    let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
    eprintln!(
        "sphere: iterations {} mean {:.3} µm max {:.3} µm crossings {} dt {:.3e}",
        info.iterations,
        mean * 1e6,
        max * 1e6,
        info.crossings,
        info.dt
    );
    assert!(mean <= 1e-3, "mean distance {mean}");
    assert!(max <= 1e-4, "max distance {max}");
    assert!(info.iterations < 500, "{}", info.iterations);
    // The bisection reference lands on the same radial projection.
    let init = rec.reticulum().initial_positions(&start);
    let bis = bisect_to_hull(&init, &hull.c, &hull, 1e-6).unwrap();
    let (bmean, bmax) = mean_max(bis.iter().map(|p| hull.distance(p)));
    assert!(bmax <= 1e-6, "bisection {bmean} {bmax}");
    let (dmean, _) = mean_max(bis.iter().zip(rec.positions()).map(|(a, b)| (a - b).norm()));
    assert!(dmean < 1e-4, "recon vs bisection {dmean}");
}

/// The implicit springs (faer's sparse Cholesky, factored once) reach the same equilibrium
/// in the same number of steps on the sphere, at two sizes of the reticulum: at the
/// attraction-limited step the springs are far from stiff, so the two schemes differ only
/// by O(dt²) per step, and the steps are set by the displacement cap and the α bisection.
#[test]
fn implicit_springs_reach_the_same_equilibrium_in_the_same_steps() {
    let (hull, start) = sphere_case();
    for n_points in [402, 1500] {
        let explicit = ReconParams {
            n_points,
            ..ReconParams::default()
        };
        let implicit = ReconParams {
            spring_integration: SpringIntegration::Implicit,
            ..explicit.clone()
        };
        let (a, ia) = run(&start, hull.c, &hull, explicit);
        let (b, ib) = run(&start, hull.c, &hull, implicit);
        assert!(ia.converged && ib.converged, "{ia:?} {ib:?}");
        assert_eq!(ia.iterations, ib.iterations);
        let (_, gap) = mean_max(
            a.positions()
                .iter()
                .zip(b.positions())
                .map(|(p, q)| (p - q).norm()),
        );
        let (_, off) = mean_max(b.positions().iter().map(|p| hull.distance(p)));
        assert!(
            gap < 1e-5,
            "n_s {n_points}: the two surfaces differ by {gap} m"
        );
        assert!(off <= 1e-4, "n_s {n_points}: {off} m off the sphere");
    }
}

#[test]
fn ellipsoid_and_box_accuracy() {
    let c = Point3::new(-0.1, 0.05, 0.2);
    let a = Vector3::new(0.06, 0.04, 0.03);
    let hull = AxisEllipsoid { c, a };
    let start = Ellipsoid::new(c, Matrix3::identity(), a)
        .unwrap()
        .scaled(1.4)
        .unwrap();
    let (rec, info) = run(&start, c, &hull, ReconParams::default());
    assert!(info.converged, "{info:?}");
    let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
    eprintln!(
        "ellipsoid: iterations {} mean {:.3} µm max {:.3} µm",
        info.iterations,
        mean * 1e6,
        max * 1e6
    );
    assert!(mean <= 1e-4 && max <= 1e-3, "{mean} {max}");

    let h = Vector3::new(0.04, 0.03, 0.02);
    let hull = AxisBox { c, h };
    let start = Ellipsoid::new(c, Matrix3::identity(), h * (3f64.sqrt() * 1.1)).unwrap();
    let (rec, info) = run(&start, c, &hull, ReconParams::default());
    assert!(info.converged, "{info:?}");
    let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
    eprintln!(
        "box: iterations {} mean {:.3} µm max {:.3} µm",
        info.iterations,
        mean * 1e6,
        max * 1e6
    );
    assert!(mean <= 1e-4 && max <= 1e-3, "{mean} {max}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]
    #[test]
    fn every_point_ends_within_a_pixel_of_the_boundary(
        r in 0.02f64..0.08,
        scale in 1.15f64..1.8,
        cx in -0.2f64..0.2,
        cz in -0.2f64..0.2,
        off in -0.3f64..0.3,
    ) {
        let c = Point3::new(cx, 0.1, cz);
        let hull = Sphere { c, r };
        // Centroid estimate off-centre by up to 30 % of the radius.
        let centroid = c + Vector3::new(off * r, -0.5 * off * r, 0.2 * r);
        let start = Ellipsoid::new(c, Matrix3::identity(), Vector3::new(r * scale * 1.2, r * scale, r * scale)).unwrap();
        let params = ReconParams { n_points: 402, ..ReconParams::default() };
        let (rec, info) = run(&start, centroid, &hull, params);
        prop_assert!(info.converged);
        let worst = rec.positions().iter().map(|p| hull.distance(p)).fold(0.0, f64::max);
        prop_assert!(worst <= 1e-3, "worst {}", worst);
    }
}

#[test]
fn identical_input_gives_bit_identical_points() {
    let (hull, start) = sphere_case();
    let centroid = hull.c + Vector3::new(0.005, 0.0, -0.003);
    let (a, ia) = run(&start, centroid, &hull, ReconParams::default());
    let (b, ib) = run(&start, centroid, &hull, ReconParams::default());
    assert_eq!(ia.iterations, ib.iterations);
    let bits = |r: &Reconstruction| -> Vec<u64> {
        r.positions()
            .iter()
            .flat_map(|p| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn reticulum_topology() {
    let r = Reticulum::new(1500).unwrap();
    let n = r.n_meridians();
    assert_eq!(
        (n, r.n_parallels(), r.len(), r.requested_points()),
        (39, 39, 1523, 1500)
    );
    assert_eq!(Reticulum::new(402).unwrap().len(), 402);
    for p in 0..n * n {
        assert_eq!(r.neighbours(p).len(), 4);
    }
    let south: Vec<usize> = r.neighbours(r.south_pole()).to_vec();
    let north: Vec<usize> = r.neighbours(r.north_pole()).to_vec();
    assert_eq!(south, (0..n).collect::<Vec<_>>());
    assert_eq!(north, ((n - 1) * n..n * n).collect::<Vec<_>>());
    // Cross neighbours in the thesis' order, meridians wrapping.
    assert_eq!(
        r.neighbours(r.index(5, 0)),
        &[
            r.index(4, 0),
            r.index(5, 1),
            r.index(6, 0),
            r.index(5, n - 1)
        ]
    );
    assert_eq!(r.neighbours(r.index(0, 3))[0], r.south_pole());
    assert_eq!(r.neighbours(r.index(n - 1, 3))[2], r.north_pole());
    for p in 0..r.len() {
        for &q in r.neighbours(p) {
            assert!(r.neighbours(q).contains(&p));
        }
    }
    // Equal-area latitude law: sin v uniformly spaced, symmetric about the equator.
    let lat = r.latitudes();
    for i in 0..n {
        assert!((lat[i].sin() - (-1.0 + 2.0 * (i + 1) as f64 / (n + 1) as f64)).abs() < 1e-12);
        assert!((lat[i] + lat[n - 1 - i]).abs() < 1e-12);
    }
    // Pole gaps are wider than equatorial gaps (points thinned at the poles).
    assert!(lat[1] - lat[0] > 2.0 * (lat[n / 2 + 1] - lat[n / 2]));
    // Initial positions on the ellipsoid; poles on the major axis.
    let e = Ellipsoid::new(
        Point3::new(1.0, 2.0, 3.0),
        Matrix3::identity(),
        Vector3::new(0.1, 0.3, 0.2),
    )
    .unwrap();
    let pts = r.initial_positions(&e);
    for p in &pts {
        assert!((e.normalized_radius(p) - 1.0).abs() < 1e-12);
    }
    assert!((pts[r.north_pole()] - Point3::new(1.0, 2.3, 3.0)).norm() < 1e-12);
    // The real count is reported by the run.
    let hull = Sphere {
        c: e.center,
        r: 0.05,
    };
    let p = ReconParams {
        n_points: 1000,
        max_iterations: 0,
        ..ReconParams::default()
    };
    let (_, info) = run(&e, e.center, &hull, p);
    assert_eq!((info.requested_points, info.points), (1000, 32 * 32 + 2));
}

#[test]
fn normals_triangulation_and_volume_centroid() {
    let c = Point3::new(0.0, 0.0, 0.1);
    let hull = AxisEllipsoid {
        c,
        a: Vector3::new(0.06, 0.04, 0.03),
    };
    let start = Ellipsoid::new(c, Matrix3::identity(), hull.a)
        .unwrap()
        .scaled(1.3)
        .unwrap();
    let (mut rec, info) = run(
        &start,
        c + Vector3::new(0.01, 0.0, 0.0),
        &hull,
        ReconParams::default(),
    );
    assert!(info.converged);
    let (vol, cen) = rec.volume_and_centroid();
    let cen = cen.unwrap();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * hull.a.x * hull.a.y * hull.a.z;
    eprintln!(
        "ellipsoid volume {vol:.4e} vs {exact:.4e}; centroid error {:.3e}",
        (cen - c).norm()
    );
    assert!(
        vol > 0.0 && (vol - exact).abs() / exact < 0.02,
        "{vol} {exact}"
    );
    assert!((cen - c).norm() < 5e-4, "{cen}");
    let pts = rec.positions().to_vec();
    let normals = rec.normals().to_vec();
    let mut worst: f64 = 1.0;
    for (p, n) in pts.iter().zip(&normals) {
        assert!((n.norm() - 1.0).abs() < 1e-12);
        assert!(n.dot(&(p - cen)) > 0.0);
        let x = p - c;
        let truth = x.component_div(&hull.a.component_mul(&hull.a)).normalize();
        worst = worst.min(n.dot(&truth));
    }
    eprintln!("ellipsoid normals: worst cos to the true normal {worst:.4}");
    assert!(worst > 0.95, "{worst}");

    // Closed, consistently oriented: every directed edge appears once, its reverse once.
    let tris = rec.reticulum().triangles();
    let mut edges = std::collections::HashMap::new();
    for t in &tris {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1);
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} unmatched");
    }
    let v = pts.len() as i64;
    assert_eq!(
        v - (edges.len() / 2) as i64 + tris.len() as i64,
        2,
        "Euler characteristic"
    );

    // A sphere reticulum: signed volume ≈ (4/3)πr³ and volume centroid = centre.
    let (hull, start) = sphere_case();
    let (rec, _) = run(&start, hull.c, &hull, ReconParams::default());
    let (vol, cen) = rec.volume_and_centroid();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * hull.r.powi(3);
    eprintln!("sphere volume relative error {:.3e}", (vol - exact) / exact);
    assert!((vol - exact).abs() / exact < 0.01);
    assert!((cen.unwrap() - hull.c).norm() < 1e-5);
}

#[test]
fn ply_and_obj_round_trip() {
    let (hull, start) = sphere_case();
    let p = ReconParams {
        n_points: 102,
        ..ReconParams::default()
    };
    let (mut rec, _) = run(&start, hull.c, &hull, p);
    let pts = rec.positions().to_vec();
    let nrm = rec.normals().to_vec();
    let tris = rec.reticulum().triangles();
    let mut ply = Vec::new();
    mesh_export::write_ply(&mut ply, &pts, &nrm, &tris).unwrap();
    let ply = String::from_utf8(ply).unwrap();
    assert!(ply.starts_with("ply\nformat ascii 1.0\n"));
    assert!(ply.contains("element vertex 102\n"));
    assert!(ply.contains(&format!("element face {}\n", 2 * 10 * 10)));
    let body: Vec<&str> = ply.split("end_header\n").nth(1).unwrap().lines().collect();
    assert_eq!(body.len(), 102 + 200);
    let first: Vec<f64> = body[0].split(' ').map(|s| s.parse().unwrap()).collect();
    assert_eq!(first.len(), 6);
    assert!((Point3::new(first[0], first[1], first[2]) - pts[0]).norm() < 1e-12);
    assert!(body[102].starts_with("3 "));

    // Read back: the same points, normals and triangles, and each point's neighbours are
    // the vertices it shares a triangle edge with.
    let dir = std::env::temp_dir().join(format!("recon_ply_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("surface.ply");
    std::fs::write(&path, &ply).unwrap();
    let back = recon::mesh_import::read_surface_ply(&path).unwrap();
    assert_eq!(back.triangles, tris);
    assert_eq!(back.grid.len(), 102);
    for i in 0..102 {
        assert!((back.grid.points[i] - pts[i]).norm() < 1e-12);
        assert!((back.grid.normals[i].into_inner() - nrm[i].into_inner()).norm() < 1e-12);
    }
    let t = tris[7];
    assert!(back.grid.neighbours[t[0]].contains(&t[1]));
    assert!(back.grid.neighbours[t[2]].contains(&t[0]));
    // Files that are not a reticulum are typed errors naming the problem.
    let no_normals = ply.replace("property double nx\n", "");
    for (text, needle) in [
        ("solid cube\n".to_string(), "not a PLY"),
        (no_normals, "nx"),
        (ply.replacen("\n3 ", "\n4 1 ", 1), "4 vertices"),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = match recon::mesh_import::read_surface_ply(&path) {
            Ok(_) => panic!("{needle}: read as a surface"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(needle) || e.contains("not a PLY"), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();

    let mut obj = Vec::new();
    mesh_export::write_obj(&mut obj, &pts, &nrm, &tris).unwrap();
    let obj = String::from_utf8(obj).unwrap();
    let count = |prefix: &str| obj.lines().filter(|l| l.starts_with(prefix)).count();
    assert_eq!((count("v "), count("vn "), count("f ")), (102, 102, 200));
    let max_index = obj
        .lines()
        .filter(|l| l.starts_with("f "))
        .flat_map(|l| {
            l[2..]
                .split(' ')
                .map(|t| t.split("//").next().unwrap().parse::<usize>().unwrap())
        })
        .max()
        .unwrap();
    assert_eq!(max_index, 102);
    assert!(matches!(
        mesh_export::write_obj(Vec::new(), &pts, &nrm[..5], &tris),
        Err(ReconError::Core(_))
    ));
}

#[test]
fn bad_input_gives_typed_errors() {
    let (hull, start) = sphere_case();
    let new = |p: ReconParams| Reconstruction::new(&start, hull.c, &hull, p).err();
    let d = ReconParams::default;
    assert!(matches!(
        new(ReconParams { n_points: 9, ..d() }),
        Some(ReconError::PointCount { requested: 9, .. })
    ));
    assert!(matches!(
        new(ReconParams {
            n_points: 10_000_001,
            ..d()
        }),
        Some(ReconError::PointCount { .. })
    ));
    for (name, p) in [
        (
            "mass",
            ReconParams {
                mass: f64::NAN,
                ..d()
            },
        ),
        ("mass", ReconParams { mass: -1e-3, ..d() }),
        (
            "stiffness",
            ReconParams {
                stiffness: 0.0,
                ..d()
            },
        ),
        (
            "damping",
            ReconParams {
                damping: f64::INFINITY,
                ..d()
            },
        ),
        (
            "attraction",
            ReconParams {
                attraction: 0.0,
                ..d()
            },
        ),
        (
            "epsilon",
            ReconParams {
                epsilon: 0.0,
                ..d()
            },
        ),
        (
            "epsilon",
            ReconParams {
                epsilon: 1.0,
                ..d()
            },
        ),
        (
            "crossing_restitution",
            ReconParams {
                crossing_restitution: 0.8,
                ..d()
            },
        ),
        (
            "dt",
            ReconParams {
                dt: Some(-1.0),
                ..d()
            },
        ),
    ] {
        match new(p) {
            Some(ReconError::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(
        matches!(new(ReconParams { dt: Some(10.0), ..d() }), Some(ReconError::UnstableTimeStep { dt, .. }) if dt == 10.0)
    );
    // Centroid outside a non-empty hull.
    let outside = hull.c + Vector3::new(0.06, 0.0, 0.0);
    assert!(matches!(
        Reconstruction::new(&start, outside, &hull, d()),
        Err(ReconError::CentroidOutsideHull { .. })
    ));
    assert!(matches!(
        Reconstruction::new(&start, Point3::new(f64::NAN, 0.0, 0.0), &hull, d()),
        Err(ReconError::InvalidParameter {
            name: "centroid.x",
            ..
        })
    ));
    assert!(matches!(
        Reconstruction::new(&start, hull.c, &Nothing, d()),
        Err(ReconError::EmptyHull { .. })
    ));
    // An ellipsoid that does not wrap the object.
    let small =
        Ellipsoid::new(hull.c, Matrix3::identity(), Vector3::new(0.08, 0.04, 0.04)).unwrap();
    match Reconstruction::new(&small, hull.c, &hull, d()) {
        Err(ReconError::EllipsoidNotWrapping { inside, total }) => {
            assert!(inside > 0 && inside < total);
        }
        other => panic!("{other:?}"),
    }
    assert!(bisect_to_hull(&[start.center], &hull.c, &hull, 0.0).is_err());
    assert!(matches!(
        bisect_to_hull(&[start.center], &outside, &hull, 1e-6),
        Err(ReconError::CentroidOutsideHull { .. })
    ));
}

#[test]
fn not_wrapping_can_be_tolerated_and_still_converges() {
    let (hull, _) = sphere_case();
    let small =
        Ellipsoid::new(hull.c, Matrix3::identity(), Vector3::new(0.08, 0.04, 0.04)).unwrap();
    let p = ReconParams {
        reject_initially_inside: false,
        ..ReconParams::default()
    };
    let (rec, info) = run(&small, hull.c, &hull, p);
    assert!(info.converged && info.initially_inside > 0, "{info:?}");
    let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
    eprintln!(
        "partly inside start: {} inside, mean {:.2} µm max {:.2} µm",
        info.initially_inside,
        mean * 1e6,
        max * 1e6
    );
    assert!(max < 1e-3);
}

#[test]
fn caps_end_the_run_without_convergence() {
    let (hull, start) = sphere_case();
    let p = ReconParams {
        max_iterations: 5,
        ..ReconParams::default()
    };
    let (_, info) = run(&start, hull.c, &hull, p);
    assert!(!info.converged);
    assert_eq!(
        (info.reason, info.iterations),
        (StopReason::IterationCap, 5)
    );
    let p = ReconParams {
        max_time: Some(Duration::ZERO),
        ..ReconParams::default()
    };
    let (_, info) = run(&start, hull.c, &hull, p);
    assert_eq!((info.converged, info.reason), (false, StopReason::TimeCap));
    let json = serde_json::to_value(ReconReport::from(&info)).unwrap();
    assert_eq!(json["reason"], "time_cap");
    assert_eq!(json["points"], 1523);
    assert_eq!(json["converged"], false);
}

#[test]
fn stiffer_springs_and_other_parameters_stay_stable() {
    let (hull, start) = sphere_case();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * hull.r.powi(3);
    for (label, p) in [
        (
            "k x10",
            ReconParams {
                stiffness: 3e-3,
                ..ReconParams::default()
            },
        ),
        (
            "k x100",
            ReconParams {
                stiffness: 3e-2,
                ..ReconParams::default()
            },
        ),
        (
            "F_a 0.01 N, m 1 kg",
            ReconParams {
                attraction: 0.01,
                mass: 1.0,
                ..ReconParams::default()
            },
        ),
        (
            "eps 0.9",
            ReconParams {
                epsilon: 0.9,
                ..ReconParams::default()
            },
        ),
        (
            "eps 0.1, r 0.2",
            ReconParams {
                epsilon: 0.1,
                crossing_restitution: 0.2,
                ..ReconParams::default()
            },
        ),
    ] {
        let (rec, info) = run(&start, hull.c, &hull, p);
        let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
        let vol = rec.volume_and_centroid().0 / exact;
        eprintln!(
            "{label}: converged {} in {} iterations (dt {:.3e}), mean {:.2} µm max {:.2} µm, volume ratio {vol:.4}",
            info.converged,
            info.iterations,
            info.dt,
            mean * 1e6,
            max * 1e6
        );
        assert!((vol - 1.0).abs() < 0.01, "{label}: volume ratio {vol}");
        assert!(info.converged, "{label}: {info:?}");
        assert!(
            rec.positions()
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()))
        );
        assert!(max < 1e-3, "{label}: {max}");
    }
    // Much stiffer springs (1e4×, 1e5×, 1e6×; the last with the spring bound setting dt):
    // the attraction holds the points on the hull radially, but it has no tangential
    // component, so the zero-rest-length springs slide the points along the hull and the
    // mesh contracts (the enclosed volume drops). The scheme stays stable: finite, on the
    // hull, inside the initial ellipsoid.
    for k in [3.0, 30.0, 300.0] {
        let p = ReconParams {
            stiffness: k,
            damping: 9e-3,
            ..ReconParams::default()
        };
        let (rec, info) = run(&start, hull.c, &hull, p);
        let (mean, max) = mean_max(rec.positions().iter().map(|p| hull.distance(p)));
        let vol = rec.volume_and_centroid().0 / exact;
        eprintln!(
            "k = {k} N/m: converged {} ({:?}) in {} iterations, dt {:.3e}, mean {:.3} mm max {:.3} mm, volume ratio {vol:.3}",
            info.converged,
            info.reason,
            info.iterations,
            info.dt,
            mean * 1e3,
            max * 1e3
        );
        assert!(
            rec.positions()
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()))
        );
        assert!(
            rec.positions()
                .iter()
                .all(|p| start.normalized_radius(p) <= 1.0 + 1e-9)
        );
        assert!(max < 1e-3, "k = {k}: {max}");
    }
}

#[test]
fn snapshots_are_published() {
    let (hull, start) = sphere_case();
    let slot = SnapshotSlot::default();
    let mut seen = Vec::new();
    let mut cb = |g: &Arc<SurfaceGrid>, step: usize| seen.push((step, g.len()));
    let mut rec = Reconstruction::new(
        &start,
        hull.c,
        &hull,
        ReconParams {
            snapshot_every: 7,
            ..ReconParams::default()
        },
    )
    .unwrap();
    let info = rec.run(
        &hull,
        Observers {
            slot: Some(&slot),
            callback: Some(&mut cb),
        },
    );
    let (version, step, grid): (u64, usize, Arc<SurfaceGrid>) = slot.latest_versioned();
    assert_eq!(info.snapshots, info.iterations / 7 + 1);
    assert_eq!(version as usize, info.snapshots);
    assert_eq!(step, info.iterations);
    assert_eq!(grid.points, rec.positions());
    assert_eq!(seen.len(), info.snapshots);
    assert!(seen.iter().all(|&(s, n)| n == 1523 && s <= info.iterations));
    // Published grids validate as SurfaceGrid.
    SurfaceGrid::new(
        grid.points.clone(),
        grid.normals.clone(),
        grid.neighbours.to_vec(),
    )
    .unwrap();
}
