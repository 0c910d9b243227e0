//! The closed forms.

use approx::assert_relative_eq;
use grasp_core::{ContactModel, Point3, Vector3};
use grasp_quality::WrenchSpace;
use grasp_quality::{
    GraspGeometry, PlanarFrame, QualityWorkspace, WrenchSpaceNorm, epsilon_l1, ferrari_canny,
    ferrari_canny_full_hull, grasp_matrix, li_sastry_measures,
};

use crate::{disk_grasp, random_sphere_grasp, rng};

fn planar(contacts: &[grasp_core::Contact]) -> GraspGeometry {
    GraspGeometry::new(
        contacts,
        Point3::origin(),
        None,
        None,
        Some(PlanarFrame::new(Vector3::z()).unwrap()),
    )
    .unwrap()
}

#[test]
fn radial_frictionless_disk_grasp_cannot_resist_torque() {
    let c = disk_grasp(0.0, ContactModel::Frictionless);
    let g = planar(&c);
    let m = li_sastry_measures(&c, &g, None, &mut QualityWorkspace::new()).unwrap();
    assert_eq!(m.q1_min_singular_value, 0.0);
    assert_eq!(m.q2_ellipsoid_volume, 0.0);
    // The torque row of G is identically zero.
    let gm = grasp_matrix(&c, &g, None).unwrap();
    assert!(gm.row(2).norm() < 1e-15);
}

/// Normals tilted by α: columns [−n_i; −sin α] with Σ n_i n_iᵀ = 3/2 I and Σ n_i = 0, so
/// G Gᵀ = diag(3/2, 3/2, 3 sin²α): Q1 = min(√(3/2), √3 |sin α|), Q2 = (3/2)·√3·|sin α|.
#[test]
fn tilted_frictionless_disk_grasp_closed_form() {
    for alpha in [0.1f64, std::f64::consts::FRAC_PI_6, 0.9, 1.2] {
        let c = disk_grasp(alpha, ContactModel::Frictionless);
        let g = planar(&c);
        let m = li_sastry_measures(&c, &g, None, &mut QualityWorkspace::new()).unwrap();
        let s = alpha.sin().abs();
        assert_relative_eq!(
            m.q1_min_singular_value,
            1.5f64.sqrt().min(3f64.sqrt() * s),
            max_relative = 1e-10
        );
        assert_relative_eq!(
            m.q2_ellipsoid_volume,
            1.5 * 3f64.sqrt() * s,
            max_relative = 1e-12
        );
    }
}

/// Three hard fingers at 120° with μ = 0.5, radial normals, unit circle: the six edge
/// wrenches are (−r ± μ t, ±μ); the nearest facets of their hull are the planes τ = ±μ·c
/// with ε = 0.5 (the value).
#[test]
fn planar_hard_finger_disk_grasp_epsilon_is_half() {
    let c = disk_grasp(0.0, ContactModel::HardFinger { friction: 0.5 });
    let g = planar(&c);
    let mut ws = QualityWorkspace::new();
    let e = epsilon_l1(&c, &g, None, 8, &mut ws).unwrap();
    assert_relative_eq!(e, 0.5, max_relative = 1e-10);
}

#[test]
fn frictionless_3d_grasps_with_fewer_than_seven_contacts_have_zero_epsilon() {
    let mut r = rng(7);
    let mut ws = QualityWorkspace::new();
    for n in 1..7 {
        for _ in 0..20 {
            let c = random_sphere_grasp(&mut r, n, ContactModel::Frictionless);
            let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
            let q = ferrari_canny(&c, &g, &WrenchSpace::default(), &mut ws).unwrap();
            assert_eq!(q.epsilon, 0.0, "{n} contacts");
            assert_eq!(q.gws_volume, None);
            let full = ferrari_canny_full_hull(&c, &g, &WrenchSpace::default(), &mut ws);
            let full = full.unwrap();
            assert_eq!((full.epsilon, full.gws_volume), (0.0, Some(0.0)));
        }
    }
    // Seven or more frictionless contacts can be force closure: among random 7- to
    // 12-contact grasps with tilted normals some have ε > 0, and the LP agrees on each.
    let mut found = 0;
    for k in 0..300 {
        let c = random_sphere_grasp(&mut r, 7 + k % 6, ContactModel::Frictionless);
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
        let e = epsilon_l1(&c, &g, None, 8, &mut ws).unwrap();
        let fc = grasp_quality::force_closure(&c, &g, None, 8, &mut ws).unwrap();
        assert_eq!(fc.force_closure, e > 0.0);
        found += usize::from(e > 0.0);
    }
    assert!(found > 5, "only {found} force-closure frictionless grasps");
}

/// The L∞ GWS contains the L1 GWS, so its epsilon is at least as large; for one contact
/// per direction they coincide on symmetric grasps only up to that inclusion.
#[test]
fn linf_epsilon_dominates_l1_and_volume_matches_planar_hull() {
    let c = disk_grasp(0.0, ContactModel::HardFinger { friction: 0.5 });
    let g = planar(&c);
    let mut ws = QualityWorkspace::new();
    let linf = WrenchSpace {
        norm: WrenchSpaceNorm::LInf,
        ..WrenchSpace::default()
    };
    let l1 = ferrari_canny_full_hull(&c, &g, &WrenchSpace::default(), &mut ws).unwrap();
    let li = ferrari_canny_full_hull(&c, &g, &linf, &mut ws).unwrap();
    assert!(li.epsilon >= l1.epsilon - 1e-12);
    assert!(li.gws_volume.unwrap() > l1.gws_volume.unwrap());
    let l1_fast = ferrari_canny(&c, &g, &WrenchSpace::default(), &mut ws).unwrap();
    let li_fast = ferrari_canny(&c, &g, &linf, &mut ws).unwrap();
    assert!((l1_fast.epsilon - l1.epsilon).abs() < 1e-12);
    assert!((li_fast.epsilon - li.epsilon).abs() < 1e-12);
    // L1 hull volume by an independent decomposition: the hull of the 6 points
    // (−r_i ± μ t_i, ±μ) is an antiprism-like solid; compare with a Monte-Carlo-free
    // formula: split into the two triangles τ = ±μ and the band between them.
    // Its volume = h/6 (A_top + A_bot + 4 A_mid) (prismatoid formula, exact for this
    // solid since its cross-sections are quadratic in τ), with h = 2μ.
    let mu: f64 = 0.5;
    let top: Vec<[f64; 2]> = (0..3)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 3.0;
            let (s, co) = a.sin_cos();
            // −r + μ t with t = (−s, co)
            [-co - mu * s, -s + mu * co]
        })
        .collect();
    let bot: Vec<[f64; 2]> = (0..3)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 3.0;
            let (s, co) = a.sin_cos();
            [-co + mu * s, -s - mu * co]
        })
        .collect();
    let area = |p: &[[f64; 2]]| {
        let n = p.len();
        (0..n)
            .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
            .sum::<f64>()
            .abs()
            / 2.0
    };
    // Mid-section at τ = 0: the hexagon of midpoints of every top/bottom pairing that
    // forms a hull edge = convex hull of (top ⊕ bot)/2.
    let mut mids: Vec<[f64; 2]> = Vec::new();
    for a in &top {
        for b in &bot {
            mids.push([(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]);
        }
    }
    let hull2 = convex_hull_2d(&mids);
    let v = 2.0 * mu / 6.0 * (area(&top) + area(&bot) + 4.0 * area(&hull2));
    assert_relative_eq!(l1.gws_volume.unwrap(), v, max_relative = 1e-10);
}

/// Andrew's monotone chain (test helper).
fn convex_hull_2d(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = pts.to_vec();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 1e-15 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Hard-finger Q1/Q2 on the same disk: G has the radial and tangential columns; with unit
/// radius and scale 1, G Gᵀ = diag(3, 3, 3) (Σ r rᵀ + Σ t tᵀ = 3 I₂, torque row from the
/// tangents is 1 per contact): Q1 = √3, Q2 = 3√3.
#[test]
fn planar_hard_finger_disk_singular_values() {
    let c = disk_grasp(0.0, ContactModel::HardFinger { friction: 0.5 });
    let g = planar(&c);
    let m = li_sastry_measures(&c, &g, None, &mut QualityWorkspace::new()).unwrap();
    assert_relative_eq!(m.q1_min_singular_value, 3f64.sqrt(), max_relative = 1e-10);
    assert_relative_eq!(
        m.q2_ellipsoid_volume,
        3.0 * 3f64.sqrt(),
        max_relative = 1e-12
    );
}

/// Q1 (Laguerre iteration on the tridiagonal form of `G Gᵀ`) and Q2 (the `L D Lᵀ` pivots) against
/// nalgebra's SVD of G on 2000 seeded random grasps (3-D and planar, 2 to 6 contacts, all
/// three models), and on the octahedral frictionless grasp whose `G Gᵀ` has repeated
/// eigenvalues: σ_min and ∏σ agree to 1e-9 relative to σ_max (resp. ∏σ).
#[test]
fn q1_q2_match_the_svd_of_the_grasp_matrix() {
    use rand::Rng;
    let mut r = rng(99);
    let mut ws = QualityWorkspace::new();
    let check = |c: &[grasp_core::Contact], g: &GraspGeometry, ws: &mut QualityWorkspace| {
        let m = li_sastry_measures(c, g, None, ws).unwrap();
        let d = g.dim();
        let cols = ws.wrenches();
        let gm = nalgebra::DMatrix::from_fn(d, cols.len(), |i, j| cols[j][i]);
        let sv = gm.singular_values();
        let smax = sv.max();
        let smin = if cols.len() >= d { sv.min() } else { 0.0 };
        if smin > 1e-6 * smax {
            assert!(
                (m.q1_min_singular_value - smin).abs() <= 1e-9 * smax,
                "Q1 {} vs SVD {smin}",
                m.q1_min_singular_value
            );
            let prod: f64 = sv.iter().product();
            assert!(
                (m.q2_ellipsoid_volume - prod).abs() <= 1e-9 * prod,
                "Q2 {} vs {prod}",
                m.q2_ellipsoid_volume
            );
            true
        } else {
            if smin < 1e-9 * smax {
                assert_eq!(m.q1_min_singular_value, 0.0);
            }
            false
        }
    };
    // The three contact models in turn.
    let model_for = |k: usize, mu: f64| match k % 3 {
        0 => ContactModel::Frictionless,
        1 => ContactModel::HardFinger { friction: mu },
        _ => ContactModel::SoftFinger {
            friction: mu,
            torsional: 0.3,
        },
    };
    let mut compared = 0;
    for k in 0..2000 {
        let model = model_for(k, r.random_range(0.1..1.0));
        let n = r.random_range(2..=6);
        let c = random_sphere_grasp(&mut r, n, model);
        let plane = (k % 4 == 0).then(|| PlanarFrame::new(Vector3::z()).unwrap());
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, plane).unwrap();
        compared += usize::from(check(&c, &g, &mut ws));
    }
    assert!(compared > 800, "only {compared} full-rank grasps compared");
    // Contacts anywhere in a ball with normals in any direction (not radial: p × n ≠ 0,
    // so G Gᵀ couples forces and torques in every entry).
    let mut compared = 0;
    for k in 0..2000 {
        let model = model_for(k, r.random_range(0.1..1.0));
        let n = r.random_range(2..=7);
        let c: Vec<_> = (0..n)
            .map(|_| {
                let p: [f64; 3] = std::array::from_fn(|_| r.random_range(-0.08..0.08));
                let nrm: [f64; 3] = std::array::from_fn(|_| r.random_range(-1.0..1.0));
                crate::contact(p, nrm, model)
            })
            .collect();
        let plane = (k % 4 == 0).then(|| PlanarFrame::new(Vector3::z()).unwrap());
        let g = GraspGeometry::new(&c, Point3::new(0.01, -0.02, 0.005), None, None, plane).unwrap();
        compared += usize::from(check(&c, &g, &mut ws));
    }
    assert!(
        compared > 800,
        "only {compared} full-rank general grasps compared"
    );
    // Octahedron: six frictionless contacts with tilted normals (repeated eigenvalues).
    let mut c = Vec::new();
    for k in 0..3 {
        for s in [1.0, -1.0] {
            let mut p = [0.0; 3];
            p[k] = s;
            let mut n = p;
            n[(k + 1) % 3] = 0.3 * s;
            c.push(crate::contact(p, n, ContactModel::Frictionless));
        }
    }
    let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
    assert!(check(&c, &g, &mut ws));
    let m = li_sastry_measures(&c, &g, None, &mut ws).unwrap();
    assert!(m.q1_min_singular_value > 0.1, "{m:?}");
}
