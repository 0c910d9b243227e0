//! FK + all five fingertip Jacobians of the DEXMART-like hand, against the `k` crate (openrr)
//! on the same URDF in the same run, and one fingertip IK solve.
//!
//! Run: `cargo bench -p hand-model --bench kinematics`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hand_model::{FingertipKinematics, Hand, HandOptions, IkParams, IkWorkspace};

fn urdf_path() -> std::path::PathBuf {
    repo_fixtures::bundled_hand("dexmart_like.urdf")
}

fn bench(c: &mut Criterion) {
    let hand = Hand::from_urdf_file(urdf_path(), &HandOptions::default()).unwrap();
    let mut kin = FingertipKinematics::new(&hand);
    let q: Vec<f64> = hand.mid_configuration();

    let chain = k::Chain::<f64>::from_urdf_file(urdf_path()).unwrap();
    let serial: Vec<k::SerialChain<f64>> = hand
        .fingers()
        .iter()
        .map(|f| {
            let tip_joint = &hand.joints()[hand.links()[f.tip_link].parent_joint.unwrap()].name;
            k::SerialChain::from_end(chain.find(tip_joint).unwrap())
        })
        .collect();
    // k orders its joint vector by its own traversal: map ours onto it by name.
    let k_names: Vec<String> = chain.iter_joints().map(|j| j.name.clone()).collect();
    let names = hand.joint_names();
    let q_k: Vec<f64> = k_names
        .iter()
        .map(|n| q[names.iter().position(|m| m == n).unwrap()])
        .collect();

    let mut group = c.benchmark_group("fk_and_5_fingertip_jacobians_dexmart_like");
    group.bench_function("floatgrasp", |b| {
        b.iter(|| {
            hand.fingertip_kinematics(black_box(&q), &mut kin).unwrap();
            black_box(kin.jacobian(4)[(0, 0)])
        })
    });
    group.bench_function("k_crate", |b| {
        b.iter(|| {
            chain.set_joint_positions_unchecked(black_box(&q_k));
            let mut acc = 0.0;
            for s in &serial {
                let j = k::jacobian(s);
                acc += j[(0, 0)] + s.end_transform().translation.x;
            }
            black_box(acc)
        })
    });
    group.finish();

    let f = hand.finger_index("index").unwrap();
    let mut goal = q.clone();
    for (d, name) in names.iter().enumerate() {
        if name.starts_with("index_") && !name.ends_with("abd") {
            goal[d] += 0.25;
        }
    }
    let target = hand
        .fingertip_pose(f, &goal)
        .unwrap()
        .translation
        .vector
        .into();
    let mut ws = IkWorkspace::new(&hand);
    let params = IkParams::default();
    c.bench_function("fingertip_ik_index_from_mid", |b| {
        b.iter(|| {
            let mut start = q.clone();
            let info = hand
                .solve_fingertip_position(f, black_box(&target), &mut start, &params, &mut ws)
                .unwrap();
            black_box(info.residual)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
