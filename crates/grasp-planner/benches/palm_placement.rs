//! Palm placement benchmarks (the ideal arm of `palm_placement`): the joint palm + fingers
//! Gauss–Newton solve for 4 fingers of the DEXMART-like hand, once for targets the hand
//! reaches (the tips of a flexed configuration moved by a known palm pose) and once for
//! targets 8 cm too far apart (the stalled, unreachable case the local planner meets at the
//! edge of the reach).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Isometry3, Point3, Unit, Vector3};
use grasp_planner::{PalmPlacementParams, place_palm};
use hand_model::{Hand, HandOptions};

fn bench(cr: &mut Criterion) {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let fingers: Vec<usize> = ["thumb", "index", "ring", "little"]
        .iter()
        .map(|n| hand.finger_index(n).unwrap())
        .collect();
    let mut q = hand.mid_configuration();
    for (k, name) in hand.joint_names().iter().enumerate() {
        if name.ends_with("_pip") {
            q[k] += 0.2;
        }
    }
    let palm = Isometry3::new(Vector3::new(0.4, 0.1, 0.3), Vector3::new(3.0, 0.2, 0.1));
    let reached: Vec<Point3> = fingers
        .iter()
        .map(|&f| palm * Point3::from(hand.fingertip_pose(f, &q).unwrap().translation.vector))
        .collect();
    let centre = reached.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / 4.0;
    let far: Vec<Point3> = reached
        .iter()
        .map(|p| p + (p.coords - centre).normalize() * 0.08)
        .collect();
    let approach = Unit::new_normalize(palm.rotation * -Vector3::z());
    let start = hand.mid_configuration();
    let params = PalmPlacementParams::default();
    let mut g = cr.benchmark_group("place_palm");
    for (name, targets) in [
        ("4_fingers_reached", &reached),
        ("4_fingers_8cm_too_far", &far),
    ] {
        let fit = place_palm(&hand, &fingers, targets, &approach, &start, &params).unwrap();
        eprintln!(
            "{name}: reachable {} in {} rounds",
            fit.reachable, fit.rounds
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                place_palm(
                    black_box(&hand),
                    &fingers,
                    black_box(targets),
                    &approach,
                    &start,
                    &params,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
