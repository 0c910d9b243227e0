//! Trajectory generation benchmarks (thesis Sec. 3.5): the whole pipeline (filter, via
//! points, spline, quintic timing, fingertip IK at 100 Hz) for 4 fingers of the DEXMART-like
//! hand with 30 targets each on a 10 cm sphere, without collision checks; the same for the
//! 2-finger case of the tests with finger–finger and finger–palm checks at every sample;
//! and the Cartesian part alone (one finger's `FingertipPath`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::{Point3, Pose, Rotation3, Unit, Vector3, pose_from_xyz_rpy};
use grasp_planner::trajectory::{
    FingerTargets, FingertipPath, SurfaceTarget, TrajectoryParams, plan_trajectory,
};
use hand_model::{Hand, HandOptions, IkParams, IkWorkspace};

struct Scenario {
    hand: Hand,
    world_palm: Pose,
    q_start: Vec<f64>,
    requests: Vec<FingerTargets>,
}

/// The tests' scenario: a sphere of `radius` in front of the hand along `u` (palm frame),
/// `n` zig-zagging targets per finger sweeping `sweep` rad about the palm x axis.
fn scenario(
    fingers: &[&str],
    radius: f64,
    u: Vector3,
    n: usize,
    sweep: f64,
    spread: bool,
) -> Scenario {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let delta = TrajectoryParams::default().delta_f;
    let world_palm = pose_from_xyz_rpy([0.4, -0.1, 0.3], [0.3, -0.2, 1.0]);
    let mut mid = hand.mid_configuration();
    if spread {
        for (j, v) in [
            ("index_abd", -0.15),
            ("ring_abd", 0.1),
            ("little_abd", 0.25),
        ] {
            mid[hand.joint_names().iter().position(|n| *n == j).unwrap()] = v;
        }
    }
    let idx: Vec<usize> = fingers
        .iter()
        .map(|f| hand.finger_index(f).unwrap())
        .collect();
    let tips: Vec<Point3> = idx
        .iter()
        .map(|&f| Point3::from(hand.fingertip_pose(f, &mid).unwrap().translation.vector))
        .collect();
    let mean = tips.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / tips.len() as f64;
    let c = Point3::from(mean + (radius + delta) * u.normalize());
    let mut q = mid.clone();
    let mut ws = IkWorkspace::new(&hand);
    let mut requests = vec![];
    for (k, &f) in idx.iter().enumerate() {
        let d_f = (tips[k] - c).normalize();
        let targets: Vec<SurfaceTarget> = (0..n)
            .map(|i| {
                let s = 1.0 - i as f64 / (n - 1) as f64;
                let zig = if i + 1 < n && i % 2 == 1 { 0.01 } else { 0.0 };
                let r = Rotation3::from_axis_angle(&Vector3::x_axis(), sweep * s)
                    * Rotation3::from_axis_angle(
                        &Unit::new_normalize(d_f.cross(&Vector3::x())),
                        zig,
                    );
                let d = r * d_f;
                SurfaceTarget::new(world_palm * (c + radius * d), world_palm * d)
            })
            .collect();
        let first = world_palm.inverse() * (targets[0].position + delta * targets[0].normal);
        let info = hand
            .solve_fingertip_position(f, &first, &mut q, &IkParams::default(), &mut ws)
            .unwrap();
        assert!(info.converged, "{} start {:?}", fingers[k], info);
        requests.push(FingerTargets { finger: f, targets });
    }
    Scenario {
        hand,
        world_palm,
        q_start: q,
        requests,
    }
}

fn bench(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("trajectory");
    let four = scenario(
        &["index", "middle", "ring", "little"],
        0.1,
        -Vector3::z(),
        30,
        0.15,
        false,
    );
    let no_checks = TrajectoryParams {
        check_collisions: false,
        ..TrajectoryParams::default()
    };
    let t = plan_trajectory(
        &four.hand,
        &four.world_palm,
        &four.q_start,
        &four.requests,
        &no_checks,
    )
    .unwrap();
    eprintln!("4 fingers: {:?}", t.info);
    g.bench_function("4_fingers_30_targets_ik_100hz", |b| {
        b.iter(|| {
            black_box(
                plan_trajectory(
                    &four.hand,
                    &four.world_palm,
                    &four.q_start,
                    &four.requests,
                    &no_checks,
                )
                .unwrap()
                .info
                .samples,
            )
        })
    });
    let two = scenario(&["index", "ring"], 0.1, Vector3::y(), 30, 0.2, true);
    let checked = TrajectoryParams::default();
    let t = plan_trajectory(
        &two.hand,
        &two.world_palm,
        &two.q_start,
        &two.requests,
        &checked,
    )
    .unwrap();
    eprintln!("2 fingers: {:?}", t.info);
    g.bench_function("2_fingers_30_targets_ik_and_collisions_100hz", |b| {
        b.iter(|| {
            black_box(
                plan_trajectory(
                    &two.hand,
                    &two.world_palm,
                    &two.q_start,
                    &two.requests,
                    &checked,
                )
                .unwrap()
                .info
                .samples,
            )
        })
    });
    let start = two.world_palm
        * Point3::from(
            two.hand
                .fingertip_pose(two.requests[0].finger, &two.q_start)
                .unwrap()
                .translation
                .vector,
        );
    g.bench_function("fingertip_path_30_targets", |b| {
        b.iter(|| black_box(FingertipPath::new(start, &two.requests[0].targets, &checked).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
