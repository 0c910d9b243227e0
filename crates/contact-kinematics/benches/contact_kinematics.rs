//! Benchmarks: one extended-finger Jacobian `J̃_i = [J_i  J_ηi]` on a sphere for a 3-joint
//! finger (Gauss frame + C(ξ), G_i, J_ξ, J_θ, J_η and the column selection), the same for the
//! planar bar contact, and one closure (foot point + Euler angles).
//!
//! Run: `cargo bench -p contact-kinematics --bench contact_kinematics -- --warm-up-time 1
//! --measurement-time 2`.

use std::hint::black_box;

use contact_kinematics::{
    ClosureParams, ContactJacobians, ContactVariables, ExtendedFingerJacobian, GaussFrame,
    PlanarContactFrame, PlanarContactJacobians, PlanarExtendedFingerJacobian, PlanarLine,
    SphereChart, contact_closure, xyz_euler_rotation,
};
use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{
    ContactModel, Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use nalgebra::{Isometry2, Matrix3xX, Matrix6xX, Point2, Vector2};

fn bench(c: &mut Criterion) {
    let sphere = SphereChart::new(Point3::origin(), 0.05).unwrap();
    let object = Isometry3::from_parts(
        Translation3::new(0.02, 0.1, 0.05),
        UnitQuaternion::from_euler_angles(0.2, -0.1, 0.4),
    );
    let tip_rotation = *Rotation3::from_euler_angles(3.0, 0.2, -0.5).matrix();
    let j_finger = Matrix6xX::from_fn(3, |r, k| ((r * 3 + k) as f64 * 0.37).sin() * 0.05);
    let xi = Vector2::new(0.3, 0.2);
    let theta = Vector3::new(3.0, 0.1, 0.2);
    let mut ext = ExtendedFingerJacobian::new(3, ContactModel::HardFinger { friction: 0.5 });
    c.bench_function("extended_finger_jacobian_sphere_3_joint", |b| {
        b.iter(|| {
            let frame = GaussFrame::new(&sphere, black_box(&xi)).unwrap();
            let jac =
                ContactJacobians::new(&object, &frame, &tip_rotation, black_box(&theta)).unwrap();
            ext.update(black_box(&j_finger), &jac).unwrap();
            black_box(ext.matrix()[(5, 5)])
        })
    });

    let top = PlanarLine::new(Point2::new(0.0, 0.05), Vector2::x(), Vector2::y()).unwrap();
    let bar = Isometry2::new(Vector2::new(0.0, 3.0), 0.1);
    let j_planar = Matrix3xX::from_fn(7, |r, k| ((r * 7 + k) as f64 * 0.37).sin());
    let mut pext = PlanarExtendedFingerJacobian::new(7, ContactModel::Frictionless);
    c.bench_function("planar_extended_finger_jacobian_bar_7_joint", |b| {
        b.iter(|| {
            let frame = PlanarContactFrame::new(&top, black_box(0.3)).unwrap();
            let jac = PlanarContactJacobians::new(&bar, &frame);
            pext.update(black_box(&j_planar), &jac).unwrap();
            black_box(pext.matrix()[(2, 8)])
        })
    });

    // Closure: a tip at a known η, recovered from a guess off by a few degrees.
    let frame = GaussFrame::new(&sphere, &xi).unwrap();
    let r_o = object.rotation.to_rotation_matrix().into_inner();
    let r_f =
        Rotation3::from_matrix(&(r_o * frame.rotation * xyz_euler_rotation(&theta).transpose()));
    let tip = Isometry3::from_parts(
        Translation3::from((object * frame.point).coords),
        UnitQuaternion::from_rotation_matrix(&r_f),
    );
    let guess = ContactVariables {
        xi: xi + Vector2::new(0.05, -0.05),
        theta,
    };
    let params = ClosureParams::default();
    c.bench_function("closure_sphere", |b| {
        b.iter(|| {
            let (eta, _) =
                contact_closure(&sphere, &object, black_box(&tip), Some(&guess), &params).unwrap();
            black_box(eta.xi[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
