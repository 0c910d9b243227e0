//! Grasp-force optimisation (SOCP).

use grasp_core::{ContactModel, Point3, Vector3, Wrench};
use grasp_quality::{QualityError, optimal_grasp_forces};

use crate::contact;

fn cube_grasp(model: ContactModel) -> Vec<grasp_core::Contact> {
    vec![
        contact([0.05, 0.0, 0.0], [1.0, 0.0, 0.0], model),
        contact([-0.05, 0.0, 0.0], [-1.0, 0.0, 0.0], model),
        contact([0.0, 0.05, 0.0], [0.0, 1.0, 0.0], model),
    ]
}

#[test]
fn forces_balance_gravity_inside_the_cones() {
    let model = ContactModel::HardFinger { friction: 0.6 };
    let c = cube_grasp(model);
    let gravity = Wrench::new(Vector3::new(0.0, 0.0, -9.81 * 0.2), Vector3::zeros());
    let sol = optimal_grasp_forces(&c, Point3::origin(), &gravity).unwrap();
    assert!(sol.info.equilibrium_residual < 1e-7, "{:?}", sol.info);
    let mut total = gravity.to_vector();
    for (ci, f) in c.iter().zip(&sol.forces) {
        total += Wrench::from_force_at(*f, &ci.position, &Point3::origin()).to_vector();
        let n = ci.normal.into_inner();
        let fnorm = -n.dot(f);
        let ft = (f + n * fnorm).norm();
        assert!(fnorm >= -1e-9);
        assert!(ft <= 0.6 * fnorm + 1e-7, "tangential {ft} > μ·{fnorm}");
    }
    assert!(total.norm() < 1e-7);
    // Weight 1.962 N carried by friction: Σ|f_t| ≥ 1.962 so Σ f_n ≥ 1.962/0.6.
    let sum_fn: f64 = c
        .iter()
        .zip(&sol.forces)
        .map(|(ci, f)| -ci.normal.dot(f))
        .sum();
    assert!(sum_fn >= 1.962 / 0.6 - 1e-6);
}

/// Minimum norm: pushing straight into a single frictionless face needs exactly that push.
#[test]
fn frictionless_single_push_is_exact() {
    let c = vec![
        contact([0.0, 0.0, 0.1], [0.0, 0.0, 1.0], ContactModel::Frictionless),
        contact(
            [0.0, 0.0, -0.1],
            [0.0, 0.0, -1.0],
            ContactModel::Frictionless,
        ),
    ];
    // External wrench +2 N along z (lifting): the bottom finger... the top finger pushes −z.
    let w = Wrench::new(Vector3::new(0.0, 0.0, 2.0), Vector3::zeros());
    let sol = optimal_grasp_forces(&c, Point3::origin(), &w).unwrap();
    assert!(
        (sol.forces[0] - Vector3::new(0.0, 0.0, -2.0)).norm() < 1e-6,
        "{:?}",
        sol.forces
    );
    assert!(sol.forces[1].norm() < 1e-6);
}

#[test]
fn soft_finger_torsion_resists_a_twist() {
    let model = ContactModel::SoftFinger {
        friction: 0.5,
        torsional: 0.01,
    };
    let c = vec![
        contact([0.05, 0.0, 0.0], [1.0, 0.0, 0.0], model),
        contact([-0.05, 0.0, 0.0], [-1.0, 0.0, 0.0], model),
    ];
    let w = Wrench::new(Vector3::zeros(), Vector3::new(0.004, 0.0, 0.0));
    let sol = optimal_grasp_forces(&c, Point3::origin(), &w).unwrap();
    assert!(sol.info.equilibrium_residual < 1e-7);
    for ((ci, f), t) in c.iter().zip(&sol.forces).zip(&sol.normal_moments) {
        let fnorm = -ci.normal.dot(f);
        assert!(t.abs() <= 0.01 * fnorm + 1e-8);
    }
    // Hard fingers on the same axis cannot resist a torque about it.
    let hard: Vec<_> = c
        .iter()
        .map(|ci| {
            contact(
                ci.position.into(),
                ci.normal.into_inner().into(),
                ContactModel::HardFinger { friction: 0.5 },
            )
        })
        .collect();
    assert!(matches!(
        optimal_grasp_forces(&hard, Point3::origin(), &w),
        Err(QualityError::Infeasible { .. })
    ));
}

#[test]
fn unbalanceable_wrench_is_infeasible() {
    // One frictionless finger cannot resist a sideways force.
    let c = vec![contact(
        [0.0, 0.0, 0.1],
        [0.0, 0.0, 1.0],
        ContactModel::Frictionless,
    )];
    let w = Wrench::new(Vector3::new(1.0, 0.0, 0.0), Vector3::zeros());
    assert!(matches!(
        optimal_grasp_forces(&c, Point3::origin(), &w),
        Err(QualityError::Infeasible { .. })
    ));
    assert!(matches!(
        optimal_grasp_forces(&[], Point3::origin(), &w),
        Err(QualityError::InvalidInput { .. })
    ));
}
