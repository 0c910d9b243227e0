//! The force field of eq. (3.2): rest points on a sphere, restoring forces, closed forms of
//! each term, barriers, invariance under rigid motions and cyclic relabelling, errors.

// Index loops over several parallel arrays read more clearly in these tests.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{PI, TAU};

use grasp_core::{
    Contact, ContactModel, CoreError, GraspQualityIndex, GraspQuery, Isometry3, Point3, Unit,
    Vector3,
};
use grasp_quality::{
    BarrierMagnitudes, ContourPoint, ForceFieldIndex, ForceFieldInfo, ForceFieldInput,
    ForceFieldOutput, ForceFieldParams, GraspPlane, HyperbolicBarrier, KinematicBarrier, NoBarrier,
    QualityError, evaluate_force_field, hyperbolic_barrier,
};
use proptest::prelude::*;

/// A sphere of radius `r` centred at `c`, with an orthonormal frame `(e1, e2, e3)`: the great
/// circle lies in span(e1, e2), latitude is measured toward e3.
struct Sphere {
    c: Point3,
    r: f64,
    frame: Isometry3,
}

impl Sphere {
    fn new(c: Point3, r: f64, axisangle: Vector3) -> Self {
        Self {
            c,
            r,
            frame: Isometry3::new(c.coords, axisangle),
        }
    }

    /// The point at longitude `lon` and latitude `lat` (rad) and its outward normal.
    fn at(&self, lon: f64, lat: f64) -> (Point3, Unit<Vector3>) {
        let d = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
        let d = self.frame.rotation * d;
        (self.c + d * self.r, Unit::new_normalize(d))
    }

    /// `n` fingers equally spaced on the great circle, starting at longitude `phase`.
    fn equilateral(&self, n: usize, phase: f64) -> (Vec<Point3>, Vec<Unit<Vector3>>) {
        (0..n)
            .map(|i| self.at(phase + i as f64 * TAU / n as f64, 0.0))
            .unzip()
    }
}

fn eval(
    params: &ForceFieldParams,
    p: &[Point3],
    v: &[Unit<Vector3>],
    cm: Point3,
) -> (ForceFieldInfo, ForceFieldOutput) {
    let input = ForceFieldInput {
        positions: p,
        normals: v,
        center_of_mass: cm,
        contours: &[],
    };
    let mut out = ForceFieldOutput::with_fingers(p.len());
    let info = evaluate_force_field(params, &input, &NoBarrier, &mut out).unwrap();
    (info, out)
}

fn spheres() -> Vec<Sphere> {
    vec![
        Sphere::new(Point3::origin(), 0.05, Vector3::zeros()),
        Sphere::new(
            Point3::new(0.3, -0.1, 0.25),
            0.04,
            Vector3::new(0.4, -1.1, 0.7),
        ),
        Sphere::new(
            Point3::new(-0.2, 0.5, 0.1),
            0.12,
            Vector3::new(2.0, 0.3, -0.5),
        ),
    ]
}

#[test]
fn equilateral_great_circle_grasp_is_a_rest_point() {
    let params = ForceFieldParams::default();
    for s in spheres() {
        for n in [3usize, 4, 5, 6] {
            for phase in [0.0, 0.37, 2.0] {
                let (p, v) = s.equilateral(n, phase);
                let (info, out) = eval(&params, &p, &v, s.c);
                assert!(info.at_rest, "n = {n}: residual {}", info.residual);
                assert!(info.residual < 1e-12, "n = {n}: residual {}", info.residual);
                for i in 0..n {
                    let c = &out.components[i];
                    assert!((out.angles[i] - TAU / n as f64).abs() < 1e-12);
                    assert!(c.plane.norm() < 1e-14 && c.equilateral.norm() < 1e-12);
                    // f_a and f_cm are normal to the surface: f_a = k_a v_i, f_cm = 0.
                    assert!((c.area - v[i].into_inner()).norm() < 1e-12);
                    assert!(c.center_of_mass.norm() < 1e-14);
                    assert!(out.tangential[i].norm() < 1e-12);
                    assert!((out.forces[i] - v[i].into_inner()).norm() < 1e-12);
                }
                let plane_dist = out.plane.signed_distance(&s.c);
                assert!(plane_dist.abs() < 1e-14);
            }
        }
    }
}

#[test]
fn perturbing_one_contact_yields_a_restoring_tangential_force() {
    let params = ForceFieldParams::default();
    // (Δlongitude, Δlatitude) in rad: along the great circle both ways, off it both ways,
    // and diagonally.
    let moves = [
        (0.05, 0.0),
        (-0.05, 0.0),
        (0.2, 0.0),
        (0.0, 0.05),
        (0.0, -0.15),
        (0.08, 0.08),
        (-0.1, 0.04),
        (0.03, -0.12),
    ];
    for s in spheres() {
        for n in [3usize, 4] {
            for finger in 0..n {
                for &(dlon, dlat) in &moves {
                    let (mut p, mut v) = s.equilateral(n, 0.3);
                    let p_rest = p[finger];
                    let lon = 0.3 + finger as f64 * TAU / n as f64 + dlon;
                    (p[finger], v[finger]) = s.at(lon, dlat);
                    let (info, out) = eval(&params, &p, &v, s.c);
                    let disp = p[finger] - p_rest;
                    let ft = out.tangential[finger];
                    assert!(!info.at_rest && ft.norm() > params.sigma_f);
                    let cos = ft.dot(&disp) / (ft.norm() * disp.norm());
                    assert!(
                        cos < -0.5,
                        "n = {n}, finger {finger}, move ({dlon}, {dlat}): cos = {cos}"
                    );
                    // f'_i is tangent to the surface.
                    assert!(ft.dot(&v[finger]).abs() < 1e-14);
                }
            }
        }
    }
}

#[test]
fn plane_and_center_of_mass_terms_closed_form() {
    // A "saddle" square: fingers 0, 2 lifted by h, 1, 3 lowered by h; the LS plane is z = 0
    // (the scatter matrix is diag(2a², 2a², 4h²)), so f_Πi = ∓k_Π h e_z exactly.
    let (a, h) = (0.05, 0.004);
    let k_plane = 2.5;
    let k_cm = 0.7;
    let params = ForceFieldParams {
        k_plane,
        k_cm,
        ..ForceFieldParams::default()
    };
    let iso = Isometry3::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(0.3, 0.9, -0.4));
    let local = [
        Point3::new(a, 0.0, h),
        Point3::new(0.0, a, -h),
        Point3::new(-a, 0.0, h),
        Point3::new(0.0, -a, -h),
    ];
    let cm_local = Point3::new(0.003, -0.002, 0.01);
    let p: Vec<Point3> = local.iter().map(|q| iso * q).collect();
    let v: Vec<Unit<Vector3>> = local
        .iter()
        .map(|q| Unit::new_normalize(iso.rotation * q.coords))
        .collect();
    let (info, out) = eval(&params, &p, &v, iso * cm_local);
    let ez = iso.rotation * Vector3::z();
    assert!((out.plane.normal.into_inner() - ez).norm() < 1e-12);
    for i in 0..4 {
        let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
        let expected = ez * (sign * k_plane * h);
        assert!((out.components[i].plane - expected).norm() < 1e-14);
        assert!((out.components[i].center_of_mass - ez * (k_cm * 0.01)).norm() < 1e-14);
        // f_a is the unit direction from c_m^Π = (0.003, -0.002, 0) to p_i^Π.
        let mut q = local[i];
        q.z = 0.0;
        let dir = iso.rotation * (q - Point3::new(0.003, -0.002, 0.0)).normalize();
        assert!((out.components[i].area - dir).norm() < 1e-12);
        // f'_i = f_i − (f_iᵀ v_i) v_i.
        let f = out.forces[i];
        let ft = f - v[i].into_inner() * f.dot(&v[i]);
        assert!((out.tangential[i] - ft).norm() < 1e-15);
    }
    assert!((out.angles.iter().sum::<f64>() - TAU).abs() < 1e-12);
    assert!(info.residual > 0.0);
}

#[test]
fn equilateral_term_closed_form() {
    // Fingers at 0°, 120° + δ, 240° on a circle in z = 0 (counter-clockwise about +z):
    // θ_0 = 120° + δ, θ_1 = 120° − δ, θ_2 = 120°, so f_e0 = k_e δ e_y (t_0 = e_z × e_x),
    // f_e1 = −k_e δ t_1, f_e2 = 0.
    let (k_e, k_a) = (3.0, 0.6);
    let params = ForceFieldParams {
        k_equilateral: k_e,
        k_area: k_a,
        ..ForceFieldParams::default()
    };
    for delta in [0.01, -0.2, 0.5] {
        let ang = [0.0, 2.0 * PI / 3.0 + delta, 4.0 * PI / 3.0];
        let r = 0.07;
        let p: Vec<Point3> = ang
            .iter()
            .map(|a| Point3::new(r * a.cos(), r * a.sin(), 0.0))
            .collect();
        let v: Vec<Unit<Vector3>> = p.iter().map(|q| Unit::new_normalize(q.coords)).collect();
        let (_, out) = eval(&params, &p, &v, Point3::origin());
        assert!((out.angles[0] - (2.0 * PI / 3.0 + delta)).abs() < 1e-12);
        assert!((out.angles[1] - (2.0 * PI / 3.0 - delta)).abs() < 1e-12);
        assert!((out.angles[2] - 2.0 * PI / 3.0).abs() < 1e-12);
        assert!((out.components[0].equilateral - Vector3::y() * (k_e * delta)).norm() < 1e-12);
        let t1 = Vector3::new(-ang[1].sin(), ang[1].cos(), 0.0);
        assert!((out.components[1].equilateral + t1 * (k_e * delta)).norm() < 1e-12);
        assert!(out.components[2].equilateral.norm() < 1e-12);
        for i in 0..3 {
            assert!((out.components[i].area - v[i].into_inner() * k_a).norm() < 1e-15);
        }
        // Radial normals: only the equilateral term is tangential here.
        for i in 0..3 {
            assert!((out.tangential[i] - out.components[i].equilateral).norm() < 1e-12);
        }
    }
}

#[test]
fn a_too_large_gap_shrinks_even_beyond_pi() {
    // Three fingers bunched on one side: θ_2 (from finger 2 back to finger 0) ≈ 260° > π.
    // Finger 2 is pulled counter-clockwise (toward finger 0 the long way round, closing the
    // gap), not clockwise as "toward p_j" read literally would give.
    let ang: [f64; 3] = [0.0, 50f64.to_radians(), 100f64.to_radians()];
    let p: Vec<Point3> = ang
        .iter()
        .map(|a| Point3::new(a.cos(), a.sin(), 0.0))
        .collect();
    let v: Vec<Unit<Vector3>> = p.iter().map(|q| Unit::new_normalize(q.coords)).collect();
    let (_, out) = eval(&ForceFieldParams::default(), &p, &v, Point3::origin());
    assert!((out.angles[2] - 260f64.to_radians()).abs() < 1e-12);
    let ccw = Vector3::new(-ang[2].sin(), ang[2].cos(), 0.0);
    let expected = ccw * (260f64 - 120.0).to_radians();
    assert!((out.components[2].equilateral - expected).norm() < 1e-12);
    assert!((out.angles.iter().sum::<f64>() - TAU).abs() < 1e-12);
}

#[test]
fn k_cm_zero_frees_the_plane_from_the_center_of_mass() {
    let s = &spheres()[1];
    let (p, v) = s.equilateral(4, 0.1);
    let cm = s.c + s.frame.rotation * Vector3::new(0.0, 0.0, 0.02);
    let with = eval(&ForceFieldParams::default(), &p, &v, cm).1;
    let without = eval(
        &ForceFieldParams {
            k_cm: 0.0,
            ..ForceFieldParams::default()
        },
        &p,
        &v,
        cm,
    )
    .1;
    let ez = s.frame.rotation * Vector3::z();
    assert!((with.components[0].center_of_mass - ez * 0.02).norm() < 1e-14);
    assert_eq!(without.components[0].center_of_mass, Vector3::zeros());
}

// ----- barriers -----

#[test]
fn hyperbolic_profile_values() {
    let (d0, g) = (0.02, 0.5);
    assert_eq!(hyperbolic_barrier(0.03, d0, g), 0.0);
    assert_eq!(hyperbolic_barrier(d0, d0, g), 0.0);
    assert!((hyperbolic_barrier(0.01, d0, g) - g * (100.0 - 50.0)).abs() < 1e-12);
    assert!((hyperbolic_barrier(0.001, d0, g) - g * (1000.0 - 50.0)).abs() < 1e-9);
    assert_eq!(hyperbolic_barrier(0.0, d0, g), f64::INFINITY);
    assert_eq!(hyperbolic_barrier(-0.01, d0, g), f64::INFINITY);
    assert_eq!(hyperbolic_barrier(f64::NAN, d0, g), f64::INFINITY);
    // Continuous at d0 and strictly decreasing below it.
    assert!(hyperbolic_barrier(d0 * (1.0 - 1e-9), d0, g) < 1e-6);
    let mut last = f64::INFINITY;
    for k in 1..100 {
        let b = hyperbolic_barrier(k as f64 * d0 / 100.0, d0, g);
        assert!(b < last);
        last = b;
    }
    let hb = HyperbolicBarrier::new(d0, g).unwrap();
    assert_eq!(hb.value(0.01), hyperbolic_barrier(0.01, d0, g));
    assert!(matches!(
        HyperbolicBarrier::new(0.0, 1.0),
        Err(QualityError::InvalidParameter {
            name: "activation",
            ..
        })
    ));
    assert!(matches!(
        HyperbolicBarrier::new(0.1, f64::NAN),
        Err(QualityError::InvalidParameter { name: "gain", .. })
    ));
}

/// A mock barrier: finger `finger` must not go near `forbidden` (a collision barrier
/// active within `radius`, infinite at the point itself).
struct Forbidden {
    finger: usize,
    forbidden: Point3,
    radius: f64,
    gain: f64,
}

impl KinematicBarrier for Forbidden {
    fn barrier(&self, finger: usize, point: &Point3, _: &Unit<Vector3>) -> BarrierMagnitudes {
        if finger != self.finger {
            return BarrierMagnitudes::ZERO;
        }
        let d = (point - self.forbidden).norm();
        BarrierMagnitudes {
            collision: hyperbolic_barrier(d, self.radius, self.gain),
            ..BarrierMagnitudes::ZERO
        }
    }
}

#[test]
fn barrier_pushes_a_finger_away_from_a_forbidden_contour_point() {
    let s = &spheres()[0];
    let (p, v) = s.equilateral(3, 0.0);
    // Contour of finger 0: its neighbours ±0.1 rad along the circle and ±0.1 rad in latitude.
    let contour0: Vec<ContourPoint> = [(0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)]
        .iter()
        .map(|&(lo, la)| s.at(lo, la))
        .collect();
    let empty: Vec<ContourPoint> = Vec::new();
    let contours: [&[ContourPoint]; 3] = [&contour0, &empty, &empty];
    let input = ForceFieldInput {
        positions: &p,
        normals: &v,
        center_of_mass: s.c,
        contours: &contours,
    };
    let params = ForceFieldParams::default();
    let mut out = ForceFieldOutput::with_fingers(3);

    // Without barriers the contours change nothing: still a rest point.
    let info = evaluate_force_field(&params, &input, &NoBarrier, &mut out).unwrap();
    assert!(info.at_rest && info.barrier_evaluations == 4 && info.saturated_barriers == 0);
    assert_eq!(out.components[0].barrier, Vector3::zeros());

    // The neighbour at +0.1 rad longitude is 1 mm from a forbidden point, the others are
    // beyond the barrier's 4 mm activation distance.
    let forbidden = s.at(0.12, 0.0).0;
    let mock = Forbidden {
        finger: 0,
        forbidden,
        radius: 0.004,
        gain: 1e-3,
    };
    let q = contour0[0].0;
    let b = hyperbolic_barrier((q - forbidden).norm(), 0.004, 1e-3);
    assert!(b > 0.0);
    // Through a trait object, as the planner holds it.
    let dyn_barrier: &dyn KinematicBarrier = &mock;
    let info = evaluate_force_field(&params, &input, dyn_barrier, &mut out).unwrap();
    let expected = (p[0] - q).normalize() * b;
    assert!((out.components[0].barrier - expected).norm() < 1e-15);
    assert_eq!(out.components[1].barrier, Vector3::zeros());
    let ft = out.tangential[0];
    assert!(!info.at_rest && ft.norm() > params.sigma_f);
    assert!(
        ft.dot(&(q - p[0])) < 0.0,
        "pushed away from the forbidden neighbour"
    );

    // The forbidden point itself on the contour: unreachable (∞), saturated, finite.
    let contour_inf: Vec<ContourPoint> = vec![s.at(0.12, 0.0), s.at(-0.1, 0.0)];
    let contours: [&[ContourPoint]; 3] = [&contour_inf, &empty, &empty];
    let input_inf = ForceFieldInput {
        contours: &contours,
        ..input
    };
    let info = evaluate_force_field(&params, &input_inf, &mock, &mut out).unwrap();
    assert_eq!(info.saturated_barriers, 1);
    assert!((out.components[0].barrier.norm() - params.barrier_saturation).abs() < 1e-9);
    assert!(out.tangential[0].iter().all(|c| c.is_finite()));
    assert!(out.tangential[0].dot(&(forbidden - p[0])) < 0.0);
}

struct BadBarrier(f64);
impl KinematicBarrier for BadBarrier {
    fn barrier(&self, _: usize, _: &Point3, _: &Unit<Vector3>) -> BarrierMagnitudes {
        BarrierMagnitudes {
            singularity: self.0,
            ..BarrierMagnitudes::ZERO
        }
    }
}

#[test]
fn barrier_errors_and_skipped_points() {
    let s = &spheres()[0];
    let (p, v) = s.equilateral(3, 0.0);
    // The finger's own point on its contour is skipped (direction undefined).
    let contour: Vec<ContourPoint> = vec![(p[1], v[1]), s.at(TAU / 3.0 + 0.1, 0.0)];
    let empty: Vec<ContourPoint> = Vec::new();
    let contours: [&[ContourPoint]; 3] = [&empty, &contour, &empty];
    let input = ForceFieldInput {
        positions: &p,
        normals: &v,
        center_of_mass: s.c,
        contours: &contours,
    };
    let mut out = ForceFieldOutput::with_fingers(3);
    let params = ForceFieldParams::default();
    let info = evaluate_force_field(&params, &input, &BadBarrier(0.5), &mut out).unwrap();
    assert_eq!(info.barrier_evaluations, 1);
    assert!((out.components[1].barrier.norm() - 0.5).abs() < 1e-12);
    for bad in [f64::NAN, -1.0] {
        let e = evaluate_force_field(&params, &input, &BadBarrier(bad), &mut out).unwrap_err();
        assert!(matches!(
            e,
            QualityError::InvalidBarrier {
                finger: 1,
                neighbour: 1,
                ..
            }
        ));
    }
    let two: [&[ContourPoint]; 2] = [&empty, &contour];
    let e = evaluate_force_field(
        &params,
        &ForceFieldInput {
            contours: &two,
            ..input
        },
        &NoBarrier,
        &mut out,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        QualityError::LengthMismatch {
            expected: 3,
            found: 2,
            ..
        }
    ));
}

// ----- errors -----

#[test]
fn bad_input_is_a_typed_error() {
    let s = &spheres()[0];
    let (p, v) = s.equilateral(4, 0.0);
    let params = ForceFieldParams::default();
    let mut out = ForceFieldOutput::with_fingers(4);
    let run = |p: &[Point3],
               v: &[Unit<Vector3>],
               cm: Point3,
               params: &ForceFieldParams,
               out: &mut ForceFieldOutput| {
        let input = ForceFieldInput {
            positions: p,
            normals: v,
            center_of_mass: cm,
            contours: &[],
        };
        evaluate_force_field(params, &input, &NoBarrier, out)
    };
    assert!(matches!(
        run(&p[..2], &v[..2], s.c, &params, &mut out),
        Err(QualityError::TooFewContacts {
            found: 2,
            min: 3,
            ..
        })
    ));
    assert!(matches!(
        run(&p, &v[..3], s.c, &params, &mut out),
        Err(QualityError::LengthMismatch {
            what: "normals",
            ..
        })
    ));
    assert!(matches!(
        run(
            &p,
            &v,
            Point3::new(0.0, f64::INFINITY, 0.0),
            &params,
            &mut out
        ),
        Err(QualityError::NonFinite {
            what: "center of mass",
            ..
        })
    ));
    let mut pn = p.clone();
    pn[2].x = f64::NAN;
    assert!(matches!(
        run(&pn, &v, s.c, &params, &mut out),
        Err(QualityError::NonFinite { index: 2, .. })
    ));
    let mut pc = p.clone();
    pc[3] = pc[1];
    assert!(matches!(
        run(&pc, &v, s.c, &params, &mut out),
        Err(QualityError::CoincidentContacts {
            first: 1,
            second: 3
        })
    ));
    let line: Vec<Point3> = (0..4)
        .map(|i| Point3::new(i as f64 * 0.01, 0.0, 0.0))
        .collect();
    assert!(matches!(
        run(&line, &v, s.c, &params, &mut out),
        Err(QualityError::Degenerate { .. })
    ));
    // The centre of mass projecting exactly onto contact 2.
    let plane = GraspPlane::fit(&p).unwrap();
    let above = p[2] + plane.normal.into_inner() * 0.01;
    assert!(matches!(
        run(&p, &v, above, &params, &mut out),
        Err(QualityError::ContactAtCenterOfMass { finger: 2 })
    ));
    for (name, bad) in [
        (
            "k_plane",
            ForceFieldParams {
                k_plane: -1.0,
                ..params
            },
        ),
        (
            "sigma_f",
            ForceFieldParams {
                sigma_f: f64::NAN,
                ..params
            },
        ),
        (
            "barrier_saturation",
            ForceFieldParams {
                barrier_saturation: f64::INFINITY,
                ..params
            },
        ),
    ] {
        match run(&p, &v, s.c, &bad, &mut out) {
            Err(QualityError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn output_buffer_is_reused_without_reallocation() {
    let s = &spheres()[1];
    let (p, v) = s.equilateral(4, 0.2);
    let input = ForceFieldInput {
        positions: &p,
        normals: &v,
        center_of_mass: s.c,
        contours: &[],
    };
    let mut out = ForceFieldOutput::with_fingers(4);
    let ptrs = (
        out.forces.as_ptr(),
        out.tangential.as_ptr(),
        out.components.as_ptr(),
    );
    for _ in 0..3 {
        evaluate_force_field(&ForceFieldParams::default(), &input, &NoBarrier, &mut out).unwrap();
    }
    assert_eq!(
        ptrs,
        (
            out.forces.as_ptr(),
            out.tangential.as_ptr(),
            out.components.as_ptr()
        )
    );
    assert_eq!(out.len(), 4);
}

// ----- the index through the trait -----

fn contacts(p: &[Point3], v: &[Unit<Vector3>]) -> Vec<Contact> {
    p.iter()
        .zip(v)
        .map(|(p, v)| Contact::new(*p, v.into_inner(), ContactModel::Frictionless).unwrap())
        .collect()
}

#[test]
fn force_field_index_through_the_trait() {
    let s = &spheres()[2];
    let index: Box<dyn GraspQualityIndex> = Box::new(ForceFieldIndex::default());
    assert_eq!(index.name(), "force_field");
    let (mut p, mut v) = s.equilateral(3, 0.0);
    let rest = index
        .evaluate(&GraspQuery {
            contacts: &contacts(&p, &v),
            center_of_mass: s.c,
        })
        .unwrap();
    assert!(rest.abs() < 1e-12 && rest <= 0.0);
    (p[1], v[1]) = s.at(TAU / 3.0 + 0.2, 0.1);
    let moved = index
        .evaluate(&GraspQuery {
            contacts: &contacts(&p, &v),
            center_of_mass: s.c,
        })
        .unwrap();
    assert!(moved < rest - 0.1, "{moved} vs {rest}");
    // Equal to −Σ‖f'_i‖ of the direct call.
    let (info, _) = eval(&ForceFieldParams::default(), &p, &v, s.c);
    assert!((moved + info.total_tangential).abs() < 1e-15);
    let e = index
        .evaluate(&GraspQuery {
            contacts: &contacts(&p[..2], &v[..2]),
            center_of_mass: s.c,
        })
        .unwrap_err();
    assert!(matches!(e, CoreError::QualityUndefined { ref index, .. } if index == "force_field"));
}

// ----- invariance (proptest) -----

/// A random non-degenerate ordered grasp: `n` contacts around the origin at jittered angles
/// and radii, jittered heights, normals radial plus noise; the centre of mass near the origin.
fn grasp() -> impl Strategy<Value = (Vec<Point3>, Vec<Unit<Vector3>>, Point3)> {
    (3usize..=6)
        .prop_flat_map(|n| {
            (
                proptest::collection::vec(
                    (
                        -0.3f64..0.3,
                        0.03f64..0.08,
                        -0.01f64..0.01,
                        -0.4f64..0.4,
                        -0.4f64..0.4,
                    ),
                    n,
                ),
                (-0.005f64..0.005, -0.005f64..0.005, -0.02f64..0.02),
            )
        })
        .prop_map(|(pts, cm)| {
            let n = pts.len();
            let mut p = Vec::with_capacity(n);
            let mut v = Vec::with_capacity(n);
            for (i, (da, r, z, nz, nt)) in pts.into_iter().enumerate() {
                let a = (i as f64 + da) * TAU / n as f64;
                let radial = Vector3::new(a.cos(), a.sin(), 0.0);
                let tangent = Vector3::new(-a.sin(), a.cos(), 0.0);
                p.push(Point3::new(r * a.cos(), r * a.sin(), z));
                v.push(Unit::new_normalize(
                    radial + Vector3::z() * nz + tangent * nt,
                ));
            }
            (p, v, Point3::new(cm.0, cm.1, cm.2))
        })
}

fn rigid_motion() -> impl Strategy<Value = Isometry3> {
    (
        proptest::array::uniform3(-1.0f64..1.0),
        proptest::array::uniform3(-3.0f64..3.0),
    )
        .prop_map(|(t, r)| Isometry3::new(Vector3::from(t), Vector3::from(r)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn rigid_motion_invariance((p, v, cm) in grasp(), iso in rigid_motion()) {
        let params = ForceFieldParams::default();
        let (info, out) = eval(&params, &p, &v, cm);
        let p2: Vec<Point3> = p.iter().map(|q| iso * q).collect();
        let v2: Vec<Unit<Vector3>> = v.iter().map(|n| iso.rotation * *n).collect();
        let (info2, out2) = eval(&params, &p2, &v2, iso * cm);
        prop_assert!((info.residual - info2.residual).abs() < 1e-9);
        for i in 0..p.len() {
            prop_assert!((iso.rotation * out.forces[i] - out2.forces[i]).norm() < 1e-9);
            prop_assert!((iso.rotation * out.tangential[i] - out2.tangential[i]).norm() < 1e-9);
            prop_assert!((out.angles[i] - out2.angles[i]).abs() < 1e-9);
        }
        prop_assert!((out.angles.iter().sum::<f64>() - TAU).abs() < 1e-9);
    }

    #[test]
    fn cyclic_relabelling_invariance((p, v, cm) in grasp(), shift in 1usize..6) {
        let n = p.len();
        let shift = shift % n;
        let params = ForceFieldParams::default();
        let (info, out) = eval(&params, &p, &v, cm);
        let ps: Vec<Point3> = (0..n).map(|i| p[(i + shift) % n]).collect();
        let vs: Vec<Unit<Vector3>> = (0..n).map(|i| v[(i + shift) % n]).collect();
        let (info2, out2) = eval(&params, &ps, &vs, cm);
        prop_assert!((info.total_tangential - info2.total_tangential).abs() < 1e-9);
        for i in 0..n {
            let j = (i + shift) % n;
            prop_assert!((out.forces[j] - out2.forces[i]).norm() < 1e-9);
            prop_assert!((out.angles[j] - out2.angles[i]).abs() < 1e-9);
        }
        prop_assert!((out.plane.normal.into_inner() - out2.plane.normal.into_inner()).norm() < 1e-9);
    }
}

#[test]
fn following_the_tangential_forces_reaches_the_equilateral_great_circle_grasp() {
    // A floating-fingertip descent on a continuous sphere (the planner moves on a grid;
    // here each target moves by h f'_i and is projected back onto the sphere): from a
    // scattered start it must reach a rest point, which is an equilateral grasp whose plane
    // contains the centre of mass (k_cm = 1).
    let params = ForceFieldParams::default();
    let s = &spheres()[1];
    let h = 0.004; // m/N
    for (lon, lat) in [
        (vec![0.0, 1.4, 2.9], vec![0.3, -0.2, 0.1]),
        (vec![0.0, 1.0, 2.5, 4.5], vec![0.2, -0.1, 0.25, 0.0]),
    ] {
        let n = lon.len();
        let (mut p, mut v): (Vec<Point3>, Vec<Unit<Vector3>>) =
            lon.iter().zip(&lat).map(|(&a, &b)| s.at(a, b)).unzip();
        let mut out = ForceFieldOutput::with_fingers(n);
        let mut rest = None;
        for it in 0..20_000 {
            let input = ForceFieldInput {
                positions: &p,
                normals: &v,
                center_of_mass: s.c,
                contours: &[],
            };
            let info = evaluate_force_field(&params, &input, &NoBarrier, &mut out).unwrap();
            if info.at_rest {
                rest = Some(it);
                break;
            }
            for i in 0..n {
                let d = Unit::new_normalize(p[i] + out.tangential[i] * h - s.c);
                p[i] = s.c + d.into_inner() * s.r;
                v[i] = d;
            }
        }
        assert!(rest.is_some(), "n = {n}: no rest point reached");
        for (i, a) in out.angles.iter().enumerate() {
            assert!((a - TAU / n as f64).abs() < 0.01, "n = {n}, θ_{i} = {a}");
        }
        assert!(out.plane.signed_distance(&s.c).abs() < 0.01 * s.r);
    }
}
