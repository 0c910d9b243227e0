//! Force closure from the LP agrees with Q3 > 0.

use grasp_core::{ContactModel, Point3};
use grasp_quality::WrenchSpace;
use grasp_quality::{
    GraspGeometry, QualityWorkspace, ferrari_canny, force_closure, force_closure_lp,
};
use rand::Rng;

use crate::{random_sphere_grasp, rng};

/// 10 000 seeded random grasps (2–4 hard-finger contacts on a sphere, noisy normals,
/// μ ∈ [0.05, 0.8], 4-edge cones): the LP's verdict equals ε > 0 on every one.
#[test]
fn lp_force_closure_agrees_with_positive_epsilon_on_10000_grasps() {
    let mut r = rng(2026);
    let mut ws = QualityWorkspace::new();
    let (mut closed, mut open) = (0, 0);
    for k in 0..10_000 {
        let n = r.random_range(2..5);
        let mu = r.random_range(0.05..0.8);
        let c = random_sphere_grasp(&mut r, n, ContactModel::HardFinger { friction: mu });
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
        let q = ferrari_canny(
            &c,
            &g,
            &WrenchSpace {
                cone_edges: 4,
                ..WrenchSpace::default()
            },
            &mut ws,
        )
        .unwrap();
        let fc = force_closure_lp(&c, &g, None, 4, &mut ws).unwrap();
        assert_eq!(
            fc.force_closure,
            force_closure(&c, &g, None, 4, &mut ws)
                .unwrap()
                .force_closure
        );
        assert_eq!(
            fc.force_closure,
            q.epsilon > 0.0,
            "grasp {k}: LP {fc:?}, epsilon {}",
            q.epsilon
        );
        if fc.force_closure {
            closed += 1;
        } else {
            open += 1;
        }
    }
    // The sample must exercise both outcomes substantially.
    assert!(closed > 1000 && open > 1000, "closed {closed}, open {open}");
}
