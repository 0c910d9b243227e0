//! Integration tests of `hand-model` against analytic cases, finite differences, the bundled
//! DEXMART-like hands and the real third-party URDFs in `fixtures/third_party/`.

use std::collections::HashMap;

use grasp_core::{Matrix3, Point3, Vector3};
use hand_model::{
    FingertipKinematics, Hand, HandError, HandOptions, IkGiveUp, IkParams, IkWorkspace,
    LoadWarning, singularity_measures,
};
use nalgebra::Matrix6xX;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use repo_fixtures::fixture;

/// A bundled hand (`crates/hand-model/hands/<file>`).
fn load_bundled(file: &str) -> Hand {
    Hand::from_urdf_file(repo_fixtures::bundled_hand(file), &HandOptions::default())
        .unwrap_or_else(|e| panic!("{file}: {e}"))
}

fn load(rel: &str) -> Hand {
    Hand::from_urdf_file(fixture(rel), &HandOptions::default())
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn all_hands() -> Vec<(&'static str, Hand)> {
    vec![
        ("dexmart_like", load_bundled("dexmart_like.urdf")),
        (
            "dexmart_like_coupled",
            load_bundled("dexmart_like_coupled.urdf"),
        ),
        ("allegro", load("third_party/allegro_hand_right.urdf")),
        ("schunk_svh", load("third_party/schunk_svh_hand_right.urdf")),
    ]
}

/// A random actuated configuration within limits, expanded through the mimic couplings.
/// The tip position of finger `f` at a random configuration ([`random_q`]): a target the
/// finger reaches.
fn random_tip(hand: &Hand, f: usize, rng: &mut ChaCha8Rng) -> Point3 {
    let goal = random_q(hand, rng);
    hand.fingertip_pose(f, &goal)
        .unwrap()
        .translation
        .vector
        .into()
}

fn random_q(hand: &Hand, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let act: Vec<f64> = hand
        .actuated_joints()
        .iter()
        .map(|&d| {
            let l = hand.dof_joint(d).limits;
            if l.is_bounded() {
                rng.random_range(l.lower..=l.upper)
            } else {
                rng.random_range(-3.0..3.0)
            }
        })
        .collect();
    let mut q = vec![0.0; hand.dof()];
    hand.expand_actuated(&act, &mut q).unwrap();
    q
}

/// Angular velocity ω with `Ṙ Rᵀ = S(ω)` from `R(+h)` and `R(−h)` (central difference).
fn angular_fd(rp: &Matrix3, rm: &Matrix3, h: f64) -> Vector3 {
    let s = (rp - rm) / (2.0 * h) * (0.5 * (rp + rm)).transpose();
    Vector3::new(
        0.5 * (s[(2, 1)] - s[(1, 2)]),
        0.5 * (s[(0, 2)] - s[(2, 0)]),
        0.5 * (s[(1, 0)] - s[(0, 1)]),
    )
}

const PLANAR_3R: &str = r#"<robot name="planar3">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
</robot>"#;

#[test]
fn planar_three_link_chain_matches_closed_form() {
    let hand = Hand::from_urdf_str(PLANAR_3R, &HandOptions::default()).unwrap();
    assert_eq!(hand.fingers().len(), 1);
    let (l1, l2, l3) = (0.5, 0.3, 0.2);
    let mut kin = FingertipKinematics::new(&hand);
    for q in [[0.0, 0.0, 0.0], [0.3, -0.7, 1.1], [2.0, 1.5, -2.5]] {
        hand.fingertip_kinematics(&q, &mut kin).unwrap();
        let (a1, a12, a123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        let x = l1 * a1.cos() + l2 * a12.cos() + l3 * a123.cos();
        let y = l1 * a1.sin() + l2 * a12.sin() + l3 * a123.sin();
        let p = kin.tip_position(0);
        assert!(
            (p - Point3::new(x, y, 0.0)).norm() < 1e-14,
            "{p} vs ({x}, {y})"
        );
        let pose = kin.tip_pose(0);
        assert!(
            (pose.rotation.angle()
                - a123
                    .rem_euclid(std::f64::consts::TAU)
                    .min(std::f64::consts::TAU - a123.rem_euclid(std::f64::consts::TAU)))
            .abs()
                < 1e-12
        );
        // Analytic Jacobian: d x/d q1 = -y, d y/d q1 = x, etc.; angular z = 1.
        let j = kin.jacobian(0);
        let expect_dx = [-y, -(l2 * a12.sin() + l3 * a123.sin()), -l3 * a123.sin()];
        let expect_dy = [x, l2 * a12.cos() + l3 * a123.cos(), l3 * a123.cos()];
        for k in 0..3 {
            assert!((j[(0, k)] - expect_dx[k]).abs() < 1e-14);
            assert!((j[(1, k)] - expect_dy[k]).abs() < 1e-14);
            assert!(j[(2, k)].abs() < 1e-15 && j[(3, k)].abs() < 1e-15 && j[(4, k)].abs() < 1e-15);
            assert!((j[(5, k)] - 1.0).abs() < 1e-15);
        }
    }
    // Stretched out the chain is singular in the radial direction.
    hand.fingertip_kinematics(&[0.0, 0.0, 0.0], &mut kin)
        .unwrap();
    let m = singularity_measures(kin.jacobian(0));
    assert!(m.min_singular_value < 1e-12 && m.manipulability < 1e-12);
}

#[test]
fn every_fingertip_jacobian_matches_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let h = 1e-6;
    for (name, hand) in all_hands() {
        let mut kin = FingertipKinematics::new(&hand);
        for _ in 0..100 {
            let q = random_q(&hand, &mut rng);
            hand.fingertip_kinematics(&q, &mut kin).unwrap();
            for (f, finger) in hand.fingers().iter().enumerate() {
                let j = kin.jacobian(f);
                for (k, &joint) in finger.joints.iter().enumerate() {
                    let d = hand.joints()[joint].dof.unwrap();
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[d] += h;
                    qm[d] -= h;
                    let tp = hand.fingertip_pose(f, &qp).unwrap();
                    let tm = hand.fingertip_pose(f, &qm).unwrap();
                    let lin = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                    let rp = *tp.rotation.to_rotation_matrix().matrix();
                    let rm = *tm.rotation.to_rotation_matrix().matrix();
                    let ang = angular_fd(&rp, &rm, h);
                    for r in 0..3 {
                        assert!(
                            (j[(r, k)] - lin[r]).abs() < 1e-6,
                            "{name}/{}: J_P[{r},{k}] {} vs fd {}",
                            finger.name,
                            j[(r, k)],
                            lin[r]
                        );
                        assert!(
                            (j[(r + 3, k)] - ang[r]).abs() < 1e-6,
                            "{name}/{}: J_O[{r},{k}] {} vs fd {}",
                            finger.name,
                            j[(r + 3, k)],
                            ang[r]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn actuated_jacobian_matches_differences_through_the_couplings() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let h = 1e-6;
    for (name, hand) in all_hands() {
        let mut kin = FingertipKinematics::new(&hand);
        let mut red = Matrix6xX::zeros(0);
        for _ in 0..20 {
            let q = random_q(&hand, &mut rng);
            let act = hand.actuated_of(&q);
            hand.fingertip_kinematics(&q, &mut kin).unwrap();
            for (f, finger) in hand.fingers().iter().enumerate() {
                kin.actuated_jacobian(finger, f, &mut red);
                // Reduced = full × coupling matrix C.
                let mut c = nalgebra::DMatrix::zeros(finger.chain_len(), finger.actuated.len());
                for (k, &(a, m)) in finger.coupling.iter().enumerate() {
                    c[(k, a)] = m;
                }
                let prod = kin.jacobian(f) * &c;
                assert!((prod - &red).norm() < 1e-14);
                for (a, &ga) in finger.actuated.iter().enumerate() {
                    let (mut ap, mut am) = (act.clone(), act.clone());
                    ap[ga] += h;
                    am[ga] -= h;
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    hand.expand_actuated(&ap, &mut qp).unwrap();
                    hand.expand_actuated(&am, &mut qm).unwrap();
                    let tp = hand.fingertip_pose(f, &qp).unwrap().translation.vector;
                    let tm = hand.fingertip_pose(f, &qm).unwrap().translation.vector;
                    let lin = (tp - tm) / (2.0 * h);
                    for r in 0..3 {
                        assert!(
                            (red[(r, a)] - lin[r]).abs() < 1e-6,
                            "{name}/{}: {} vs {}",
                            finger.name,
                            red[(r, a)],
                            lin[r]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn mimic_joints_follow_multiplier_and_offset() {
    let hand = load_bundled("dexmart_like_coupled.urdf");
    assert_eq!(hand.dof(), 20);
    assert_eq!(hand.actuated_joints().len(), 15);
    let names = hand.joint_names();
    let pip = names.iter().position(|n| *n == "index_pip").unwrap();
    let dip = names.iter().position(|n| *n == "index_dip").unwrap();
    let mut q = hand.mid_configuration();
    q[pip] = 1.2;
    hand.apply_mimic(&mut q);
    assert!((q[dip] - 1.2 * 45.0 / 85.0).abs() < 1e-9);
    // The index finger has 4 chain joints but 3 actuated variables.
    let f = hand.finger_index("index").unwrap();
    assert_eq!(hand.fingers()[f].chain_len(), 4);
    assert_eq!(hand.fingers()[f].actuated.len(), 3);

    // Schunk SVH: 20 revolute joints, 11 mimic, 9 actuated; offsets applied.
    let svh = load("third_party/schunk_svh_hand_right.urdf");
    assert_eq!(svh.dof(), 20);
    assert_eq!(svh.actuated_joints().len(), 9);
    let act: Vec<f64> = (0..9).map(|i| 0.05 * i as f64 + 0.1).collect();
    let mut q = vec![0.0; 20];
    svh.expand_actuated(&act, &mut q).unwrap();
    let mut mimics = 0;
    for d in 0..20 {
        let j = svh.dof_joint(d);
        if let Some(m) = j.mimic {
            mimics += 1;
            let master = svh.joints()[m.master].dof.unwrap();
            assert!(
                (q[d] - (m.multiplier * q[master] + m.offset)).abs() < 1e-12,
                "{}",
                j.name
            );
        }
    }
    assert_eq!(mimics, 11);
}

#[test]
fn real_third_party_files_load_despite_their_quirks() {
    let allegro = load("third_party/allegro_hand_right.urdf");
    assert_eq!(allegro.fingers().len(), 4);
    assert_eq!(allegro.dof(), 16);
    let names: Vec<&str> = allegro.fingers().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["link_3.0", "link_7.0", "link_11.0", "link_15.0"]);
    assert!(allegro.fingers().iter().all(|f| f.chain_len() == 4));
    // Allegro's collision shapes are primitives: no warnings, every finger link has shapes.
    // Allegro's link collisions are primitives; only the fingertip meshes are missing.
    assert_eq!(allegro.warnings().len(), 4, "{:?}", allegro.warnings());
    assert!(
        allegro
            .warnings()
            .iter()
            .all(|w| matches!(w, LoadWarning::MissingMesh { link, .. } if link.ends_with("_tip")))
    );
    assert!(
        allegro.links()[allegro.link_index("link_1.0").unwrap()]
            .collision
            .len()
            == 1
    );

    // Schunk SVH: an <origin> directly inside a <link>, missing collision meshes, and mimics
    // whose masters' ranges overshoot their own limits by more than rounding.
    let svh = load("third_party/schunk_svh_hand_right.urdf");
    let mut svh_names: Vec<&str> = svh.fingers().iter().map(|f| f.name.as_str()).collect();
    svh_names.sort();
    assert_eq!(svh_names, ["ff", "lf", "mf", "rf", "th"]);
    assert!(!svh.warnings().is_empty());
    assert!(svh.warnings().iter().all(|w| matches!(
        w,
        LoadWarning::MissingMesh { .. } | LoadWarning::MimicBeyondLimits { .. }
    )));
    assert!(svh.warnings().iter().any(|w| matches!(
        w,
        LoadWarning::MimicBeyondLimits { joint, limits, .. } if joint == "right_hand_j15" && (limits.1 - 1.334).abs() < 1e-9
    )));
    let q = svh.mid_configuration();
    let mut kin = FingertipKinematics::new(&svh);
    svh.fingertip_kinematics(&q, &mut kin).unwrap();
    for f in 0..5 {
        let p = kin.tip_position(f);
        assert!(
            p.coords.norm() > 0.05 && p.coords.norm() < 0.35,
            "{}: {p}",
            svh.fingers()[f].name
        );
    }
}

#[test]
fn link_poses_agree_with_the_fingertip_kernel() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (name, hand) in all_hands() {
        for _ in 0..10 {
            let q = random_q(&hand, &mut rng);
            let poses = hand.link_poses(&q).unwrap();
            for (f, finger) in hand.fingers().iter().enumerate() {
                let a = poses[finger.tip_link];
                let b = hand.fingertip_pose(f, &q).unwrap();
                assert!(
                    (a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12,
                    "{name}"
                );
            }
        }
    }
    // A non-root palm: poses are expressed in that link's frame.
    // Schunk SVH's root `base_link` holds `right_hand_base_link` turned by −π/2 about z.
    let opts = HandOptions {
        palm_link: Some("right_hand_base_link".into()),
        ..Default::default()
    };
    let svh =
        Hand::from_urdf_file(fixture("third_party/schunk_svh_hand_right.urdf"), &opts).unwrap();
    let q = svh.mid_configuration();
    let poses = svh.link_poses(&q).unwrap();
    let palm = poses[svh.link_index("right_hand_base_link").unwrap()];
    assert!(palm.to_homogeneous().is_identity(1e-12));
    let root = poses[svh.link_index("base_link").unwrap()];
    // The file writes the angle as 1.57079 (not π/2): kept as published.
    let published_angle = "1.57079".parse::<f64>().unwrap();
    assert!((root.rotation.angle() - published_angle).abs() < 1e-9);
    let root_svh = load("third_party/schunk_svh_hand_right.urdf");
    for f in 0..5 {
        let in_root = root_svh.fingertip_pose(f, &q).unwrap();
        let in_palm = svh.fingertip_pose(f, &q).unwrap();
        assert!(((root * in_root).to_homogeneous() - in_palm.to_homogeneous()).norm() < 1e-12);
        assert!(
            (poses[svh.fingers()[f].tip_link].to_homogeneous() - in_palm.to_homogeneous()).norm()
                < 1e-12
        );
    }
}

#[test]
fn dexmart_like_geometry_is_as_documented() {
    let hand = load_bundled("dexmart_like.urdf");
    let names: Vec<&str> = hand.fingers().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["thumb", "index", "middle", "ring", "little"]);
    assert_eq!(hand.dof(), 20);
    // Straight index finger: tip 18 + 38 + 28 + 28.5 mm beyond the knuckle along its direction.
    let q = vec![0.0; 20];
    let f = hand.finger_index("index").unwrap();
    let tip = hand.fingertip_pose(f, &q).unwrap().translation.vector;
    let knuckle = Vector3::new(0.027, 0.045, 0.0);
    assert!(((tip - knuckle).norm() - 0.1125).abs() < 1e-12);
    let middle = hand
        .fingertip_pose(hand.finger_index("middle").unwrap(), &q)
        .unwrap()
        .translation
        .vector;
    assert!(((middle - Vector3::new(0.009, 0.047, 0.0)).norm() - 0.1145).abs() < 1e-12);
    // Limits as published: abduction ±15°, MCP −5..85°, PIP 0..85°, DIP 0..45°.
    let deg = std::f64::consts::PI / 180.0;
    let lim = |n: &str| hand.joints()[hand.joint_index(n).unwrap()].limits;
    assert!(
        (lim("index_abd").lower + 15.0 * deg).abs() < 1e-8
            && (lim("index_abd").upper - 15.0 * deg).abs() < 1e-8
    );
    assert!(
        (lim("middle_mcp").lower + 5.0 * deg).abs() < 1e-8
            && (lim("middle_mcp").upper - 85.0 * deg).abs() < 1e-8
    );
    assert!(
        (lim("ring_pip").upper - 85.0 * deg).abs() < 1e-8
            && (lim("little_dip").upper - 45.0 * deg).abs() < 1e-8
    );
    // Flexion closes the fingers toward +z (the palm side).
    let mut bent = q.clone();
    bent[hand
        .joint_names()
        .iter()
        .position(|n| *n == "index_mcp")
        .unwrap()] = 1.0;
    assert!(hand.fingertip_pose(f, &bent).unwrap().translation.z > 0.05);
    // The palm camera looks out of the palm (+z of base).
    let poses = hand.link_poses(&q).unwrap();
    let cam = poses[hand.link_index("palm_camera").unwrap()];
    assert!((cam.rotation * Vector3::z() - Vector3::z()).norm() < 1e-12);
    assert!((cam.translation.z - 0.01).abs() < 1e-12);
}

#[test]
fn the_thumb_opposes_every_finger() {
    // For a 10 × 10 grid of MCP/PIP flexions of each finger, IK drives the thumb tip onto that
    // finger's tip: a pinch must be possible with each of the four fingers.
    let hand = load_bundled("dexmart_like.urdf");
    let thumb = hand.finger_index("thumb").unwrap();
    let names = hand.joint_names();
    let mut ws = IkWorkspace::new(&hand);
    for finger in ["index", "middle", "ring", "little"] {
        let f = hand.finger_index(finger).unwrap();
        let mut pinches = 0;
        for i in 0..10 {
            for k in 0..10 {
                let mut q = hand.mid_configuration();
                q[names
                    .iter()
                    .position(|n| *n == format!("{finger}_mcp"))
                    .unwrap()] = -0.08 + 1.56 * i as f64 / 9.0;
                q[names
                    .iter()
                    .position(|n| *n == format!("{finger}_pip"))
                    .unwrap()] = 1.48 * k as f64 / 9.0;
                let target: Point3 = hand
                    .fingertip_pose(f, &q)
                    .unwrap()
                    .translation
                    .vector
                    .into();
                let info = hand
                    .solve_fingertip_position(thumb, &target, &mut q, &IkParams::default(), &mut ws)
                    .unwrap();
                pinches += usize::from(info.residual < 1e-5);
            }
        }
        assert!(
            pinches >= 10,
            "the thumb reaches the {finger} tip in only {pinches}/100 flexions"
        );
    }
}

#[test]
fn ik_reaches_random_reachable_targets() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for file in ["dexmart_like.urdf", "dexmart_like_coupled.urdf"] {
        let hand = load_bundled(file);
        let mut ws = IkWorkspace::new(&hand);
        let params = IkParams::default();
        let (mut reached, mut total, mut iters) = (0, 0, 0);
        for i in 0..1000 {
            let f = i % hand.fingers().len();
            let target = random_tip(&hand, f, &mut rng);
            let mut q = hand.mid_configuration();
            let info = hand
                .solve_fingertip_position(f, &target, &mut q, &params, &mut ws)
                .unwrap();
            let achieved = hand.fingertip_pose(f, &q).unwrap().translation.vector;
            assert!(
                ((achieved - target.coords).norm() - info.residual).abs() < 1e-12,
                "residual must describe q"
            );
            hand.check_limits(&q).unwrap();
            total += 1;
            iters += info.iterations;
            if (achieved - target.coords).norm() < 1e-5 {
                reached += 1;
            }
        }
        assert!(
            reached as f64 >= 0.99 * total as f64,
            "{file}: reached {reached}/{total}, mean iterations {}",
            iters / total
        );
    }
}

#[test]
fn ik_gives_up_on_targets_out_of_reach_and_never_on_reachable_ones() {
    const ROUNDS: usize = 10;
    let give_up = IkParams {
        give_up: Some(IkGiveUp {
            residual: 1e-3,
            min_improvement: 0.01,
            stalled_steps: 8,
        }),
        ..IkParams::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for file in ["dexmart_like.urdf", "dexmart_like_coupled.urdf"].repeat(ROUNDS) {
        let hand = load_bundled(file);
        let mut ws = IkWorkspace::new(&hand);
        let (mut out_of_reach, mut saved, mut total) = (0usize, 0usize, 0usize);
        for i in 0..400 {
            let f = i % hand.fingers().len();
            let tip = random_tip(&hand, f, &mut rng);
            // Every other target pushed 1–3 cm off the reachable one, mostly out of reach.
            let target = if i % 2 == 0 {
                tip
            } else {
                let d = Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                tip + d.normalize() * rng.random_range(0.01..0.03)
            };
            let (mut q_full, mut q_quit) = (hand.mid_configuration(), hand.mid_configuration());
            let full = hand
                .solve_fingertip_position(f, &target, &mut q_full, &IkParams::default(), &mut ws)
                .unwrap();
            let quit = hand
                .solve_fingertip_position(f, &target, &mut q_quit, &give_up, &mut ws)
                .unwrap();
            total += 1;
            // Reached without giving up → reached with it, to the same joints.
            if full.residual <= 1e-4 {
                assert!(
                    quit.residual <= 1e-4,
                    "{file} finger {f}: gave up on a reachable target at {:e} m",
                    quit.residual
                );
                assert_eq!(q_full, q_quit, "{file}: a reachable solve changed");
            } else {
                out_of_reach += 1;
                // Never a false "reached", never below the full solve's best.
                assert!(quit.residual >= full.residual - 1e-15);
                assert!(quit.iterations <= full.iterations);
                saved += full.iterations - quit.iterations;
                let achieved = hand.fingertip_pose(f, &q_quit).unwrap().translation.vector;
                assert!((quit.residual - (achieved - target.coords).norm()).abs() < 1e-12);
            }
        }
        assert!(
            out_of_reach >= 50,
            "{file}: only {out_of_reach}/{total} out of reach"
        );
        assert!(
            saved >= 5 * out_of_reach,
            "{file}: {saved} iterations saved over {out_of_reach} targets out of reach"
        );
    }
    // Bad give-up parameters are errors.
    let hand = load_bundled("dexmart_like.urdf");
    let f = hand.finger_index("index").unwrap();
    let mut q = hand.mid_configuration();
    let mut ws = IkWorkspace::new(&hand);
    for (bad, name) in [
        (
            IkGiveUp {
                residual: 1e-3,
                min_improvement: 1.5,
                stalled_steps: 3,
            },
            "give_up.min_improvement",
        ),
        (
            IkGiveUp {
                residual: f64::NAN,
                min_improvement: 0.02,
                stalled_steps: 3,
            },
            "give_up.residual",
        ),
        (
            IkGiveUp {
                residual: 1e-3,
                min_improvement: 0.02,
                stalled_steps: 0,
            },
            "give_up.stalled_steps",
        ),
    ] {
        let params = IkParams {
            give_up: Some(bad),
            ..IkParams::default()
        };
        let err = hand
            .solve_fingertip_position(f, &Point3::new(0.0, 0.1, 0.0), &mut q, &params, &mut ws)
            .unwrap_err();
        assert!(
            matches!(err, HandError::InvalidParameter { name: n, .. } if n == name),
            "{err}"
        );
    }
}

#[test]
fn ik_on_an_unreachable_target_reports_the_closest_point() {
    let hand = load_bundled("dexmart_like.urdf");
    let f = hand.finger_index("index").unwrap();
    let mut ws = IkWorkspace::new(&hand);
    let target = Point3::new(0.027, 1.0, 0.0); // a metre away, along the finger's direction
    let mut q = hand.mid_configuration();
    let info = hand
        .solve_fingertip_position(f, &target, &mut q, &IkParams::default(), &mut ws)
        .unwrap();
    assert!(!info.converged);
    // The closest point is the straight finger: 1 m − (0.045 + 0.1125) m away, up to the ±15° abduction splay.
    let achieved = hand.fingertip_pose(f, &q).unwrap().translation.vector;
    assert!((info.residual - (achieved - target.coords).norm()).abs() < 1e-12);
    assert!(
        (info.residual - (1.0 - 0.045 - 0.1125)).abs() < 2e-3,
        "residual {}",
        info.residual
    );
    hand.check_limits(&q).unwrap();
    // Bad inputs are errors, not panics.
    assert!(matches!(
        hand.solve_fingertip_position(
            f,
            &Point3::new(f64::NAN, 0.0, 0.0),
            &mut q,
            &IkParams::default(),
            &mut ws
        ),
        Err(HandError::NonFiniteInput { .. })
    ));
    let bad = IkParams {
        tolerance: -1.0,
        ..IkParams::default()
    };
    assert!(matches!(
        hand.solve_fingertip_position(f, &target, &mut q, &bad, &mut ws),
        Err(HandError::InvalidParameter {
            name: "tolerance",
            ..
        })
    ));
    assert!(matches!(
        hand.solve_fingertip_position(9, &target, &mut q, &IkParams::default(), &mut ws),
        Err(HandError::FingerIndex { index: 9, count: 5 })
    ));
    let mut short = vec![0.0; 3];
    assert!(matches!(
        hand.solve_fingertip_position(f, &target, &mut short, &IkParams::default(), &mut ws),
        Err(HandError::DimensionMismatch {
            expected: 20,
            found: 3,
            ..
        })
    ));
}

#[test]
fn collision_distances_are_geometric() {
    use hand_model::parry_bridge::parry::shape::Ball;
    let hand = load_bundled("dexmart_like.urdf");
    let q = vec![0.0; 20];
    let poses = hand.link_poses(&q).unwrap();
    let index = hand.finger_index("index").unwrap();
    let middle = hand.finger_index("middle").unwrap();
    // A 1 cm ball 5 cm above the straight index fingertip along +z: distance 5 − 1 − 0.85 cm.
    let tip = hand.fingertip_pose(index, &q).unwrap().translation.vector;
    let ball_pose = grasp_core::Pose::translation(tip.x, tip.y, tip.z + 0.05);
    let d = hand
        .finger_shape_distance(&poses, index, &Ball::new(0.01), &ball_pose)
        .unwrap()
        .unwrap();
    assert!((d - (0.05 - 0.01 - 0.0085)).abs() < 1e-9, "{d}");
    // Straight neighbouring fingers are separated; abducting them together closes the gap.
    let d0 = hand
        .finger_finger_distance(&poses, index, middle)
        .unwrap()
        .unwrap();
    assert!(d0 > 0.0);
    let mut q2 = q.clone();
    let names = hand.joint_names();
    q2[names.iter().position(|n| *n == "index_abd").unwrap()] = 0.26;
    q2[names.iter().position(|n| *n == "middle_abd").unwrap()] = -0.26;
    let d1 = hand
        .finger_finger_distance(&hand.link_poses(&q2).unwrap(), index, middle)
        .unwrap()
        .unwrap();
    assert!(d1 < d0 && d1 == 0.0, "{d0} -> {d1}");
    // Curling the index fully brings it onto the palm.
    let far = hand.finger_palm_distance(&poses, index).unwrap().unwrap();
    let mut curl = q.clone();
    for j in ["index_mcp", "index_pip", "index_dip"] {
        curl[names.iter().position(|n| *n == j).unwrap()] =
            hand.joints()[hand.joint_index(j).unwrap()].limits.upper;
    }
    let near = hand
        .finger_palm_distance(&hand.link_poses(&curl).unwrap(), index)
        .unwrap()
        .unwrap();
    assert!(near < far, "{far} -> {near}");
    assert!(matches!(
        hand.finger_palm_distance(&poses[..3], index),
        Err(HandError::DimensionMismatch { .. })
    ));
}

#[test]
fn links_touching_at_rest_are_not_collisions() {
    // The DEXMART-like thumb's proximal link is sunk in the palm box at mid-range: that one
    // pair touches by construction and is skipped, so the thumb is clear of the palm there.
    let hand = load_bundled("dexmart_like.urdf");
    assert_eq!(rest_pair_names(&hand), [("palm", "thumb_proximal")]);
    let q = hand.mid_configuration();
    let poses = hand.link_poses(&q).unwrap();
    let thumb = hand.finger_index("thumb").unwrap();
    let d = hand.finger_palm_distance(&poses, thumb).unwrap().unwrap();
    assert!(d > 0.001, "{d}");
    // Other links still collide with the palm: the thumb swung across it.
    let mut across = q.clone();
    let jn = hand.joint_names();
    across[jn.iter().position(|n| *n == "thumb_abd").unwrap()] = 1.3;
    across[jn.iter().position(|n| *n == "thumb_mcp").unwrap()] = 0.2;
    let d = hand
        .finger_palm_distance(&hand.link_poses(&across).unwrap(), thumb)
        .unwrap()
        .unwrap();
    assert_eq!(d, 0.0);
    // A finger whose second link overlaps the palm at rest: that pair only.
    let urdf = r#"<robot name="r">
      <link name="palm"><collision><geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
      <link name="a"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
      <link name="b"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
      <link name="tip"><collision><geometry><sphere radius="0.005"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="palm"/><child link="a"/>
        <origin xyz="0 0.04 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0 0.01 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j3" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0 0.05 0"/></joint>
    </robot>"#;
    let opts = HandOptions {
        tip_links: Some(vec!["tip".into()]),
        ..HandOptions::default()
    };
    let hand = Hand::from_urdf_str(urdf, &opts).unwrap();
    assert_eq!(rest_pair_names(&hand), [("palm", "b")]);
}

/// The link names of `hand`'s rest-contact pairs.
fn rest_pair_names(hand: &Hand) -> Vec<(&str, &str)> {
    hand.rest_contact_pairs()
        .iter()
        .map(|&(a, b)| (hand.links()[a].name.as_str(), hand.links()[b].name.as_str()))
        .collect()
}

#[test]
fn grasp_start_parks_idle_fingers_open_and_bounded_queries_agree() {
    let hand = load_bundled("dexmart_like.urdf");
    let index = hand.finger_index("index").unwrap();
    let middle = hand.finger_index("middle").unwrap();
    let q = hand.grasp_start_configuration(&[index]);
    let mid = hand.mid_configuration();
    let jn = hand.joint_names();
    let at = |q: &[f64], n: &str| q[jn.iter().position(|x| *x == n).unwrap()];
    assert_eq!(at(&q, "index_mcp"), at(&mid, "index_mcp"));
    // Straight: every idle joint at the admissible value closest to 0.
    for n in [
        "middle_abd",
        "middle_mcp",
        "middle_pip",
        "thumb_abd",
        "little_dip",
    ] {
        assert_eq!(at(&q, n), 0.0, "{n}");
    }
    // The bounded queries: the distance when it is within the limit, `None` beyond it.
    let poses = hand.link_poses(&q).unwrap();
    let d = hand
        .finger_finger_distance(&poses, index, middle)
        .unwrap()
        .unwrap();
    assert!(d > 0.0);
    let below = |limit| {
        hand.finger_finger_distance_below(&poses, index, middle, limit)
            .unwrap()
    };
    assert_eq!(below(2.0 * d), Some(d));
    assert_eq!(below(0.5 * d), None);
    let p = hand.finger_palm_distance(&poses, index).unwrap().unwrap();
    assert_eq!(
        hand.finger_palm_distance_below(&poses, index, p).unwrap(),
        Some(p)
    );
    assert_eq!(
        hand.finger_palm_distance_below(&poses, index, 0.5 * p)
            .unwrap(),
        None
    );
    // Placed once for many queries: the same answers.
    let placed = hand.placed_shapes(&q).unwrap();
    assert_eq!(
        hand.placed_finger_finger_distance_below(&placed, index, middle, 2.0 * d)
            .unwrap(),
        Some(d)
    );
    assert_eq!(
        hand.placed_finger_palm_distance_below(&placed, index, p)
            .unwrap(),
        Some(p)
    );
}

#[test]
fn configuration_maps_and_checks() {
    let hand = load_bundled("dexmart_like_coupled.urdf");
    let mut map = HashMap::new();
    map.insert("index_pip".to_string(), 0.85);
    let q = hand.configuration_from_map(&map).unwrap();
    let names = hand.joint_names();
    assert!(
        (q[names.iter().position(|n| *n == "index_dip").unwrap()] - 0.85 * 45.0 / 85.0).abs()
            < 1e-9
    );
    map.insert("no_such_joint".to_string(), 0.0);
    assert!(matches!(
        hand.configuration_from_map(&map),
        Err(HandError::UnknownJoint { .. })
    ));
    let mut out = vec![0.0; 20];
    out[0] = 5.0;
    assert!(matches!(
        hand.check_limits(&out),
        Err(HandError::JointLimit { .. })
    ));
    out[0] = f64::NAN;
    assert!(matches!(
        hand.check_configuration(&out),
        Err(HandError::NonFiniteInput { .. })
    ));
}

// ---------- malformed input ----------

fn parse(urdf: &str) -> Result<Hand, HandError> {
    Hand::from_urdf_str(urdf, &HandOptions::default())
}

const OK_JOINT: &str = r#"<joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

#[test]
fn malformed_urdfs_give_the_right_error() {
    let robot = |body: &str| format!(r#"<robot name="r">{body}</robot>"#);
    type Case = (&'static str, String, fn(&HandError) -> bool);
    let cases: Vec<Case> = vec![
        (
            "not xml",
            "<robot name=\"r\"><link name=\"a\">".to_string(),
            |e| matches!(e, HandError::MalformedUrdf { .. }),
        ),
        ("no links", robot(""), |e| {
            matches!(e, HandError::NoLinks | HandError::MalformedUrdf { .. })
        }),
        (
            "duplicate link",
            robot(&format!(
                r#"<link name="a"/><link name="a"/><link name="b_tip"/>{OK_JOINT}"#
            )),
            |e| matches!(e, HandError::DuplicateLink { link } if link == "a"),
        ),
        (
            "unknown child",
            robot(
                r#"<link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#,
            ),
            |e| matches!(e, HandError::UnknownLink { link, role: "child", .. } if link == "ghost"),
        ),
        (
            "unknown parent",
            robot(
                r#"<link name="a"/><joint name="j" type="fixed"><parent link="ghost"/><child link="a"/></joint>"#,
            ),
            |e| matches!(e, HandError::UnknownLink { role: "parent", .. }),
        ),
        (
            "two roots",
            robot(r#"<link name="a"/><link name="b"/>"#),
            |e| matches!(e, HandError::MultipleRoots { roots } if roots.len() == 2),
        ),
        (
            "cycle",
            robot(
                r#"<link name="a"/><link name="b"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
            ),
            |e| matches!(e, HandError::Cycle { .. }),
        ),
        (
            "cycle beside a root",
            robot(
                r#"<link name="r"/><link name="a"/><link name="b"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
            ),
            |e| matches!(e, HandError::Cycle { .. }),
        ),
        (
            "two parents",
            robot(
                r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>"#,
            ),
            |e| matches!(e, HandError::LinkWithTwoParents { link, .. } if link == "c"),
        ),
        (
            "inverted limits",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>"#,
            ),
            |e| matches!(e, HandError::InvertedLimits { joint, .. } if joint == "j"),
        ),
        (
            "NaN limit",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/><limit lower="nan" upper="1" effort="1" velocity="1"/></joint>"#,
            ),
            |e| matches!(e, HandError::NonFinite { field: "limit", .. }),
        ),
        (
            "NaN origin",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><origin xyz="0 NaN 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            ),
            |e| {
                matches!(
                    e,
                    HandError::NonFinite {
                        field: "origin xyz",
                        ..
                    }
                )
            },
        ),
        (
            "zero axis",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            ),
            |e| matches!(e, HandError::ZeroAxis { joint } if joint == "j"),
        ),
        (
            "floating joint inside a finger",
            robot(&format!(
                r#"<link name="p"/><link name="a"/><link name="b_tip"/><link name="c"/><link name="d_tip"/>
            <joint name="f" type="floating"><parent link="p"/><child link="a"/></joint>
            {OK_JOINT}
            <joint name="k" type="revolute"><parent link="p"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="kt" type="fixed"><parent link="c"/><child link="d_tip"/></joint>"#
            )),
            |e| matches!(e, HandError::FloatingJointInsideHand { joint, kind } if joint == "f" && kind == "floating"),
        ),
        (
            "planar joint inside a finger",
            robot(
                r#"<link name="p"/><link name="a"/><link name="a_tip"/><link name="c"/><link name="c_tip"/>
            <joint name="j1" type="revolute"><parent link="p"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="pl" type="planar"><parent link="a"/><child link="a_tip"/><axis xyz="0 0 1"/></joint>
            <joint name="j2" type="revolute"><parent link="p"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="j3" type="fixed"><parent link="c"/><child link="c_tip"/></joint>"#,
            ),
            |e| matches!(e, HandError::FloatingJointInsideHand { kind, .. } if kind == "planar"),
        ),
        (
            "revolute joint without limits (urdfdom's bad_revolute_no_limits)",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/></joint>"#,
            ),
            |e| matches!(e, HandError::MissingLimit { joint, kind } if joint == "j" && kind == "revolute"),
        ),
        (
            "prismatic joint without limits (urdfdom's bad_prismatic_no_limits)",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="prismatic"><parent link="a"/><child link="b_tip"/><axis xyz="1 0 0"/></joint>"#,
            ),
            |e| matches!(e, HandError::MissingLimit { kind, .. } if kind == "prismatic"),
        ),
        (
            "mimic multiplier 1e308",
            robot(
                r#"<link name="a"/><link name="b"/><link name="c_tip"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c_tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1" multiplier="1e308" offset="1e308"/></joint>"#,
            ),
            |e| matches!(e, HandError::MimicOutOfRange { joint, .. } if joint == "j2"),
        ),
        (
            "100 000 nested elements",
            format!(
                r#"<robot name="r">{}{}</robot>"#,
                "<a>".repeat(100_000),
                "</a>".repeat(100_000)
            ),
            |e| matches!(e, HandError::UrdfTooDeep { limit, .. } if *limit == hand_model::MAX_URDF_DEPTH),
        ),
        (
            "mimic of unknown joint",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="revolute"><parent link="a"/><child link="b_tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ghost"/></joint>"#,
            ),
            |e| matches!(e, HandError::MimicUnknownJoint { master, .. } if master == "ghost"),
        ),
        (
            "mimic cycle",
            robot(
                r#"<link name="a"/><link name="b"/><link name="c_tip"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j2"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c_tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>"#,
            ),
            |e| matches!(e, HandError::MimicCycle { .. }),
        ),
        (
            "no movable joints",
            robot(
                r#"<link name="a"/><link name="b_tip"/><joint name="j" type="fixed"><parent link="a"/><child link="b_tip"/></joint>"#,
            ),
            |e| matches!(e, HandError::NoFingers { .. }),
        ),
    ];
    assert!(cases.len() >= 10);
    for (what, urdf, ok) in cases {
        match parse(&urdf) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => assert!(ok(&e), "{what}: wrong error {e:?}"),
        }
    }
}

/// Real hand URDFs often hang from a floating (or planar) joint to the world: that joint is
/// read as the hand's fixed mounting, with a warning, and the hand loads as without it. A
/// mimic whose master's range maps outside its own limits loads with a warning.
#[test]
fn a_floating_mount_is_fixed_with_a_warning() {
    let dexmart =
        std::fs::read_to_string(repo_fixtures::bundled_hand("dexmart_like.urdf")).unwrap();
    let plain = parse(&dexmart).unwrap();
    let root = plain.links()[plain.root_link()].name.clone();
    for kind in ["floating", "planar"] {
        let mounted = dexmart.replacen(
            "</robot>",
            &format!(
                r#"<link name="world"/><joint name="mount" type="{kind}"><origin xyz="0.3 0 0.2"/><parent link="world"/><child link="{root}"/><axis xyz="0 0 1"/></joint></robot>"#
            ),
            1,
        );
        let hand = Hand::from_urdf_str(
            &mounted,
            &HandOptions {
                palm_link: Some(root.clone()),
                ..HandOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(hand.dof(), plain.dof(), "{kind}");
        assert_eq!(hand.fingers().len(), plain.fingers().len());
        assert!(
            hand.warnings().iter().any(|w| matches!(
                w,
                LoadWarning::FloatingMount { joint, kind: k } if joint == "mount" && k == kind
            )),
            "{kind}: {:?}",
            hand.warnings()
        );
        // The same fingertip poses in the palm frame.
        let q = plain.mid_configuration();
        for f in 0..hand.fingers().len() {
            let a = hand.fingertip_pose(f, &q).unwrap();
            let b = plain.fingertip_pose(f, &q).unwrap();
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        }
    }
    // A robot in the shape of urdfdom's full-feature test asset: one chain with every
    // movable type, plus a floating camera branch and a planar platform branch (with a
    // mimic) off the root. It loads: one finger, both side joints fixed with warnings.
    let full = r#"<robot name="full" version="1.0">
        <link name="base"/><link name="shoulder"/><link name="elbow"/><link name="wrist"/><link name="tool_tip"/>
        <link name="camera"/><link name="platform"/>
        <joint name="shoulder_joint" type="revolute"><parent link="base"/><child link="shoulder"/><origin xyz="0.2 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1.57" upper="1.57" effort="50" velocity="1"/><dynamics damping="1"/><calibration rising="0"/></joint>
        <joint name="elbow_joint" type="prismatic"><parent link="shoulder"/><child link="elbow"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1" effort="20" velocity="0.2"/></joint>
        <joint name="wrist_joint" type="continuous"><parent link="elbow"/><child link="wrist"/><axis xyz="1 0 0"/></joint>
        <joint name="tool_joint" type="fixed"><parent link="wrist"/><child link="tool_tip"/><origin xyz="0 0 0.05"/></joint>
        <joint name="camera_joint" type="floating"><parent link="base"/><child link="camera"/><origin xyz="-0.1 0 0.15"/></joint>
        <joint name="platform_joint" type="planar"><parent link="base"/><child link="platform"/><mimic joint="shoulder_joint" multiplier="0.5"/></joint>
        </robot>"#;
    let hand = parse(full).unwrap();
    assert_eq!(hand.fingers().len(), 1);
    assert_eq!(hand.dof(), 3);
    let floating: Vec<&str> = hand
        .warnings()
        .iter()
        .filter_map(|w| match w {
            LoadWarning::FloatingMount { joint, .. } => Some(joint.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(floating, ["camera_joint", "platform_joint"]);
    // urdfdom's minimal asset: two links joined by a floating joint. Not refused for the
    // floating joint any more; a hand needs a movable joint, and the error says so.
    let basic = r#"<robot name="robot" version="1.0"><link name="link1"/><link name="link2"/>
        <joint name="joint1" type="floating"><parent link="link1"/><child link="link2"/></joint></robot>"#;
    assert!(matches!(parse(basic), Err(HandError::NoFingers { .. })));

    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c_tip"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c_tip"/><axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="1" velocity="1"/><mimic joint="j1" multiplier="2"/></joint></robot>"#;
    let hand = parse(urdf).unwrap();
    assert!(
        hand.warnings().iter().any(|w| matches!(
            w,
            LoadWarning::MimicBeyondLimits { joint, mapped, .. } if joint == "j2" && (mapped.1 - 2.0).abs() < 1e-12
        )),
        "{:?}",
        hand.warnings()
    );
}

/// Given fingertip links must be distinct ends of chains: the same link twice, or one tip
/// on another's chain, is an error naming both.
#[test]
fn overlapping_tip_links_are_refused() {
    let dexmart =
        std::fs::read_to_string(repo_fixtures::bundled_hand("dexmart_like.urdf")).unwrap();
    let plain = parse(&dexmart).unwrap();
    let tip = |f: usize| {
        plain.links()[*plain.fingers()[f].links.last().unwrap()]
            .name
            .clone()
    };
    let parent_of_tip = |f: usize| {
        let links = &plain.fingers()[f].links;
        plain.links()[links[links.len() - 2]].name.clone()
    };
    for (tips, want) in [
        (vec![tip(0), tip(0)], (tip(0), tip(0))),
        (vec![tip(1), parent_of_tip(1)], (parent_of_tip(1), tip(1))),
    ] {
        let e = Hand::from_urdf_str(
            &dexmart,
            &HandOptions {
                tip_links: Some(tips.clone()),
                ..HandOptions::default()
            },
        )
        .unwrap_err();
        match e {
            HandError::TipLinksOverlap { first, second, .. } => {
                let mut got = [first, second];
                got.sort();
                let mut want = [want.0.clone(), want.1.clone()];
                want.sort();
                assert_eq!(got, want, "{tips:?}");
            }
            other => panic!("{tips:?}: {other:?}"),
        }
    }
}

/// A URDF over the size limit is refused before it is parsed.
#[test]
fn a_huge_urdf_is_refused_by_size() {
    let big = format!(
        r#"<robot name="r"><link name="a"/>{}</robot>"#,
        " ".repeat(hand_model::MAX_URDF_BYTES)
    );
    assert!(matches!(
        parse(&big),
        Err(HandError::UrdfTooLarge { limit, .. }) if limit == hand_model::MAX_URDF_BYTES
    ));
}

#[test]
fn bad_options_and_files_give_the_right_error() {
    let urdf = format!(r#"<robot name="r"><link name="a"/><link name="b_tip"/>{OK_JOINT}</robot>"#);
    let opts = HandOptions {
        tip_links: Some(vec!["nope".into()]),
        ..Default::default()
    };
    assert!(
        matches!(Hand::from_urdf_str(&urdf, &opts), Err(HandError::TipLinkMissing { link }) if link == "nope")
    );
    let opts = HandOptions {
        palm_link: Some("nope".into()),
        ..Default::default()
    };
    assert!(matches!(
        Hand::from_urdf_str(&urdf, &opts),
        Err(HandError::PalmLinkMissing { .. })
    ));
    let opts = HandOptions {
        palm_link: Some("b_tip".into()),
        tip_links: Some(vec!["a".into()]),
        ..Default::default()
    };
    assert!(matches!(
        Hand::from_urdf_str(&urdf, &opts),
        Err(HandError::TipNotBelowPalm { .. })
    ));
    assert!(matches!(
        Hand::from_urdf_file("/no/such/file.urdf", &HandOptions::default()),
        Err(HandError::Io { .. })
    ));
}

#[test]
fn collision_meshes_resolve_through_the_package_map_or_warn() {
    let dir = std::env::temp_dir().join(format!("hand_model_mesh_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // A unit tetrahedron as OBJ.
    std::fs::write(
        dir.join("meshes/tet.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
    )
    .unwrap();
    let urdf = |file: &str| {
        format!(
            r#"<robot name="r"><link name="a"><collision><geometry><mesh filename="{file}" scale="0.1 0.1 0.1"/></geometry></collision></link>
            <link name="b_tip"/>{OK_JOINT}</robot>"#
        )
    };
    let mut packages = HashMap::new();
    packages.insert("my_hand".to_string(), dir.clone());
    let opts = HandOptions {
        packages,
        ..Default::default()
    };
    let hand = Hand::from_urdf_str(&urdf("package://my_hand/meshes/tet.obj"), &opts).unwrap();
    assert!(hand.warnings().is_empty());
    let shapes = &hand.links()[0].collision;
    assert_eq!(shapes.len(), 1);
    let aabb = shapes[0].shape.compute_local_aabb();
    assert!((aabb.maxs.x - 0.1).abs() < 1e-6 && aabb.mins.x.abs() < 1e-6);
    // Relative to base_dir.
    let opts = HandOptions {
        base_dir: Some(dir.clone()),
        ..Default::default()
    };
    assert!(
        Hand::from_urdf_str(&urdf("meshes/tet.obj"), &opts)
            .unwrap()
            .warnings()
            .is_empty()
    );
    // Missing: a warning, the link has no shape, loading succeeds.
    let hand = Hand::from_urdf_str(
        &urdf("package://other/meshes/tet.obj"),
        &HandOptions::default(),
    )
    .unwrap();
    assert!(matches!(&hand.warnings()[0], LoadWarning::MissingMesh { link, .. } if link == "a"));
    assert!(hand.links()[0].collision.is_empty());
    // Unparsable: a warning too.
    std::fs::write(dir.join("meshes/bad.stl"), "garbage").unwrap();
    let opts = HandOptions {
        base_dir: Some(dir.clone()),
        ..Default::default()
    };
    let hand = Hand::from_urdf_str(&urdf("meshes/bad.stl"), &opts).unwrap();
    assert!(matches!(&hand.warnings()[0], LoadWarning::BadMesh { .. }));
    // Meshes go through triangle-mesh's loader: texture and normal indices are not read
    // (huge ones overflowed tobj's index arithmetic in vision, a fuzz finding; hand-model's
    // own loader skipped this mesh as "texcoord index out of bounds"), so the hull loads; a
    // format it does not read is a warning that names the fix.
    std::fs::write(
        dir.join("meshes/huge_indices.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n\
         f 1/7000000000000000000/1 2/1/9000000000000000000 3//1\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
    )
    .unwrap();
    let hand = Hand::from_urdf_str(&urdf("meshes/huge_indices.obj"), &opts).unwrap();
    assert!(hand.warnings().is_empty(), "{:?}", hand.warnings());
    assert_eq!(hand.links()[0].collision.len(), 1);
    std::fs::write(
        dir.join("meshes/scan.ply"),
        "ply\nformat ascii 1.0\nend_header\n",
    )
    .unwrap();
    let hand = Hand::from_urdf_str(&urdf("meshes/scan.ply"), &opts).unwrap();
    match &hand.warnings()[0] {
        LoadWarning::BadMesh { message, .. } => {
            assert!(message.contains("convert"), "{message}");
        }
        other => panic!("expected BadMesh, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The fingertip linear velocity J_P q̇ equals the velocity of the tip point computed
        /// from the tip twist at any other point: [v_p; ω] shifted is consistent, i.e. the
        /// Jacobian transforms as a twist (translating the query point by r adds ω × r).
        #[test]
        fn jacobian_columns_are_twists(seed in 0u64..10_000, f in 0usize..5) {
            let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let q = random_q(&hand, &mut rng);
            let mut kin = FingertipKinematics::new(&hand);
            hand.fingertip_kinematics(&q, &mut kin).unwrap();
            let j = kin.jacobian(f);
            let finger = &hand.fingers()[f];
            let poses = hand.link_poses(&q).unwrap();
            for (k, &joint) in finger.joints.iter().enumerate() {
                // The joint's origin moves with zero velocity under its own joint: v(o_k) = v_tip + ω × (o_k − p) = 0.
                let jt = &hand.joints()[joint];
                let o = (poses[jt.parent] * jt.origin).translation.vector;
                let p = kin.tip_position(f).coords;
                let v = Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]);
                let w = Vector3::new(j[(3, k)], j[(4, k)], j[(5, k)]);
                prop_assert!((v + w.cross(&(o - p))).norm() < 1e-12);
                prop_assert!((w.norm() - 1.0).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn fingertip_jacobians_agree_with_the_k_crate() {
    // An independent implementation (openrr's `k`) on the same URDF.
    let path = repo_fixtures::bundled_hand("dexmart_like.urdf");
    let hand = load_bundled("dexmart_like.urdf");
    let chain = k::Chain::<f64>::from_urdf_file(&path).unwrap();
    let names = hand.joint_names();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut kin = FingertipKinematics::new(&hand);
    for _ in 0..10 {
        let q = random_q(&hand, &mut rng);
        let q_k: Vec<f64> = chain
            .iter_joints()
            .map(|j| q[names.iter().position(|n| *n == j.name).unwrap()])
            .collect();
        chain.set_joint_positions_unchecked(&q_k);
        hand.fingertip_kinematics(&q, &mut kin).unwrap();
        for (f, finger) in hand.fingers().iter().enumerate() {
            let tip_joint =
                &hand.joints()[hand.links()[finger.tip_link].parent_joint.unwrap()].name;
            let serial = k::SerialChain::from_end(chain.find(tip_joint).unwrap());
            let jk = k::jacobian(&serial);
            let tk = serial.end_transform();
            assert!((tk.translation.vector.x - kin.tip_position(f).x).abs() < 1e-12);
            assert_eq!(jk.ncols(), finger.chain_len());
            for r in 0..6 {
                for c in 0..finger.chain_len() {
                    assert!(
                        (jk[(r, c)] - kin.jacobian(f)[(r, c)]).abs() < 1e-12,
                        "{} [{r},{c}]",
                        finger.name
                    );
                }
            }
        }
    }
}

/// Each collision shape's boundary mesh has the shape's extent in its own frame: a box's
/// vertices at ± half its sides, a sphere's on its radius, a cylinder's and a capsule's
/// within their radius of the axis, and every triangle facing outward.
#[test]
fn collision_shapes_have_boundary_meshes_of_their_size() {
    use hand_model::ShapeSource;
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let mut checked = 0;
    for link in hand.links() {
        for shape in &link.collision {
            let (v, t) = shape.boundary_mesh().expect("every built shape has a mesh");
            assert!(!v.is_empty() && !t.is_empty());
            let centre = v.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / v.len() as f64;
            for tri in &t {
                let [a, b, c] = tri.map(|i| v[i as usize]);
                let outward = (b - a).cross(&(c - a)).dot(&(a.coords - centre));
                assert!(outward >= -1e-12, "{}: an inward triangle", link.name);
            }
            match &shape.source {
                ShapeSource::Box { size } => {
                    for k in 0..3 {
                        let far = v.iter().map(|p| p[k].abs()).fold(0.0, f64::max);
                        assert!((far - size[k] / 2.0).abs() < 1e-12, "{}", link.name);
                    }
                }
                ShapeSource::Sphere { radius } => {
                    for p in &v {
                        assert!((p.coords.norm() - radius).abs() < 1e-9, "{}", link.name);
                    }
                }
                ShapeSource::Cylinder { radius, .. } | ShapeSource::Capsule { radius, .. } => {
                    // parry's round shapes are along their frame's y.
                    let off_axis = v.iter().map(|p| p.x.hypot(p.z)).fold(0.0, f64::max);
                    assert!(off_axis <= radius + 1e-9, "{}", link.name);
                }
                _ => {}
            }
            checked += 1;
        }
    }
    assert!(checked > 10, "{checked} shapes");
}

/// `base_in_world` places the root link so that the palm link lands at the given palm pose,
/// for a hand whose palm is not its root as for one whose palm is.
#[test]
fn base_in_world_puts_the_palm_at_the_palm_pose() {
    use grasp_core::pose_from_xyz_rpy;
    let world_palm = pose_from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 1.6]);
    for (name, hand) in all_hands() {
        let q = hand.mid_configuration();
        let poses = hand.link_poses(&q).unwrap();
        let placed = hand.base_in_world(&poses, &world_palm) * poses[hand.palm_link()];
        assert!(
            (placed.translation.vector - world_palm.translation.vector).norm() < 1e-12,
            "{name}"
        );
        assert!(
            placed.rotation.angle_to(&world_palm.rotation) < 1e-12,
            "{name}"
        );
    }
}
