//! Integration tests of contact-kinematics: every Jacobian, ∂c/∂ξ, C(ξ) and T(θ) against
//! central finite differences of the charts and of the closure equations, the grasp
//! classification on the thesis' examples, closure round trips and chart invariants.

use approx::assert_relative_eq;
use contact_kinematics::*;
use grasp_core::{
    ContactModel, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
    Vector6,
};
use nalgebra::{Isometry2, Matrix3xX, Matrix6xX, Point2, Vector2};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const HARD: ContactModel = ContactModel::HardFinger { friction: 0.5 };
const SOFT: ContactModel = ContactModel::SoftFinger {
    friction: 0.5,
    torsional: 0.01,
};

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// Angular velocity from a rotation path by central differences: log(R₊ R₋ᵀ) / 2h.
fn fd_angular(r_plus: &Matrix3, r_minus: &Matrix3, h: f64) -> Vector3 {
    rotation_vector(&(r_plus * r_minus.transpose())) / (2.0 * h)
}

/// A sample of charts with ξ values away from their singularities.
/// A chart and the ξ values at which it is tested.
type ChartCase = (Box<dyn SurfaceChart>, Vec<Vector2<f64>>);

fn charts() -> Vec<ChartCase> {
    let rot = Rotation3::from_euler_angles(0.3, -0.5, 1.1);
    let grid_sphere = sphere_grid(0.08, 24, 32);
    let patch = QuadricPatch::fit(
        &grid_sphere,
        &Point3::new(0.03, 0.05, 0.04),
        &QuadricPatchParams::default(),
    )
    .unwrap();
    vec![
        (
            Box::new(SphereChart::new(Point3::new(0.1, -0.2, 0.05), 0.05).unwrap()),
            vec![
                Vector2::new(0.3, 0.4),
                Vector2::new(-2.0, -1.2),
                Vector2::new(3.0, 0.0),
            ],
        ),
        (
            Box::new(
                EllipsoidChart::new(
                    Point3::new(0.0, 0.1, 0.0),
                    rot,
                    Vector3::new(0.09, 0.05, 0.03),
                )
                .unwrap(),
            ),
            vec![
                Vector2::new(0.3, 0.4),
                Vector2::new(-2.0, -1.2),
                Vector2::new(1.0, 0.9),
            ],
        ),
        (
            Box::new(
                CylinderChart::new(Point3::new(0.02, 0.0, 0.1), rot, 0.04, Some(0.1)).unwrap(),
            ),
            vec![Vector2::new(0.3, 0.04), Vector2::new(-2.0, -0.05)],
        ),
        (
            Box::new(
                PlaneChart::new(
                    Point3::new(0.0, 0.0, 0.1),
                    Vector3::new(1.0, 0.2, 0.0),
                    Vector3::new(0.0, 1.0, 0.3),
                    None,
                )
                .unwrap(),
            ),
            vec![Vector2::new(0.3, 0.04), Vector2::new(-0.02, -0.05)],
        ),
        (
            Box::new(
                PlaneChart::box_face(&Vector3::new(0.1, 0.05, 0.02), BoxFace::MinusY).unwrap(),
            ),
            vec![Vector2::new(0.01, -0.015)],
        ),
        (
            Box::new(patch),
            vec![Vector2::new(0.004, -0.003), Vector2::new(-0.006, 0.002)],
        ),
    ]
}

/// A latitude–longitude sampled sphere (radius `r` at the origin) as a `SurfaceGrid`.
fn sphere_grid(r: f64, n_lat: usize, n_lon: usize) -> grasp_core::SurfaceGrid {
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for i in 0..n_lat {
        let v =
            -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (i as f64 + 0.5) / n_lat as f64;
        for j in 0..n_lon {
            let u = std::f64::consts::TAU * j as f64 / n_lon as f64;
            let n = Vector3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
            points.push(Point3::from(n * r));
            normals.push(nalgebra::Unit::new_normalize(n));
        }
    }
    let neighbours = vec![Vec::new(); points.len()];
    grasp_core::SurfaceGrid::new(points, normals, neighbours).unwrap()
}

/// A spatial revolute chain: joint i rotates about the local axis `axes[i]` located at the
/// end of the previous link; links are the local offsets `links[i]` after joint i.
struct TestFinger {
    base: Isometry3,
    axes: Vec<Vector3>,
    links: Vec<Vector3>,
}

impl TestFinger {
    /// A 3-joint finger: abduction about z, then two flexions about y, links of 4 and 3 cm.
    fn three_joint(base: Isometry3) -> Self {
        Self {
            base,
            axes: vec![Vector3::z(), Vector3::y(), Vector3::y()],
            links: vec![
                Vector3::new(0.01, 0.0, 0.0),
                Vector3::new(0.04, 0.0, 0.0),
                Vector3::new(0.03, 0.0, 0.0),
            ],
        }
    }

    fn four_joint(base: Isometry3) -> Self {
        Self {
            base,
            axes: vec![Vector3::z(), Vector3::y(), Vector3::y(), Vector3::y()],
            links: vec![
                Vector3::new(0.01, 0.0, 0.0),
                Vector3::new(0.04, 0.0, 0.0),
                Vector3::new(0.03, 0.0, 0.0),
                Vector3::new(0.02, 0.0, 0.0),
            ],
        }
    }

    /// Tip pose and the 6 × n geometric Jacobian (base frame).
    fn fk(&self, q: &[f64]) -> (Isometry3, Matrix6xX<f64>) {
        let mut t = self.base;
        let mut origins = Vec::new();
        let mut axes = Vec::new();
        for (i, &qi) in q.iter().enumerate() {
            origins.push(t.translation.vector);
            axes.push(t.rotation * self.axes[i]);
            t *= UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(self.axes[i]), qi);
            t *= Translation3::from(self.links[i]);
        }
        let p = t.translation.vector;
        let mut j = Matrix6xX::zeros(q.len());
        for i in 0..q.len() {
            let lin = axes[i].cross(&(p - origins[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
        }
        (t, j)
    }
}

/// A planar revolute chain with unit-free link lengths; the tip frame angle is Σq.
fn planar_fk(base: &Isometry2<f64>, links: &[f64], q: &[f64]) -> (Isometry2<f64>, Matrix3xX<f64>) {
    let mut phi = base.rotation.angle();
    let mut p = base.translation.vector;
    let mut joints = Vec::new();
    for (l, qi) in links.iter().zip(q) {
        joints.push(p);
        phi += qi;
        p += Vector2::new(phi.cos(), phi.sin()) * *l;
    }
    let mut j = Matrix3xX::zeros(q.len());
    for (i, o) in joints.iter().enumerate() {
        let d = p - o;
        j[(0, i)] = -d.y;
        j[(1, i)] = d.x;
        j[(2, i)] = 1.0;
    }
    (Isometry2::new(p, phi), j)
}

fn random_pose(rng: &mut ChaCha8Rng) -> Isometry3 {
    Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            rng.random_range(0.0..0.3),
        ),
        UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.4..1.4),
            rng.random_range(-3.0..3.0),
        ),
    )
}

fn random_vec3(rng: &mut ChaCha8Rng, s: f64) -> Vector3 {
    Vector3::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

/// The object pose after moving with the constant twist `v` (base frame, about the object
/// origin) for time t: o(t) = o + t ȯ, R(t) = exp(t ω) R.
fn move_object(t0: &Isometry3, v: &Vector6, t: f64) -> Isometry3 {
    let lin = Vector3::new(v[0], v[1], v[2]);
    let ang = Vector3::new(v[3], v[4], v[5]);
    Isometry3::from_parts(
        Translation3::from(t0.translation.vector + lin * t),
        UnitQuaternion::from_scaled_axis(ang * t) * t0.rotation,
    )
}

// ---------------------------------------------------------------------------------------
// Charts: ∂c/∂ξ, second derivatives, C(ξ), Gauss frame
// ---------------------------------------------------------------------------------------

#[test]
fn chart_derivatives_match_central_differences() {
    let h = 1e-6;
    for (chart, xis) in charts() {
        for xi in xis {
            let d = chart.derivatives(&xi).unwrap();
            for k in 0..2 {
                let e = if k == 0 { Vector2::x() } else { Vector2::y() };
                let dp = chart.derivatives(&(xi + e * h)).unwrap();
                let dm = chart.derivatives(&(xi - e * h)).unwrap();
                let fd_c = (dp.point - dm.point) / (2.0 * h);
                let an_c = if k == 0 { d.c_u } else { d.c_v };
                assert!(
                    (fd_c - an_c).norm() < 1e-8,
                    "{}: dc/dxi_{k} {fd_c} vs {an_c}",
                    chart.name()
                );
                let fd_cu = (dp.c_u - dm.c_u) / (2.0 * h);
                let fd_cv = (dp.c_v - dm.c_v) / (2.0 * h);
                let (an_cu, an_cv) = if k == 0 {
                    (d.c_uu, d.c_uv)
                } else {
                    (d.c_uv, d.c_vv)
                };
                assert!(
                    (fd_cu - an_cu).norm() < 1e-7,
                    "{}: d c_u / dxi_{k}",
                    chart.name()
                );
                assert!(
                    (fd_cv - an_cv).norm() < 1e-7,
                    "{}: d c_v / dxi_{k}",
                    chart.name()
                );
            }
        }
    }
}

#[test]
fn curvature_matrix_c_matches_the_rotation_rate_of_the_gauss_frame() {
    // Eq. (4.4): ω_{o,c}^o = C(ξ) ξ̇, checked column by column.
    let h = 1e-6;
    for (chart, xis) in charts() {
        for xi in xis {
            let f = GaussFrame::new(chart.as_ref(), &xi).unwrap();
            for k in 0..2 {
                let e = if k == 0 { Vector2::x() } else { Vector2::y() };
                let fp = GaussFrame::new(chart.as_ref(), &(xi + e * h)).unwrap();
                let fm = GaussFrame::new(chart.as_ref(), &(xi - e * h)).unwrap();
                let fd = fd_angular(&fp.rotation, &fm.rotation, h);
                let an = f.curvature.column(k).into_owned();
                assert!(
                    (fd - an).norm() < 1e-7 * (1.0 + an.norm()),
                    "{}: C column {k}: {fd} vs {an}",
                    chart.name()
                );
            }
        }
    }
}

#[test]
fn sphere_closed_forms() {
    let s = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let (u, v) = (0.7, -0.3);
    let f = GaussFrame::new(&s, &Vector2::new(u, v)).unwrap();
    // C(ξ) = [ẑ  −east] (doc of SphereChart).
    let c_expected = nalgebra::Matrix3x2::new(0.0, u.sin(), 0.0, -u.cos(), 1.0, 0.0);
    assert!((f.curvature - c_expected).norm() < 1e-14);
    // Normal = radial direction, east and north as the first two axes.
    let radial = Vector3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
    assert!((f.normal() - radial).norm() < 1e-14);
    assert!((f.rotation.column(0) - Vector3::new(-u.sin(), u.cos(), 0.0)).norm() < 1e-14);
    // The plane rotates nothing.
    let p = PlaneChart::box_face(&Vector3::new(0.1, 0.2, 0.3), BoxFace::PlusZ).unwrap();
    let fp = GaussFrame::new(&p, &Vector2::new(0.05, -0.1)).unwrap();
    assert_eq!(fp.curvature, nalgebra::Matrix3x2::zeros());
    assert!((fp.point - Point3::new(0.05, -0.1, 0.3)).norm() < 1e-15);
    assert!((fp.normal() - Vector3::z()).norm() < 1e-15);
}

#[test]
fn box_faces_have_outward_normals_and_bounds() {
    let h = Vector3::new(0.1, 0.05, 0.02);
    let faces = [
        (BoxFace::PlusX, Vector3::x()),
        (BoxFace::MinusX, -Vector3::x()),
        (BoxFace::PlusY, Vector3::y()),
        (BoxFace::MinusY, -Vector3::y()),
        (BoxFace::PlusZ, Vector3::z()),
        (BoxFace::MinusZ, -Vector3::z()),
    ];
    for (face, n) in faces {
        let c = PlaneChart::box_face(&h, face).unwrap();
        let f = GaussFrame::new(&c, &Vector2::zeros()).unwrap();
        assert!((f.normal() - n).norm() < 1e-15, "{face:?}");
        assert!((f.point.coords - n.component_mul(&h)).norm() < 1e-15);
        // The face's corners are on the box.
        let hx = c.half_extents.unwrap();
        let corner = GaussFrame::new(&c, &hx).unwrap().point;
        assert!(
            (corner.coords.abs() - h).norm() < 1e-15,
            "{face:?} corner {corner}"
        );
        assert!(matches!(
            GaussFrame::new(&c, &(hx * 1.01)),
            Err(ContactKinematicsError::ChartSingular { .. })
        ));
    }
}

#[test]
fn singular_points_and_bad_parameters_are_typed_errors() {
    let s = SphereChart::new(Point3::origin(), 0.05).unwrap();
    assert!(matches!(
        GaussFrame::new(&s, &Vector2::new(0.2, std::f64::consts::FRAC_PI_2)),
        Err(ContactKinematicsError::ChartSingular {
            chart: "sphere",
            ..
        })
    ));
    assert!(matches!(
        GaussFrame::new(&s, &Vector2::new(f64::NAN, 0.0)),
        Err(ContactKinematicsError::InvalidParameter { name: "xi", .. })
    ));
    assert!(SphereChart::new(Point3::origin(), -1.0).is_err());
    assert!(SphereChart::new(Point3::origin(), f64::NAN).is_err());
    assert!(
        EllipsoidChart::new(
            Point3::origin(),
            Rotation3::identity(),
            Vector3::new(1.0, 0.0, 1.0)
        )
        .is_err()
    );
    assert!(CylinderChart::new(Point3::origin(), Rotation3::identity(), 0.0, None).is_err());
    assert!(matches!(
        PlaneChart::new(Point3::origin(), Vector3::x(), Vector3::x() * 2.0, None),
        Err(ContactKinematicsError::Degenerate { .. })
    ));
    assert!(PlanarLine::new(Point2::origin(), Vector2::x(), Vector2::x()).is_err());
    assert!(PlanarLine::new(Point2::origin(), Vector2::zeros(), Vector2::y()).is_err());
    assert!(PlanarCircle::new(Point2::origin(), 0.0).is_err());
    // Euler singularity θ₂ = π/2 in the contact Jacobians.
    let f = GaussFrame::new(&s, &Vector2::zeros()).unwrap();
    assert!(matches!(
        ContactJacobians::new(
            &Isometry3::identity(),
            &f,
            &Matrix3::identity(),
            &Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0)
        ),
        Err(ContactKinematicsError::EulerSingular { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Euler angles
// ---------------------------------------------------------------------------------------

#[test]
fn euler_rate_matrix_matches_central_differences() {
    let h = 1e-6;
    for theta in [
        Vector3::new(0.3, -0.4, 1.2),
        Vector3::new(3.0, 1.2, -2.5),
        Vector3::zeros(),
    ] {
        let r = xyz_euler_rotation(&theta);
        let t = euler_rate_matrix(&theta);
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let rp = xyz_euler_rotation(&(theta + e));
            let rm = xyz_euler_rotation(&(theta - e));
            // ω_{f,c}^f: expressed in the fingertip (parent) frame: Ṙ Rᵀ.
            let fd = fd_angular(&rp, &rm, h);
            assert!((fd - t.column(k)).norm() < 1e-8, "T column {k}");
        }
        let back = xyz_euler_angles(&r, &theta, 1e-9).unwrap();
        assert!((back - theta).norm() < 1e-12);
    }
    assert!(matches!(
        xyz_euler_angles(
            &xyz_euler_rotation(&Vector3::new(0.1, std::f64::consts::FRAC_PI_2, 0.2)),
            &Vector3::zeros(),
            1e-6
        ),
        Err(ContactKinematicsError::EulerSingular { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Eqs. (4.5)–(4.9): object side, finger side, and the closed chain
// ---------------------------------------------------------------------------------------

#[test]
fn grasp_matrix_is_full_rank_with_the_expected_inverse() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20 {
        let r = random_vec3(&mut rng, 0.3);
        let g = grasp_matrix(&r);
        let mut inv = nalgebra::Matrix6::identity();
        inv.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-grasp_core::skew(&r)));
        assert!((g * inv - nalgebra::Matrix6::identity()).norm() < 1e-14);
        assert!((g.determinant() - 1.0).abs() < 1e-12);
        assert_eq!(g.rank(1e-12), 6);
    }
}

#[test]
fn object_side_contact_twist_is_gt_vo_plus_jxi_xidot() {
    // Eq. (4.5): v_c = Gᵀ v_o + J_ξ ξ̇ for the contact frame carried by the object, central
    // differences of p_c = o_o + R_o c(ξ) and R_c = R_o R_c^o(ξ), for every chart.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let h = 1e-6;
    for (chart, xis) in charts() {
        for xi in xis {
            let t_o = random_pose(&mut rng);
            let v_o = Vector6::from_iterator((0..6).map(|_| rng.random_range(-1.0..1.0)));
            let xi_dot =
                Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * 0.05;
            let frame = GaussFrame::new(chart.as_ref(), &xi).unwrap();
            let jac = ContactJacobians::new(&t_o, &frame, &Matrix3::identity(), &Vector3::zeros())
                .unwrap();
            let predicted = jac.object_contact_twist(&v_o) + jac.j_xi * xi_dot;
            let side = |t: f64| {
                let to = move_object(&t_o, &v_o, t);
                let f = GaussFrame::new(chart.as_ref(), &(xi + xi_dot * t)).unwrap();
                let ro = to.rotation.to_rotation_matrix().into_inner();
                (to * f.point, ro * f.rotation)
            };
            let (pp, rp) = side(h);
            let (pm, rm) = side(-h);
            let lin = (pp - pm) / (2.0 * h);
            let ang = fd_angular(&rp, &rm, h);
            assert!(
                (lin - predicted.fixed_rows::<3>(0)).norm() < 1e-7,
                "{}: linear {lin} vs {}",
                chart.name(),
                predicted.fixed_rows::<3>(0)
            );
            assert!(
                (ang - predicted.fixed_rows::<3>(3)).norm() < 1e-7,
                "{}: angular",
                chart.name()
            );
            // The contact-point and frame fields agree with the chart.
            assert!((jac.contact_point - t_o * frame.point).norm() < 1e-14);
            assert!(
                (jac.contact_rotation
                    - t_o.rotation.to_rotation_matrix().into_inner() * frame.rotation)
                    .norm()
                    < 1e-14
            );
        }
    }
}

#[test]
fn finger_side_contact_twist_is_j_qdot_plus_jtheta_thetadot() {
    // Eqs. (4.6)–(4.8): v_c = J q̇ + J_θ θ̇ for the contact frame R_f R(θ) at the tip.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let finger = TestFinger::three_joint(Isometry3::translation(0.0, 0.02, 0.0));
    let h = 1e-6;
    let sphere = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let frame = GaussFrame::new(&sphere, &Vector2::new(0.2, 0.1)).unwrap();
    for _ in 0..10 {
        let q: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let qd: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let theta = Vector3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.2..1.2),
            rng.random_range(-3.0..3.0),
        );
        let theta_dot = random_vec3(&mut rng, 1.0);
        let (tip, j) = finger.fk(&q);
        // The finger's own Jacobian is right (eq. (4.1)).
        let path = |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + b * t).collect() };
        let (tp, _) = finger.fk(&path(h));
        let (tm, _) = finger.fk(&path(-h));
        let qdv = nalgebra::DVector::from_vec(qd.clone());
        let v_f = &j * &qdv;
        assert!(
            ((tp.translation.vector - tm.translation.vector) / (2.0 * h) - v_f.fixed_rows::<3>(0))
                .norm()
                < 1e-8
        );
        let r_f = tip.rotation.to_rotation_matrix().into_inner();
        let jac = ContactJacobians::new(&Isometry3::identity(), &frame, &r_f, &theta).unwrap();
        let predicted = v_f + jac.j_theta * theta_dot;
        let rot = |t: f64, tt: &Isometry3| {
            finger_side_contact_rotation(
                &tt.rotation.to_rotation_matrix().into_inner(),
                &(theta + theta_dot * t),
            )
        };
        let ang = fd_angular(&rot(h, &tp), &rot(-h, &tm), h);
        assert!(
            (ang - predicted.fixed_rows::<3>(3)).norm() < 1e-7,
            "angular {ang} vs {}",
            predicted.fixed_rows::<3>(3)
        );
        assert!(jac.j_theta.fixed_rows::<3>(0).norm() == 0.0);
    }
}

/// A closed configuration: finger at q, a contact η on `chart`, and the object pose that
/// closes the chain: R_o = R_f R(θ) R_c^oᵀ, o_o = p_f − R_o c(ξ).
fn closing_object_pose(
    chart: &dyn SurfaceChart,
    tip: &Isometry3,
    eta: &ContactVariables,
) -> Isometry3 {
    let f = GaussFrame::new(chart, &eta.xi).unwrap();
    let r_f = tip.rotation.to_rotation_matrix().into_inner();
    let r_o = r_f * xyz_euler_rotation(&eta.theta) * f.rotation.transpose();
    let r_o = Rotation3::from_matrix(&r_o);
    let o = tip.translation.vector - r_o * f.point.coords;
    Isometry3::from_parts(
        Translation3::from(o),
        UnitQuaternion::from_rotation_matrix(&r_o),
    )
}

#[test]
fn closure_residual_rate_is_j_qdot_plus_jeta_etadot_minus_gt_vo() {
    // Eq. (4.9) to first order: perturb q, η and the object pose along arbitrary rates from
    // a closed configuration; the residual's central difference equals J q̇ + J_η η̇ − Gᵀ v_o.
    // Then pick rates that satisfy (4.9) (least squares on J̃ for a given v_o): the residual
    // stays zero to second order.
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let finger = TestFinger::three_joint(Isometry3::translation(0.0, 0.02, 0.0));
    let h = 1e-6;
    for (chart, xis) in charts() {
        for xi in xis {
            let q: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
            let eta = ContactVariables {
                xi,
                theta: Vector3::new(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-3.0..3.0),
                ),
            };
            let (tip, j) = finger.fk(&q);
            let t_o = closing_object_pose(chart.as_ref(), &tip, &eta);
            let r0 = closure_residual(chart.as_ref(), &t_o, &tip, &eta).unwrap();
            assert!(r0.norm() < 1e-12, "{}: not closed {r0}", chart.name());
            let qd: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
            let eta_dot = ContactVariables {
                xi: Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * 0.02,
                theta: random_vec3(&mut rng, 1.0),
            };
            let v_o = Vector6::from_iterator((0..6).map(|_| rng.random_range(-0.5..0.5)));
            let frame = GaussFrame::new(chart.as_ref(), &eta.xi).unwrap();
            let jac = ContactJacobians::new(
                &t_o,
                &frame,
                &tip.rotation.to_rotation_matrix().into_inner(),
                &eta.theta,
            )
            .unwrap();
            let residual_at = |t: f64, qd: &[f64], ed: &ContactVariables, v: &Vector6| {
                let qt: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + b * t).collect();
                let (tt, _) = finger.fk(&qt);
                let et = ContactVariables {
                    xi: eta.xi + ed.xi * t,
                    theta: eta.theta + ed.theta * t,
                };
                closure_residual(chart.as_ref(), &move_object(&t_o, v, t), &tt, &et).unwrap()
            };
            let fd = (residual_at(h, &qd, &eta_dot, &v_o) - residual_at(-h, &qd, &eta_dot, &v_o))
                / (2.0 * h);
            let qdv = nalgebra::DVector::from_vec(qd.clone());
            let predicted =
                &j * &qdv + jac.j_eta * eta_dot.to_vector() - jac.object_contact_twist(&v_o);
            assert!(
                (fd - predicted).norm() < 1e-6,
                "{}: rate {fd} vs {predicted}",
                chart.name()
            );

            // Rates that satisfy (4.9) for a frictionless contact (all η free): J̃ [q̇; η̇] = Gᵀ v_o.
            let mut ext = ExtendedFingerJacobian::new(3, ContactModel::Frictionless);
            ext.update(&j, &jac).unwrap();
            let jt = nalgebra::DMatrix::from_column_slice(6, 8, ext.matrix().as_slice());
            let v_small = v_o * 0.1;
            let rhs =
                nalgebra::DVector::from_column_slice(jac.object_contact_twist(&v_small).as_slice());
            let sol = jt.clone().svd(true, true).solve(&rhs, 1e-12).unwrap();
            assert!(
                (&jt * &sol - &rhs).norm() < 1e-10,
                "{}: J̃ must be onto",
                chart.name()
            );
            let qd2: Vec<f64> = (0..3).map(|i| sol[i]).collect();
            let ed2 = ContactVariables {
                xi: Vector2::new(sol[3], sol[4]),
                theta: Vector3::new(sol[5], sol[6], sol[7]),
            };
            let e1 = residual_at(1e-4, &qd2, &ed2, &v_small).norm();
            let e2 = residual_at(2e-4, &qd2, &ed2, &v_small).norm();
            assert!(
                e1 < 1e-6 && e2 / e1 > 3.0 && e2 / e1 < 5.0,
                "{}: second-order drift {e1} {e2}",
                chart.name()
            );
        }
    }
}

#[test]
fn extended_finger_jacobian_selects_the_contact_model_columns() {
    let sphere = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let frame = GaussFrame::new(&sphere, &Vector2::new(0.3, 0.2)).unwrap();
    let finger = TestFinger::three_joint(Isometry3::identity());
    let (tip, j) = finger.fk(&[0.1, 0.5, 0.4]);
    let jac = ContactJacobians::new(
        &Isometry3::translation(0.1, 0.0, 0.0),
        &frame,
        &tip.rotation.to_rotation_matrix().into_inner(),
        &Vector3::new(3.0, 0.2, -0.4),
    )
    .unwrap();
    for (model, cols) in [
        (ContactModel::Frictionless, vec![0, 1, 2, 3, 4]),
        (HARD, vec![2, 3, 4]),
        (SOFT, vec![2, 3]),
    ] {
        let mut e = ExtendedFingerJacobian::new(3, model);
        e.update(&j, &jac).unwrap();
        assert_eq!(e.matrix().ncols(), 3 + cols.len());
        assert_eq!(e.matrix().columns(0, 3), j.columns(0, 3));
        for (k, c) in cols.iter().enumerate() {
            assert_eq!(e.matrix().column(3 + k), jac.j_eta.column(*c));
        }
    }
    // J_η = [−J_ξ  J_θ].
    assert_eq!(jac.j_eta.fixed_columns::<2>(0), -jac.j_xi);
    assert_eq!(jac.j_eta.fixed_columns::<3>(2), jac.j_theta);
    let mut e = ExtendedFingerJacobian::new(4, HARD);
    assert!(matches!(
        e.update(&j, &jac),
        Err(ContactKinematicsError::DimensionMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
}

// ---------------------------------------------------------------------------------------
// Closure
// ---------------------------------------------------------------------------------------

#[test]
fn closure_round_trip_recovers_eta_for_every_chart() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let params = ClosureParams::default();
    for (chart, xis) in charts() {
        for xi in xis {
            let t_o = random_pose(&mut rng);
            let eta = ContactVariables {
                xi,
                theta: Vector3::new(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-1.3..1.3),
                    rng.random_range(-3.0..3.0),
                ),
            };
            // Build the tip pose from η: p_f = o + R_o c(ξ), R_f = R_o R_c^o R(θ)ᵀ.
            let f = GaussFrame::new(chart.as_ref(), &xi).unwrap();
            let r_o = t_o.rotation.to_rotation_matrix().into_inner();
            let r_f = Rotation3::from_matrix(
                &(r_o * f.rotation * xyz_euler_rotation(&eta.theta).transpose()),
            );
            let tip = Isometry3::from_parts(
                Translation3::from((t_o * f.point).coords),
                UnitQuaternion::from_rotation_matrix(&r_f),
            );
            // Start from a perturbed guess.
            let scale = if matches!(chart.name(), "quadric patch" | "plane") {
                0.002
            } else {
                0.05
            };
            let guess = ContactVariables {
                xi: xi + Vector2::new(scale, -scale),
                theta: eta.theta + Vector3::new(0.2, -0.1, 0.1),
            };
            let (got, info) =
                contact_closure(chart.as_ref(), &t_o, &tip, Some(&guess), &params).unwrap();
            assert!(
                (got.xi - xi).norm() < 1e-9,
                "{}: xi {} vs {}",
                chart.name(),
                got.xi,
                xi
            );
            assert!(
                (got.theta - eta.theta).norm() < 1e-9,
                "{}: theta {} vs {}",
                chart.name(),
                got.theta,
                eta.theta
            );
            assert!(info.distance < 1e-12 && info.iterations < 20);
            assert!(
                closure_residual(chart.as_ref(), &t_o, &tip, &got)
                    .unwrap()
                    .norm()
                    < 1e-10
            );
            // A tip 0.5 mm outside still closes, with the signed distance reported.
            let n = r_o * f.normal();
            let lifted = Isometry3::from_parts(
                Translation3::from(tip.translation.vector + n * 5e-4),
                tip.rotation,
            );
            let (_, info) =
                contact_closure(chart.as_ref(), &t_o, &lifted, Some(&guess), &params).unwrap();
            assert_relative_eq!(info.signed_distance, 5e-4, epsilon = 1e-9);
            // 1 cm off the surface is an error.
            let far = Isometry3::from_parts(
                Translation3::from(tip.translation.vector + n * 1e-2),
                tip.rotation,
            );
            assert!(
                matches!(
                    contact_closure(chart.as_ref(), &t_o, &far, Some(&guess), &params),
                    Err(ContactKinematicsError::OffSurface { .. })
                ),
                "{}",
                chart.name()
            );
        }
    }
}

#[test]
fn closure_with_hand_model_fingertips() {
    // Tips from hand-model FK of the DEXMART-like hand: place a sphere so that the index
    // tip touches it at a known η, then recover η from the poses alone.
    let hand = hand_model::Hand::from_urdf_str(
        hand_model::DEXMART_LIKE_URDF,
        &hand_model::HandOptions::default(),
    )
    .unwrap();
    let q = hand.mid_configuration();
    let mut kin = hand_model::FingertipKinematics::new(&hand);
    hand.fingertip_kinematics(&q, &mut kin).unwrap();
    let f = hand.finger_index("index").unwrap();
    let tip = kin.tip_pose(f);
    let sphere = SphereChart::new(Point3::origin(), 0.04).unwrap();
    let eta = ContactVariables {
        xi: Vector2::new(-0.4, 0.3),
        theta: Vector3::new(2.9, 0.2, -0.3),
    };
    let t_o = closing_object_pose(&sphere, &tip, &eta);
    let (got, _) = contact_closure(&sphere, &t_o, &tip, None, &ClosureParams::default()).unwrap();
    // No guess: θ₁ may come back shifted by 2π.
    assert!((got.xi - eta.xi).norm() < 1e-9);
    assert!((unwrap_near(got.theta[0], eta.theta[0]) - eta.theta[0]).abs() < 1e-9);
    assert!((got.theta.fixed_rows::<2>(1) - eta.theta.fixed_rows::<2>(1)).norm() < 1e-9);
    // The extended finger of the 4-joint index with a hard contact is 6 × 7: redundant.
    let frame = GaussFrame::new(&sphere, &got.xi).unwrap();
    let jac = ContactJacobians::new(&t_o, &frame, kin.tip_rotation(f), &got.theta).unwrap();
    let mut ext = ExtendedFingerJacobian::new(kin.jacobian(f).ncols(), HARD);
    ext.update(kin.jacobian(f), &jac).unwrap();
    assert_eq!(ext.matrix().ncols(), 7);
}

#[test]
fn closure_rejects_bad_input() {
    let sphere = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let params = ClosureParams::default();
    let nan_tip = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        contact_closure(&sphere, &Isometry3::identity(), &nan_tip, None, &params),
        Err(ContactKinematicsError::InvalidParameter { .. })
    ));
    // The tip at the surface with the fingertip frame making θ₂ = π/2.
    let frame = GaussFrame::new(&sphere, &Vector2::new(0.0, 0.0)).unwrap();
    let bad_theta = Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    let r_f =
        Rotation3::from_matrix(&(frame.rotation * xyz_euler_rotation(&bad_theta).transpose()));
    let tip = Isometry3::from_parts(
        Translation3::from(frame.point.coords),
        UnitQuaternion::from_rotation_matrix(&r_f),
    );
    assert!(matches!(
        contact_closure(&sphere, &Isometry3::identity(), &tip, None, &params),
        Err(ContactKinematicsError::EulerSingular { .. })
    ));
    let bad = ClosureParams {
        surface_tolerance: -1.0,
        ..params
    };
    assert!(matches!(
        contact_closure(&sphere, &Isometry3::identity(), &tip, None, &bad),
        Err(ContactKinematicsError::InvalidParameter {
            name: "surface_tolerance",
            ..
        })
    ));
    let one_iteration = ClosureParams {
        max_iterations: 1,
        ..params
    };
    let far_guess = ContactVariables {
        xi: Vector2::new(1.0, 0.5),
        theta: Vector3::zeros(),
    };
    let ok_tip = Isometry3::from_parts(
        Translation3::from(frame.point.coords),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&frame.rotation)),
    );
    assert!(matches!(
        contact_closure(
            &sphere,
            &Isometry3::identity(),
            &ok_tip,
            Some(&far_guess),
            &one_iteration
        ),
        Err(ContactKinematicsError::NotConverged { .. })
            | Err(ContactKinematicsError::OffSurface { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Grasp classification (Sec. 4.3)
// ---------------------------------------------------------------------------------------

/// Fingers touching `chart` at the given ξ with hard/frictionless contacts; each finger is a
/// `TestFinger` whose tip is placed at the contact by choosing its base.
fn grasp_on(
    chart: &dyn SurfaceChart,
    xis: &[Vector2<f64>],
    model: ContactModel,
    four_joints: bool,
) -> (Vec<ExtendedFingerJacobian>, Vec<ContactJacobians>) {
    let mut exts = Vec::new();
    let mut jacs = Vec::new();
    for (i, xi) in xis.iter().enumerate() {
        let frame = GaussFrame::new(chart, xi).unwrap();
        // Finger with its base so that the tip lands on the contact point.
        let proto = if four_joints {
            TestFinger::four_joint(Isometry3::identity())
        } else {
            TestFinger::three_joint(Isometry3::identity())
        };
        let q: Vec<f64> = (0..proto.axes.len())
            .map(|k| 0.3 + 0.2 * k as f64 + 0.1 * i as f64)
            .collect();
        let (tip0, _) = proto.fk(&q);
        // Tip frame z along −n (pointing into the object), then base = T_tip_wanted · tip0⁻¹.
        let wanted_rot = Rotation3::from_matrix(
            &(frame.rotation
                * xyz_euler_rotation(&Vector3::new(std::f64::consts::PI, 0.1, 0.2)).transpose()),
        );
        let wanted = Isometry3::from_parts(
            Translation3::from(frame.point.coords),
            UnitQuaternion::from_rotation_matrix(&wanted_rot),
        );
        let finger = TestFinger {
            base: wanted * tip0.inverse(),
            ..proto
        };
        let (tip, j) = finger.fk(&q);
        let (eta, _) = contact_closure(
            chart,
            &Isometry3::identity(),
            &tip,
            None,
            &ClosureParams::default(),
        )
        .unwrap();
        let jac = ContactJacobians::new(
            &Isometry3::identity(),
            &GaussFrame::new(chart, &eta.xi).unwrap(),
            &tip.rotation.to_rotation_matrix().into_inner(),
            &eta.theta,
        )
        .unwrap();
        let mut ext = ExtendedFingerJacobian::new(j.ncols(), model);
        ext.update(&j, &jac).unwrap();
        exts.push(ext);
        jacs.push(jac);
    }
    (exts, jacs)
}

fn classify(exts: &[ExtendedFingerJacobian], jacs: &[ContactJacobians]) -> GraspClassification {
    let fingers: Vec<GraspFinger> = exts
        .iter()
        .zip(jacs)
        .map(|(e, c)| GraspFinger {
            extended: e,
            contact: c,
        })
        .collect();
    classify_grasp(&fingers, &ClassificationParams::default()).unwrap()
}

#[test]
fn box_held_by_two_opposite_hard_fingers_is_indeterminate() {
    let h = Vector3::new(0.05, 0.03, 0.02);
    let px = PlaneChart::box_face(&h, BoxFace::PlusX).unwrap();
    let mx = PlaneChart::box_face(&h, BoxFace::MinusX).unwrap();
    let (mut exts, mut jacs) = grasp_on(&px, &[Vector2::zeros()], HARD, false);
    let (e2, j2) = grasp_on(&mx, &[Vector2::zeros()], HARD, false);
    exts.extend(e2);
    jacs.extend(j2);
    let c = classify(&exts, &jacs);
    assert!(c.indeterminate);
    assert_eq!(c.object_motion_dim, 1);
    assert_eq!(c.passive_null_dim, 0);
    // The free motion is the spin about the line through the contacts (the x axis).
    let m = c.object_motions.column(0);
    assert!((m.norm() - 1.0).abs() < 1e-12);
    assert!((m[3].abs() - 1.0).abs() < 1e-9, "spin about x: {m}");
    // 3-joint fingers with hard contacts: J̃ is 6 × 6 and full rank — not redundant.
    assert_eq!(c.finger_null_dims, vec![0, 0]);
    assert!(!c.redundant);
}

#[test]
fn sphere_held_by_three_hard_fingers_is_determinate() {
    let s = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let xis = [
        Vector2::new(0.0, 0.1),
        Vector2::new(2.1, -0.2),
        Vector2::new(-2.0, 0.3),
    ];
    let (exts, jacs) = grasp_on(&s, &xis, HARD, false);
    let c = classify(&exts, &jacs);
    assert!(!c.indeterminate);
    assert_eq!(c.object_motion_dim, 0);
    assert_eq!(c.object_motions.ncols(), 0);
    assert!(c.stacked_min_relative_singular_value > 1e-4);
    // Frictionless contacts let the sphere turn freely about its centre: 3 free motions.
    let (exts, jacs) = grasp_on(&s, &xis, ContactModel::Frictionless, false);
    let c = classify(&exts, &jacs);
    assert_eq!(c.object_motion_dim, 3);
    for k in 0..3 {
        assert!(
            c.object_motions.column(k).fixed_rows::<3>(0).norm() < 1e-9,
            "pure rotations about the centre"
        );
    }
    // 4-joint fingers with hard contacts are redundant (J̃ is 6 × 7).
    let (exts, jacs) = grasp_on(&s, &xis, HARD, true);
    let c = classify(&exts, &jacs);
    assert!(c.redundant);
    assert_eq!(c.finger_null_dims, vec![1, 1, 1]);
    assert!(!c.indeterminate);
    assert!(classify_grasp(&[], &ClassificationParams::default()).is_err());
}

// ---------------------------------------------------------------------------------------
// Planar specialisation
// ---------------------------------------------------------------------------------------

fn planar_curves() -> Vec<(Box<dyn PlanarCurve>, Vec<f64>)> {
    vec![
        (
            Box::new(PlanarLine::new(Point2::new(0.0, 0.05), Vector2::x(), Vector2::y()).unwrap()),
            vec![-0.3, 0.2],
        ),
        (
            Box::new(
                PlanarLine::new(Point2::new(0.1, -0.05), Vector2::x(), -Vector2::y()).unwrap(),
            ),
            vec![0.4],
        ),
        (
            Box::new(PlanarCircle::new(Point2::new(0.02, 0.01), 0.3).unwrap()),
            vec![0.3, -2.5, 3.0],
        ),
    ]
}

#[test]
fn planar_frame_and_jacobians_match_central_differences() {
    let h = 1e-6;
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for (curve, xis) in planar_curves() {
        for xi in xis {
            let f = PlanarContactFrame::new(curve.as_ref(), xi).unwrap();
            // Outward normal ⟂ tangent, C = dα/dξ.
            assert!(f.normal.dot(&f.tangent).abs() < 1e-15);
            let fp = PlanarContactFrame::new(curve.as_ref(), xi + h).unwrap();
            let fm = PlanarContactFrame::new(curve.as_ref(), xi - h).unwrap();
            assert!(((fp.point - fm.point) / (2.0 * h) - f.tangent).norm() < 1e-9);
            assert!((unwrap_near(fp.angle - fm.angle, 0.0) / (2.0 * h) - f.curvature).abs() < 1e-8);
            // Object side: v_c = Gᵀ v_o + J_ξ ξ̇.
            let t_o = Isometry2::new(
                Vector2::new(rng.random_range(-1.0..1.0), 0.4),
                rng.random_range(-3.0..3.0),
            );
            let v_o = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let xi_dot = rng.random_range(-0.5..0.5);
            let jac = PlanarContactJacobians::new(&t_o, &f);
            let side = |t: f64| {
                let to = Isometry2::new(
                    t_o.translation.vector + v_o.fixed_rows::<2>(0) * t,
                    t_o.rotation.angle() + v_o[2] * t,
                );
                let ft = PlanarContactFrame::new(curve.as_ref(), xi + xi_dot * t).unwrap();
                (to * ft.point, to.rotation.angle() + ft.angle)
            };
            let (pp, ap) = side(h);
            let (pm, am) = side(-h);
            let predicted = jac.object_contact_velocity(&v_o) + jac.j_xi * xi_dot;
            assert!(
                ((pp - pm) / (2.0 * h) - predicted.fixed_rows::<2>(0)).norm() < 1e-8,
                "{}",
                curve.name()
            );
            assert!((unwrap_near(ap - am, 0.0) / (2.0 * h) - predicted[2]).abs() < 1e-8);
            assert!((jac.contact_angle - side(0.0).1).abs() < 1e-14);
            assert_relative_eq!(jac.grasp_matrix.determinant(), 1.0, epsilon = 1e-14);
        }
    }
}

#[test]
fn planar_closure_round_trip_and_residual_rate() {
    let links = [1.0, 1.0, 1.0];
    let base = Isometry2::new(Vector2::new(-1.0, -2.0), 0.3);
    let h = 1e-6;
    let params = ClosureParams::default();
    for (curve, xis) in planar_curves() {
        for xi in xis {
            let q = [0.4, 0.5, -0.3];
            let (tip, j) = planar_fk(&base, &links, &q);
            let theta = 0.7;
            // Object pose closing the chain: φ_o = φ_f + θ − α, o = p_f − R_o c(ξ).
            let f = PlanarContactFrame::new(curve.as_ref(), xi).unwrap();
            let phi_o = tip.rotation.angle() + theta - f.angle;
            let rot = nalgebra::UnitComplex::new(phi_o);
            let t_o = Isometry2::from_parts(
                nalgebra::Translation2::from(tip.translation.vector - rot * f.point.coords),
                rot,
            );
            let eta = PlanarContactVariables { xi, theta };
            assert!(
                planar_closure_residual(curve.as_ref(), &t_o, &tip, &eta)
                    .unwrap()
                    .norm()
                    < 1e-12
            );
            let guess = PlanarContactVariables {
                xi: xi + 0.05,
                theta: theta + 0.3,
            };
            let (got, info) = planar_closure(curve.as_ref(), &t_o, &tip, &guess, &params).unwrap();
            assert!(
                (got.xi - xi).abs() < 1e-10 && (got.theta - theta).abs() < 1e-12,
                "{}: {got:?}",
                curve.name()
            );
            assert!(info.distance < 1e-12);
            // Off the curve by 1 cm is an error.
            let n = t_o.rotation * f.normal;
            let far = Isometry2::new(tip.translation.vector + n * 0.01, tip.rotation.angle());
            assert!(matches!(
                planar_closure(curve.as_ref(), &t_o, &far, &guess, &params),
                Err(ContactKinematicsError::OffSurface { .. })
            ));
            // Residual rate = J q̇ + J_η η̇ − Gᵀ v_o.
            let qd = [0.3, -0.2, 0.5];
            let ed = Vector2::new(0.1, -0.4);
            let v_o = Vector3::new(0.2, -0.1, 0.3);
            let res = |t: f64| {
                let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + b * t).collect();
                let (tt, _) = planar_fk(&base, &links, &qt);
                let to = Isometry2::new(
                    t_o.translation.vector + v_o.fixed_rows::<2>(0) * t,
                    t_o.rotation.angle() + v_o[2] * t,
                );
                planar_closure_residual(
                    curve.as_ref(),
                    &to,
                    &tt,
                    &PlanarContactVariables::from_vector(&(eta.to_vector() + ed * t)),
                )
                .unwrap()
            };
            let fd = (res(h) - res(-h)) / (2.0 * h);
            let jac = PlanarContactJacobians::new(&t_o, &f);
            let predicted = &j * nalgebra::DVector::from_row_slice(&qd) + jac.j_eta * ed
                - jac.object_contact_velocity(&v_o);
            assert!(
                (fd - predicted.fixed_rows::<3>(0)).norm() < 1e-7,
                "{}: {fd} vs {predicted}",
                curve.name()
            );
        }
    }
}

#[test]
fn planar_bar_grasp_of_the_case_study_is_determinate() {
    // Sec. 4.5: a bar held by 1, 3 (frictionless, top side) and 2, 4 (hard, bottom side);
    // here four independent 7-joint planar fingers (the thesis' grippers share joints: 14 +
    // 6 = 20 variables). 6 contact variables, 4 · 3 = 12 closure equations; the bar is
    // kinematically determinate and every finger redundant.
    let top = PlanarLine::new(Point2::new(0.0, 0.05), Vector2::x(), Vector2::y()).unwrap();
    let bottom = PlanarLine::new(Point2::new(0.0, -0.05), Vector2::x(), -Vector2::y()).unwrap();
    let contacts: [(&dyn PlanarCurve, f64, ContactModel); 4] = [
        (&top, -0.35, ContactModel::Frictionless),
        (&bottom, -0.6, HARD),
        (&top, 0.35, ContactModel::Frictionless),
        (&bottom, 0.6, HARD),
    ];
    let t_o = Isometry2::new(Vector2::new(0.0, 3.0), 0.0);
    let mut exts = Vec::new();
    let mut jacs = Vec::new();
    for (i, (curve, xi, model)) in contacts.iter().enumerate() {
        let q: Vec<f64> = (0..7)
            .map(|k| 0.2 + 0.1 * k as f64 - 0.05 * i as f64)
            .collect();
        let (_, j) = planar_fk(&Isometry2::identity(), &[1.0; 7], &q);
        let f = PlanarContactFrame::new(*curve, *xi).unwrap();
        let jac = PlanarContactJacobians::new(&t_o, &f);
        let mut e = PlanarExtendedFingerJacobian::new(7, *model);
        e.update(&j, &jac).unwrap();
        exts.push(e);
        jacs.push(jac);
    }
    let n_eta: usize = exts.iter().map(|e| e.passive_variables().len()).sum();
    assert_eq!(n_eta, 6);
    assert_eq!(14 + n_eta, 20);
    let fingers: Vec<PlanarGraspFinger> = exts
        .iter()
        .zip(&jacs)
        .map(|(e, c)| PlanarGraspFinger {
            extended: e,
            contact: c,
        })
        .collect();
    let c = classify_planar_grasp(&fingers, &ClassificationParams::default()).unwrap();
    assert!(!c.indeterminate, "{c:?}");
    assert!(c.redundant);
    assert_eq!(c.finger_null_dims, vec![9 - 3, 8 - 3, 9 - 3, 8 - 3]);
    // Only the two frictionless contacts: the bar can slide along x.
    let c2 =
        classify_planar_grasp(&[fingers[0], fingers[2]], &ClassificationParams::default()).unwrap();
    assert_eq!(c2.object_motion_dim, 1);
    assert!((c2.object_motions[(0, 0)].abs() - 1.0).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------
// Quadric patch on a reconstructed surface
// ---------------------------------------------------------------------------------------

#[test]
fn quadric_patch_reproduces_the_sampled_sphere() {
    let r = 0.08;
    let grid = sphere_grid(r, 40, 60);
    let q = Point3::new(0.03, 0.05, 0.04);
    let patch = QuadricPatch::fit(&grid, &q, &QuadricPatchParams::default()).unwrap();
    assert!(patch.rms_residual < 1e-5, "rms {}", patch.rms_residual);
    // Points of the patch near its centre lie on the sphere, with the outward normal.
    for xi in [Vector2::zeros(), Vector2::new(0.004, -0.003)] {
        let f = GaussFrame::new(&patch, &xi).unwrap();
        assert!(
            (f.point.coords.norm() - r).abs() < 2e-5,
            "radius {}",
            f.point.coords.norm()
        );
        assert!(f.normal().dot(&f.point.coords.normalize()) > 0.999);
    }
    // Curvature of a sphere: C ξ̇ has magnitude |ξ̇|/r for a unit-speed chart at the centre.
    let f = GaussFrame::new(&patch, &Vector2::zeros()).unwrap();
    let mag = (f.curvature * Vector2::new(1.0, 0.0)).norm() / f.dc.column(0).norm();
    assert!((mag - 1.0 / r).abs() < 0.05 / r, "curvature {mag}");
    // Bad inputs.
    assert!(
        QuadricPatch::fit(
            &grid,
            &q,
            &QuadricPatchParams {
                neighbours: 5,
                ..Default::default()
            }
        )
        .is_err()
    );
    let line = grasp_core::SurfaceGrid::new(
        (0..10)
            .map(|i| Point3::new(i as f64 * 0.01, 0.0, 0.0))
            .collect(),
        vec![Vector3::z_axis(); 10],
        vec![Vec::new(); 10],
    )
    .unwrap();
    assert!(matches!(
        QuadricPatch::fit(&line, &Point3::origin(), &QuadricPatchParams::default()),
        Err(ContactKinematicsError::Degenerate { .. })
    ));
    assert!(matches!(
        GaussFrame::new(&patch, &Vector2::new(1.0, 0.0)),
        Err(ContactKinematicsError::ChartSingular {
            chart: "quadric patch",
            ..
        })
    ));
}

// ---------------------------------------------------------------------------------------
// Proptest: chart invariants
// ---------------------------------------------------------------------------------------

fn check_frame(
    chart: &dyn SurfaceChart,
    xi: Vector2<f64>,
    centre: &Point3,
) -> Result<(), TestCaseError> {
    let f = GaussFrame::new(chart, &xi).unwrap();
    let r = f.rotation;
    prop_assert!(
        (r.transpose() * r - Matrix3::identity()).norm() < 1e-12,
        "orthonormal"
    );
    prop_assert!((r.determinant() - 1.0).abs() < 1e-12, "right-handed");
    let w = f.dc.column(0).cross(&f.dc.column(1));
    prop_assert!(
        (w.normalize() - f.normal()).norm() < 1e-12,
        "n = c_u × c_v / |.|"
    );
    prop_assert!(f.normal().dot(&(f.point - centre)) > 0.0, "outward");
    prop_assert!(
        (r.column(0) - f.dc.column(0).normalize()).norm() < 1e-12,
        "x along c_u"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn gauss_frames_are_orthonormal_right_handed_and_outward(
        u in -3.1f64..3.1, v in -1.5f64..1.5,
        a in 0.01f64..0.2, b in 0.01f64..0.2, c in 0.01f64..0.2,
        r1 in -3.0f64..3.0, r2 in -1.5f64..1.5, r3 in -3.0f64..3.0,
    ) {
        let xi = Vector2::new(u, v);
        let centre = Point3::new(0.1, -0.05, 0.2);
        let rot = Rotation3::from_euler_angles(r1, r2, r3);
        check_frame(&SphereChart::new(centre, a).unwrap(), xi, &centre)?;
        check_frame(&EllipsoidChart::new(centre, rot, Vector3::new(a, b, c)).unwrap(), xi, &centre)?;
        check_frame(&CylinderChart::new(centre, rot, a, None).unwrap(), Vector2::new(u, v * 0.1), &centre)?;
        // Orthogonal charts: the thesis' frame [c_u/|c_u|, c_v/|c_v|, n] exactly.
        let s = GaussFrame::new(&SphereChart::new(centre, a).unwrap(), &xi).unwrap();
        prop_assert!((s.rotation.column(1) - s.dc.column(1).normalize()).norm() < 1e-12);
    }

    #[test]
    fn euler_angles_round_trip(t1 in -3.1f64..3.1, t2 in -1.5f64..1.5, t3 in -3.1f64..3.1) {
        let th = Vector3::new(t1, t2, t3);
        let back = xyz_euler_angles(&xyz_euler_rotation(&th), &th, 1e-9).unwrap();
        prop_assert!((back - th).norm() < 1e-9);
        prop_assert!((euler_rate_matrix(&th).determinant() - t2.cos()).abs() < 1e-12);
    }
}

#[test]
fn conversions_and_the_preshape_ellipsoid_chart() {
    let eta = ContactVariables {
        xi: Vector2::new(0.1, -0.2),
        theta: Vector3::new(0.3, 0.4, -0.5),
    };
    let v = eta.to_vector();
    assert_eq!(v.as_slice(), &[0.1, -0.2, 0.3, 0.4, -0.5]);
    assert_eq!(ContactVariables::from_vector(&v), eta);
    let p = PlanarContactVariables {
        xi: 0.2,
        theta: -1.0,
    };
    assert_eq!(PlanarContactVariables::from_vector(&p.to_vector()), p);
    // The chart of a grasp_core::Ellipsoid lies on it.
    let e = grasp_core::Ellipsoid::new(
        Point3::new(0.1, 0.0, 0.2),
        *Rotation3::from_euler_angles(0.2, 0.1, -0.3).matrix(),
        Vector3::new(0.09, 0.05, 0.03),
    )
    .unwrap();
    let chart = EllipsoidChart::from_ellipsoid(&e).unwrap();
    for xi in [Vector2::new(0.3, 0.2), Vector2::new(-2.5, -1.0)] {
        let f = GaussFrame::new(&chart, &xi).unwrap();
        assert!((e.normalized_radius(&f.point) - 1.0).abs() < 1e-12);
    }
    // passive_twist = J_η η̇.
    let s = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let f = GaussFrame::new(&s, &Vector2::new(0.2, 0.1)).unwrap();
    let jac = ContactJacobians::new(&Isometry3::identity(), &f, &Matrix3::identity(), &eta.theta)
        .unwrap();
    let rate = ContactVariables {
        xi: Vector2::new(0.3, -0.1),
        theta: Vector3::new(0.2, 0.5, -0.4),
    };
    assert!(
        (jac.passive_twist(&rate.xi, &rate.theta) - jac.j_eta * rate.to_vector()).norm() < 1e-15
    );
}
