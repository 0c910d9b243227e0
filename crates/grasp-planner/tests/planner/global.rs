//! The global serial planner and the Table 3.1 conventions on analytic surfaces.

use grasp_core::{GraspQualityIndex, Point3, Unit, Vector3};
use grasp_planner::{
    CandidateCheck, GlobalPlannerParams, LocalPlanner, LocalPlannerParams, LocalRule, PlaneFamily,
    TableIndex, global_search, planar_candidates, table_quality,
};

use crate::surfaces::{
    consecutive_angles, dexmart, ellipsoid_grid, fingers, on_equator, sphere_grid,
};

#[test]
fn table_quality_of_an_equilateral_grasp_on_a_circle() {
    // Three contacts at 120° on the unit circle, radial normals: planar frictionless contacts
    // resist no torque (Q1 = Q2 = 0); with μ = 0.5 the planar epsilon is 0.5 (the
    // closed form), in any plane orientation.
    for axis in [Vector3::z(), Vector3::new(1.0, 2.0, -0.5).normalize()] {
        let rot =
            grasp_core::UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_default();
        let contacts: Vec<(Point3, Unit<Vector3>)> = (0..3)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 3.0;
                let d = rot * Vector3::new(a.cos(), a.sin(), 0.0);
                (Point3::from(d), Unit::new_normalize(d))
            })
            .collect();
        let q = table_quality(&contacts, Point3::origin()).unwrap();
        assert!(q.q1_min_singular_value.abs() < 1e-9, "{q:?}");
        assert!(q.q2_ellipsoid_volume.abs() < 1e-9, "{q:?}");
        assert!((q.q3_epsilon - 0.5).abs() < 1e-9, "{q:?}");
    }
}

#[test]
fn candidates_are_deduplicated_polygons_in_angular_order() {
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, 0.025, 24);
    let params = GlobalPlannerParams {
        plane_directions: 6,
        contour_samples: 8,
        ..GlobalPlannerParams::default()
    };
    let cands = planar_candidates(&grid, 3, &params).unwrap();
    assert!(!cands.is_empty());
    let mut keys: Vec<Vec<usize>> = cands
        .iter()
        .map(|t| {
            let mut k = t.clone();
            k.sort_unstable();
            k
        })
        .collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), n, "duplicates");
    // Every candidate lies in a plane through the centre (within the slab).
    for t in &cands {
        let pts: Vec<Point3> = t.iter().map(|&i| grid.points[i]).collect();
        let nrm = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).normalize();
        assert!(((c - pts[0]).dot(&nrm)).abs() < 0.01);
    }
}

#[test]
fn global_search_on_a_sphere_matches_the_local_planner() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    let grid = sphere_grid(c, 0.025, 36);
    let indices: Vec<&dyn GraspQualityIndex> = TableIndex::ALL
        .iter()
        .map(|i| i as &dyn GraspQualityIndex)
        .collect();
    let params = GlobalPlannerParams {
        plane_directions: 8,
        contour_samples: 12,
        planes: PlaneFamily::ThroughCenterOfMass {
            grip_tolerance: 0.005,
        },
        ..GlobalPlannerParams::default()
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let info = global_search(&hand, &f, &grid, &indices, &params, &|_, _| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert!(calls.into_inner() >= 1);
    assert_eq!(info.best.len(), 3);
    // On a sphere the best Q3 grasp is equilateral (Q3 = 0.5 for μ = 0.5).
    let q3 = &info.best[2];
    let pts: Vec<Point3> = q3.contacts.iter().map(|(p, _)| *p).collect();
    let nrm = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).normalize();
    assert!((q3.value - 0.5).abs() < 0.05, "{}", q3.value);
    assert!(((c - pts[0]).dot(&nrm)).abs() < 0.006);
    // Q1 and Q2 vanish on a sphere (radial normals resist no torque): no balanced grasp.
    assert!(info.balanced.is_none());
    // The local planner reaches the same quality from a lopsided start.
    let start = on_equator(c, 0.025, &[0.0, 80.0, 210.0]);
    let mut local =
        LocalPlanner::new(&hand, &f, &grid, &start, LocalPlannerParams::default()).unwrap();
    local.optimise(&grid, LocalRule::ForceField).unwrap();
    let lq = table_quality(&local.grasp().contacts, grid.centroid().unwrap()).unwrap();
    assert!(
        lq.q3_epsilon >= 0.9 * q3.value,
        "local {} global {}",
        lq.q3_epsilon,
        q3.value
    );
    let angles = consecutive_angles(
        c,
        &local
            .grasp()
            .contacts
            .iter()
            .map(|(p, _)| *p)
            .collect::<Vec<_>>(),
    );
    assert!(
        angles.iter().all(|a| (a - 120.0).abs() <= 10.0 + 1e-9), // one grid step (360°/36)
        "{angles:?}"
    );
}

#[test]
fn the_balanced_grasp_bounds_every_index_at_once() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    let grid = ellipsoid_grid(c, Vector3::new(0.034, 0.024, 0.03), 36);
    let indices: [&dyn GraspQualityIndex; 3] = [
        &TableIndex::MinSingularValue,
        &TableIndex::EllipsoidVolume,
        &TableIndex::Epsilon,
    ];
    let params = GlobalPlannerParams {
        plane_directions: 6,
        ..GlobalPlannerParams::default()
    };
    let info = global_search(&hand, &f, &grid, &indices, &params, &|_, _| {}).unwrap();
    // The balanced grasp: its value is its smallest ratio to the three optima, recomputed
    // here from its contacts; no optimum is exceeded, and it is at most 1.
    let balanced = info.balanced.as_ref().expect("three indices");
    assert_eq!(balanced.index, "balanced");
    let bq = table_quality(&balanced.contacts, grid.centroid().unwrap()).unwrap();
    let ratios = [
        bq.q1_min_singular_value / info.best[0].value,
        bq.q2_ellipsoid_volume / info.best[1].value,
        bq.q3_epsilon / info.best[2].value,
    ];
    let smallest = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        (balanced.value - smallest).abs() < 1e-9,
        "{balanced:?} {ratios:?}"
    );
    assert!(balanced.value > 0.0 && balanced.value <= 1.0 + 1e-12);
    // A single grasp is not the optimum of all three here.
    assert!(balanced.value < 1.0, "{}", balanced.value);
}

/// With normals tilted 42° upward (a cone-like surface), the planar index's optimum in the
/// horizontal plane is not force closure in 3-D (every contact force pushes down: the tilt
/// exceeds the μ = 0.5 friction angle, 26.6°). `CandidateCheck::Acceptance`
/// returns the best candidate that is, at a lower index value.
#[test]
fn the_force_closure_check_skips_candidates_closed_only_in_their_plane() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.0, 0.0, 0.1);
    let mut grid = sphere_grid(c, 0.025, 36);
    for n in &mut grid.normals {
        *n = Unit::new_normalize(n.into_inner() + Vector3::z() * 0.9);
    }
    let com = grid.centroid().unwrap();
    let index: [&dyn GraspQualityIndex; 1] = [&TableIndex::Epsilon];
    let plain = GlobalPlannerParams {
        plane_directions: 8,
        ..GlobalPlannerParams::default()
    };
    let checked = GlobalPlannerParams {
        check: CandidateCheck::Acceptance { friction: 0.5 },
        ..plain
    };
    let mut ws = grasp_quality::QualityWorkspace::new();
    let fc = |contacts: &[(Point3, Unit<Vector3>)], ws: &mut grasp_quality::QualityWorkspace| {
        grasp_quality::hard_finger_force_closure(contacts, com, 0.5, ws).unwrap()
    };
    let best = &global_search(&hand, &f, &grid, &index, &plain, &|_, _| {})
        .unwrap()
        .best[0];
    assert!(!fc(&best.contacts, &mut ws), "{:?}", best.contacts);
    let found = global_search(&hand, &f, &grid, &index, &checked, &|_, _| {}).unwrap();
    let closed = &found.best[0];
    assert!(fc(&closed.contacts, &mut ws));
    assert!(closed.value < best.value, "{} {}", closed.value, best.value);
    assert!(closed.hand_checks > best.hand_checks);
}
