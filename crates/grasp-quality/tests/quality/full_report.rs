//! Every valid request gets a full report: thousands of random grasps over every contact
//! model, planar and 3-D, with degenerate and near-degenerate layouts (coplanar contacts,
//! repeated normals, a contact at the centre, collinear contacts, box faces, far centres,
//! few contacts), through the single-request path, the JSON Lines batch and the slice batch.
//! Force closure agrees with Q3 > 0 in every report and in [`force_closure`], and the LP of
//! [`force_closure_lp`] agrees with the hull within the documented bounds of
//! [`grasp_quality::closure_agreement`] (which allow for the LP's residual).

use grasp_quality::{
    ContactSpec, QualityRequest, QualityWorkspace, closure_agreement, evaluate_batch,
    evaluate_requests, force_closure, force_closure_lp,
};
use proptest::prelude::*;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::{random_unit, rng};

/// The layouts drawn by [`request`].
const LAYOUTS: usize = 9;

fn unit(r: &mut ChaCha8Rng) -> [f64; 3] {
    let v = random_unit(r);
    [v.x, v.y, v.z]
}

fn scaled(v: [f64; 3], s: f64) -> [f64; 3] {
    [v[0] * s, v[1] * s, v[2] * s]
}

fn jitter(v: [f64; 3], r: &mut ChaCha8Rng, size: f64) -> [f64; 3] {
    let d = unit(r);
    [v[0] + d[0] * size, v[1] + d[1] * size, v[2] + d[2] * size]
}

/// A random valid request of layout `layout` with `n` contacts, deterministic in `seed`.
/// Degenerate layouts are drawn exactly and, half of the time, perturbed by 1e-12 … 1e-6 m
/// (near-degenerate).
pub fn request(layout: usize, n: usize, model: usize, planar: bool, seed: u64) -> QualityRequest {
    let mut r = rng(seed);
    let radius = 10f64.powf(r.random_range(-2.0..-0.5));
    let mut contacts: Vec<ContactSpec> = Vec::with_capacity(n);
    let axis_normals = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let shared_normal = unit(&mut r);
    let line = unit(&mut r);
    for i in 0..n {
        let (position, normal) = match layout {
            // On a sphere, normals noisy.
            0 => {
                let p = unit(&mut r);
                (scaled(p, radius), jitter(p, &mut r, 0.4))
            }
            // On the faces of a box (the shape of the reported failure): axis normals.
            1 => {
                let half = [radius, radius * 0.8, radius * 0.6];
                let face = r.random_range(0..6);
                let nrm = axis_normals[face];
                let mut p = [0.0; 3];
                for k in 0..3 {
                    p[k] = if nrm[k] != 0.0 {
                        nrm[k] * half[k]
                    } else {
                        r.random_range(-half[k]..half[k])
                    };
                }
                (p, nrm)
            }
            // Coplanar contacts (z = 0), normals in the plane.
            2 => {
                let a = r.random_range(0.0..std::f64::consts::TAU);
                let p = [radius * a.cos(), radius * a.sin(), 0.0];
                let b = a + r.random_range(-0.6..0.6);
                (p, [b.cos(), b.sin(), 0.0])
            }
            // Coplanar contacts, normals anywhere.
            3 => {
                let a = r.random_range(0.0..std::f64::consts::TAU);
                (
                    [radius * a.cos(), radius * a.sin(), 0.0],
                    jitter([a.cos(), a.sin(), 0.0], &mut r, 0.8),
                )
            }
            // Every normal the same.
            4 => (scaled(unit(&mut r), radius), shared_normal),
            // One contact at the centre, the others on a sphere.
            5 => {
                if i == 0 {
                    ([0.0; 3], unit(&mut r))
                } else {
                    let p = unit(&mut r);
                    (scaled(p, radius), p)
                }
            }
            // Collinear contacts along one line through the centre, opposed normals.
            6 => {
                let s = radius * (i as f64 + 1.0) / n as f64 * if i % 2 == 0 { 1.0 } else { -1.0 };
                let nrm = if i % 2 == 0 { line } else { scaled(line, -1.0) };
                (scaled(line, s), jitter(nrm, &mut r, 0.3))
            }
            // Antipodal pairs.
            7 => {
                let p = if i % 2 == 0 {
                    unit(&mut r)
                } else {
                    scaled(contacts[i - 1].position.map(|x| x / radius), -1.0)
                };
                (scaled(p, radius), p)
            }
            // Contacts in a tiny cluster far from each other's scale (1e-6 … 1e-3 apart).
            _ => {
                let spread = 10f64.powf(r.random_range(-6.0..-3.0));
                let p = jitter([radius, 0.0, 0.0], &mut r, spread);
                (p, jitter([1.0, 0.0, 0.0], &mut r, 0.5))
            }
        };
        contacts.push(ContactSpec { position, normal });
    }
    if layout != 0 && r.random_bool(0.5) {
        let size = 10f64.powf(r.random_range(-12.0..-6.0));
        for c in &mut contacts {
            c.position = jitter(c.position, &mut r, size);
            c.normal = jitter(c.normal, &mut r, size);
        }
    }
    let contact_model = ["frictionless", "hard_finger", "soft_finger"][model].to_string();
    let friction = if r.random_bool(0.1) {
        0.0
    } else {
        r.random_range(0.01..1.5)
    };
    let center = match r.random_range(0..4) {
        0 => [0.0; 3],
        1 => scaled(unit(&mut r), radius * r.random_range(0.0..0.5)),
        2 => scaled(unit(&mut r), radius * r.random_range(0.5..20.0)),
        _ => contacts[0].position,
    };
    let plane_normal = if r.random_bool(0.5) {
        [0.0, 0.0, 1.0]
    } else {
        unit(&mut r)
    };
    QualityRequest {
        contacts,
        contact_model,
        friction,
        torsional_friction: r.random_range(0.0..0.02),
        cone_edges: r.random_range(3..13),
        center,
        object_radius: r
            .random_bool(0.3)
            .then(|| radius * r.random_range(0.5..2.0)),
        torque_scale: None,
        planar,
        plane_normal,
        linf: false,
    }
}

/// Whether a request is one the contract accepts (the input errors it documents: duplicate
/// contacts, a planar normal perpendicular to the plane).
fn valid(req: &QualityRequest) -> bool {
    req.validate().is_ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    /// Every valid request is answered with a report; force closure equals Q3 > 0; the
    /// stand-alone LP decision agrees with the hull within the stated bounds.
    #[test]
    fn every_valid_request_gets_a_full_report(
        layout in 0..LAYOUTS,
        n in 1usize..=7,
        model in 0usize..3,
        planar in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let req = request(layout, n, model, planar, seed);
        prop_assume!(valid(&req));
        let mut ws = QualityWorkspace::new();
        let report = req.evaluate(&mut ws);
        prop_assert!(report.is_ok(), "{}: {:?}", serde_json::to_string(&req).unwrap(), report);
        let report = report.unwrap();
        prop_assert_eq!(report.force_closure, report.q3_epsilon > 0.0);
        for v in [report.q1_min_singular_value, report.q2_ellipsoid_volume, report.q3_epsilon, report.gws_volume] {
            prop_assert!(v.is_finite() && v >= 0.0, "{:?}", report);
        }
        let v = req.validate().unwrap();
        let fc = force_closure_lp(&v.contacts, &v.geometry, None, v.cone_edges, &mut ws);
        prop_assert!(fc.is_ok(), "{}: {:?}", serde_json::to_string(&req).unwrap(), fc);
        let fc = fc.unwrap();
        let agreement = closure_agreement(&v, &fc, &mut ws).unwrap();
        prop_assert!(agreement.agrees, "{}: {:?} {:?}", serde_json::to_string(&req).unwrap(), fc, agreement);
        // The exact decision is the report's; the LP's equals it wherever its residual
        // cannot explain a difference (the bounds above).
        let exact = force_closure(&v.contacts, &v.geometry, None, v.cone_edges, &mut ws).unwrap();
        prop_assert_eq!(exact.force_closure, report.force_closure, "{:?}", exact);
        if fc.force_closure != report.force_closure {
            prop_assert!(
                !report.force_closure && fc.margin.unwrap() <= agreement.margin_upper_bound + grasp_quality::CLOSURE_AGREEMENT_SLACK,
                "{:?} {:?}", fc, agreement
            );
        }
    }
}

/// The request of the failure report (four frictionless 3-D contacts on a box): a report
/// saying "not force closure", not a solver error.
#[test]
fn four_frictionless_contacts_on_a_box_are_not_force_closure() {
    let text = r#"{"contacts": [{"position": [0.04, 0.033924060769987274, -0.010768673532180913], "normal": [1.0, 0.0, 0.0]}, {"position": [0.00885827749153351, 0.004346670603608774, -0.030000000000000002], "normal": [0.0, 0.0, -1.0]}, {"position": [0.04, -0.009799451408631388, 0.013293612259655578], "normal": [1.0, 0.0, 0.0]}, {"position": [-0.04, -0.010004766245782042, -0.006621335871055662], "normal": [-1.0, 0.0, 0.0]}], "center": [0.0, 0.0, 0.0], "object_radius": 0.08, "contact_model": "frictionless"}"#;
    let req = QualityRequest::from_json(text).unwrap();
    let mut ws = QualityWorkspace::new();
    let report = req.evaluate(&mut ws).unwrap();
    assert!(!report.force_closure);
    assert_eq!(report.q3_epsilon, 0.0);
    let v = req.validate().unwrap();
    let fc = force_closure(&v.contacts, &v.geometry, None, v.cone_edges, &mut ws).unwrap();
    assert!(!fc.force_closure);
    assert_eq!(
        fc.decided_by,
        grasp_quality::ClosureDecision::TooFewWrenches
    );
}

/// The JSON Lines batch and the slice batch answer the same random requests (valid and
/// invalid mixed) with the same reports, in input order, one line each, no solver error.
#[test]
fn both_batch_paths_answer_every_valid_request() {
    let mut reqs = Vec::new();
    let mut r = rng(24);
    while reqs.len() < 1500 {
        let req = request(
            r.random_range(0..LAYOUTS),
            r.random_range(1..8),
            r.random_range(0..3),
            r.random_bool(0.5),
            r.random(),
        );
        reqs.push(req);
    }
    let input: String = reqs
        .iter()
        .map(|q| serde_json::to_string(q).unwrap() + "\n")
        .collect();
    let mut out = Vec::new();
    let summary = evaluate_batch(input.as_bytes(), &mut out).unwrap();
    let lines: Vec<&str> = std::str::from_utf8(&out).unwrap().lines().collect();
    assert_eq!(lines.len(), reqs.len());
    let slice = evaluate_requests(&reqs);
    assert_eq!(slice.len(), reqs.len());
    let mut ws = QualityWorkspace::new();
    let mut valid_count = 0;
    for ((req, line), from_slice) in reqs.iter().zip(&lines).zip(&slice) {
        let single = req.evaluate(&mut ws);
        if valid(req) {
            valid_count += 1;
            let single = single.unwrap();
            let parsed: grasp_quality::QualityReport =
                serde_json::from_str(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            assert_eq!(parsed, single);
            assert_eq!(from_slice.as_ref().unwrap(), &single);
        } else {
            assert!(line.contains("\"error\""), "{line}");
            assert!(from_slice.is_err());
        }
    }
    assert_eq!(summary.ok, valid_count);
    assert!(valid_count > 1200, "{valid_count} valid of {}", reqs.len());
}
