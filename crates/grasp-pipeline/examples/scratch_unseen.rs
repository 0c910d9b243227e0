//! Scratch: the unseen-objects benchmark.
use grasp_pipeline::*;
fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let hand = hand_model::Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &Default::default())
        .unwrap();
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let mut set = unseen_object_set(std::path::Path::new("fixtures/third_party")).unwrap();
    if let Ok(only) = std::env::var("ONLY") {
        set.retain(|(n, _)| n.contains(&only));
    }
    if std::env::var("DUMP").is_ok() {
        let reps: usize = std::env::var("REPS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1);
        for (n, m) in set.iter().flat_map(|x| std::iter::repeat_n(x, reps)) {
            let p = VisualGraspParams {
                fingers: 3,
                ..Default::default()
            };
            let m0z = m.bounds().0.z;
            let g = visual_grasp(m, m0z, &hand, &p).unwrap();
            println!(
                "{n}: {:?} contacts z {:?} palm z {:.3}",
                g.acceptance.checks,
                g.contacts
                    .iter()
                    .map(|c| (c.0.z * 1000.0).round())
                    .collect::<Vec<_>>(),
                g.palm_pose.translation.vector.z
            );
            if let Ok(t) = &g.trajectory {
                let n = t.positions.len();
                for (i, q) in t.positions.iter().enumerate() {
                    if i % (n / 8).max(1) != 0 && i + 1 != n {
                        continue;
                    }
                    let mut poses = hand.link_poses(q).unwrap();
                    let r = poses[hand.palm_link()].inverse();
                    for p in &mut poses {
                        *p = g.palm_pose * r * *p;
                    }
                    let mut low = vec![];
                    for (li, bounds) in hand.placed_bounds(&poses).into_iter().enumerate() {
                        let mut m = f64::INFINITY;
                        for b in bounds {
                            let (p, rad) = b.lowest_along(&grasp_core::Vector3::z());
                            m = m.min(p.z - rad);
                        }
                        let m = m - m0z;
                        if m < 0.0 {
                            low.push((li, (m * 1000.0).round()));
                        }
                    }
                    println!("  sample {i}/{n}: below {:?}", low);
                }
                let mut poses = hand.link_poses(&g.q).unwrap();
                let r = poses[hand.palm_link()].inverse();
                for p in &mut poses {
                    *p = g.palm_pose * r * *p;
                }
                let mut low = vec![];
                for (li, bounds) in hand.placed_bounds(&poses).into_iter().enumerate() {
                    let mut m = f64::INFINITY;
                    for b in bounds {
                        let (p, rad) = b.lowest_along(&grasp_core::Vector3::z());
                        m = m.min(p.z - rad);
                    }
                    let m = m - m0z;
                    if m < 0.0 {
                        low.push((li, (m * 1000.0).round()));
                    }
                }
                println!("  final q: below {:?}", low);
            }
        }
        return;
    }
    let res = unseen_objects_benchmark(&set, &hand, runs).unwrap();
    let mut all = vec![];
    for o in &res {
        let q: Vec<String> = o
            .parallel
            .iter()
            .map(|r| {
                format!(
                    "{:.3}{}",
                    r.q3,
                    match r.status {
                        Some(GraspStatus::Ok) => "",
                        Some(_) => "F",
                        None => "X",
                    }
                )
            })
            .collect();
        let reasons: Vec<&str> = o
            .parallel
            .iter()
            .map(|r| r.reason.as_str())
            .filter(|s| !s.is_empty())
            .collect();
        println!(
            "{:20} serial {:.3}{} par {}  ratios {:?} spread {:?} t_par {:.0} t_ser {:.0} | {} | {}",
            o.name,
            o.serial.q3,
            if o.serial.status == Some(GraspStatus::Ok) {
                ""
            } else {
                "F"
            },
            q.join(" "),
            o.ratios()
                .iter()
                .map(|r| format!("{r:.2}"))
                .collect::<Vec<_>>(),
            o.spread().map(|s| format!("{s:.2}")),
            o.parallel[0].total_ms,
            o.serial.total_ms,
            o.serial.reason.chars().take(80).collect::<String>(),
            reasons.join(";").chars().take(120).collect::<String>()
        );
        all.extend(o.ratios());
    }
    all.sort_by(f64::total_cmp);
    if !all.is_empty() {
        println!(
            "ratios n={} median {:.2} p10 {:.2} min {:.2}",
            all.len(),
            all[all.len() / 2],
            all[all.len() / 10],
            all[0]
        );
    }
}
#[allow(dead_code)]
fn dump() {}
