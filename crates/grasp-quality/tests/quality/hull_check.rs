//! Q3 from the hull's facets against independent methods: the LP ray distance along the
//! nearest facet normal equals ε, and along random directions is ≥ ε; the support
//! function in the nearest facet's normal equals ε; the pruned nearest-facet search of
//! `ferrari_canny` equals the full hull's minimum facet distance.

use grasp_core::Vector3;
use grasp_core::{ContactModel, Point3};
use grasp_quality::WrenchSpace;
use grasp_quality::{
    ConvexHull, GraspGeometry, HullStatus, MAX_DIM, PlanarFrame, QualityWorkspace, WrenchSpaceNorm,
    ferrari_canny, ferrari_canny_full_hull, primitive_wrenches, ray_exit_distance,
};
use rand::Rng;

use crate::{random_sphere_grasp, random_unit, rng};

#[test]
fn epsilon_equals_lp_ray_distance_along_nearest_facet_normal() {
    let mut r = rng(11);
    let mut ws = QualityWorkspace::new();
    let mut checked = 0;
    for _ in 0..200 {
        let c = random_sphere_grasp(&mut r, 4, ContactModel::HardFinger { friction: 0.7 });
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
        let q = ferrari_canny(&c, &g, &WrenchSpace::default(), &mut ws).unwrap();
        if q.epsilon == 0.0 {
            continue;
        }
        checked += 1;
        let pts = ws.wrenches().to_vec();
        let u = &q.nearest_facet_normal[..6];
        // Support function h(u) = max_j u·w_j equals ε (the facet's hyperplane supports).
        let h = pts
            .iter()
            .map(|w| (0..6).map(|k| w[k] * u[k]).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (h - q.epsilon).abs() < 1e-12,
            "support {h} vs ε {}",
            q.epsilon
        );
        let t = ray_exit_distance(6, &pts, u).unwrap().unwrap();
        assert!((t - q.epsilon).abs() < 1e-9, "ray {t} vs ε {}", q.epsilon);
        for _ in 0..3 {
            let v: Vec<f64> = {
                let a = random_unit(&mut r);
                let b = random_unit(&mut r);
                let raw = [a.x, a.y, a.z, b.x, b.y, b.z];
                let n = raw.iter().map(|x| x * x).sum::<f64>().sqrt();
                raw.iter().map(|x| x / n).collect()
            };
            let t = ray_exit_distance(6, &pts, &v).unwrap().unwrap();
            assert!(t >= q.epsilon - 1e-9, "ray {t} < ε {}", q.epsilon);
            // Support in v is also ≥ ε (ball of radius ε inside the hull).
            let h = pts
                .iter()
                .map(|w| (0..6).map(|k| w[k] * v[k]).sum::<f64>())
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(h >= q.epsilon - 1e-12);
        }
    }
    assert!(checked > 20, "only {checked} force-closure grasps");
}

/// Every input point is inside or on every facet, and every facet has ≥ its vertices on it.
#[test]
fn hull_contains_every_primitive_wrench() {
    let mut r = rng(5);
    let mut hull = ConvexHull::new();
    let mut pts: Vec<[f64; MAX_DIM]> = Vec::new();
    for _ in 0..50 {
        let c = random_sphere_grasp(&mut r, 5, ContactModel::HardFinger { friction: 0.5 });
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, None).unwrap();
        primitive_wrenches(&c, &g, None, 8, &mut pts).unwrap();
        assert_eq!(hull.compute(6, &pts).unwrap(), HullStatus::FullDimensional);
        for f in hull.facets() {
            for p in &pts {
                let d: f64 = (0..6).map(|k| f.normal[k] * p[k]).sum::<f64>() - f.offset;
                assert!(d < 1e-9, "point outside facet by {d}");
            }
            for &v in f.vertices {
                let p = hull.point(v);
                let d: f64 = (0..6).map(|k| f.normal[k] * p[k]).sum::<f64>() - f.offset;
                assert!(d.abs() < 1e-9);
            }
        }
    }
}

/// The pruned search of `ferrari_canny` against the full hull (`ferrari_canny_full_hull`)
/// on 3000 seeded random grasps — 3 to 6 hard or soft fingers, μ ∈ [0.1, 1], 4 to 8 cone
/// edges, 6-D and planar, with and without force closure, plus small L∞ cases: the same ε
/// to 1e-9 (relative to the wrench scale), and both zero together. The pruned search also
/// visits fewer facets than the full hull has on the 6-D grasps.
#[test]
fn pruned_nearest_facet_equals_full_hull_epsilon() {
    let mut r = rng(2026);
    let mut ws = QualityWorkspace::new();
    let (mut positive, mut zero, mut visited, mut full_facets) = (0, 0, 0usize, 0usize);
    for k in 0..3000 {
        let n = r.random_range(3..=6);
        let model = hard_or_soft(k, r.random_range(0.1..1.0));
        let c = random_sphere_grasp(&mut r, n, model);
        let plane = (k % 4 == 3).then(|| PlanarFrame::new(Vector3::z()).unwrap());
        let planar = plane.is_some();
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, plane).unwrap();
        let edges = r.random_range(4..=8);
        let norm = if planar && k % 8 == 7 {
            WrenchSpaceNorm::LInf
        } else {
            WrenchSpaceNorm::L1
        };
        let fast = ferrari_canny(
            &c,
            &g,
            &WrenchSpace {
                cone_edges: edges,
                norm,
                ..WrenchSpace::default()
            },
            &mut ws,
        )
        .unwrap();
        let full = ferrari_canny_full_hull(
            &c,
            &g,
            &WrenchSpace {
                cone_edges: edges,
                norm,
                ..WrenchSpace::default()
            },
            &mut ws,
        )
        .unwrap();
        assert!(
            (fast.epsilon - full.epsilon).abs() < 1e-9,
            "grasp {k}: pruned {} vs full {}",
            fast.epsilon,
            full.epsilon
        );
        assert_eq!(fast.epsilon > 0.0, full.epsilon > 0.0, "grasp {k}");
        if fast.epsilon > 0.0 {
            positive += 1;
            if !planar {
                visited += fast.facets;
                full_facets += full.facets;
            }
        } else {
            zero += 1;
        }
    }
    assert!(
        positive > 300 && zero > 300,
        "{positive} positive, {zero} zero"
    );
    assert!(
        visited < full_facets,
        "visited {visited} vs full {full_facets}"
    );
}

/// The early-stopping interior test decides exactly what the nearest-facet search's
/// `distance > tolerance` decides, on 3000 seeded grasps (3–6 hard/soft fingers, 6-D and
/// planar, 4–8 edges, both outcomes), and on the same wrenches with the origin moved to a
/// random point near the hull's boundary (shifted wrench sets).
#[test]
fn origin_interior_test_agrees_with_the_nearest_facet_search() {
    let mut r = rng(77);
    let mut ws = QualityWorkspace::new();
    let mut hull = ConvexHull::new();
    let (mut inside, mut outside) = (0, 0);
    for k in 0..3000 {
        let n = r.random_range(3..=6);
        let model = hard_or_soft(k, r.random_range(0.1..1.0));
        let c = random_sphere_grasp(&mut r, n, model);
        let plane = (k % 4 == 3).then(|| PlanarFrame::new(Vector3::z()).unwrap());
        let g = GraspGeometry::new(&c, Point3::origin(), None, None, plane).unwrap();
        let edges = r.random_range(4..=8);
        ferrari_canny(
            &c,
            &g,
            &WrenchSpace {
                cone_edges: edges,
                ..WrenchSpace::default()
            },
            &mut ws,
        )
        .unwrap();
        let d = g.dim();
        let mut w: Vec<[f64; MAX_DIM]> = ws.wrenches().to_vec();
        if k % 2 == 1 {
            // Move the origin: subtract a random combination of the wrenches, scaled so that
            // it lands inside, near the boundary or outside.
            let s = r.random_range(0.5..1.5);
            let mut shift = [0.0; MAX_DIM];
            let pick = r.random_range(0..w.len());
            for i in 0..d {
                shift[i] = s * w[pick][i];
            }
            for x in &mut w {
                for i in 0..d {
                    x[i] -= shift[i];
                }
            }
        }
        let nf = hull.nearest_facet(d, &w).unwrap();
        let expected = nf.status == HullStatus::FullDimensional && nf.distance > hull.tolerance();
        let got = hull.contains_origin_strictly(d, &w).unwrap();
        assert_eq!(
            got,
            expected,
            "grasp {k}: distance {} tolerance {}",
            nf.distance,
            hull.tolerance()
        );
        if got {
            inside += 1;
        } else {
            outside += 1;
        }
    }
    assert!(
        inside > 500 && outside > 500,
        "inside {inside}, outside {outside}"
    );
}

/// Every fifth grasp soft-fingered (torsion 0.2), the others hard fingers, friction `mu`.
fn hard_or_soft(k: usize, mu: f64) -> ContactModel {
    if k % 5 == 4 {
        ContactModel::SoftFinger {
            friction: mu,
            torsional: 0.2,
        }
    } else {
        ContactModel::HardFinger { friction: mu }
    }
}
