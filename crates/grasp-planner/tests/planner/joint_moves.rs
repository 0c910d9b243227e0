//! App. A's rule as the thesis writes it: every combination of the fingers' contours.

use grasp_core::{Contact, ContactModel, GraspQualityIndex, GraspQuery, Point3, Vector3};
use grasp_planner::{
    HandReach, IndexMoves, LocalPlanner, LocalPlannerParams, LocalRule, PalmFollowing, rings_of,
};
use grasp_quality::{MirtichCannyIndex, MirtichCannyParams};

use crate::surfaces::{dexmart, ellipsoid_grid, fingers, on_equator};

#[test]
fn the_thesis_rule_ends_where_no_combination_of_contour_points_is_better() {
    let hand = dexmart();
    let f = fingers(&hand, &["thumb", "index", "little"]);
    let c = Point3::new(0.1, -0.05, 0.2);
    let grid = ellipsoid_grid(c, Vector3::new(0.027, 0.025, 0.023), 38);
    let index = MirtichCannyIndex {
        params: MirtichCannyParams {
            phi_cei_deg: 15.0,
            phi_eegi_deg: 10.0,
        },
    };
    let params = LocalPlannerParams {
        index_moves: IndexMoves::AllFingersTogether {
            discard_below: Some(0.0),
        },
        palm_following: PalmFollowing::Off,
        ..LocalPlannerParams::default()
    };
    // Contacts 120° apart on the equator of a near-sphere: a start the hand holds, so the
    // rule climbs rather than stopping at once.
    let start = on_equator(c, 0.025, &[0.0, 120.0, 240.0]);
    let mut planner = LocalPlanner::new(&hand, &f, &grid, &start, params).unwrap();
    let value_of = |targets: &[usize]| {
        let contacts: Vec<Contact> = targets
            .iter()
            .map(|&i| Contact {
                position: grid.points[i],
                normal: grid.normals[i],
                model: ContactModel::Frictionless,
            })
            .collect();
        index.evaluate(&GraspQuery {
            contacts: &contacts,
            center_of_mass: grid.centroid().unwrap(),
        })
    };
    let before = value_of(planner.targets()).unwrap();
    let info = planner.optimise(&grid, LocalRule::Index(&index)).unwrap();
    let g = planner.grasp();
    let after = value_of(&g.targets).unwrap();
    assert!(
        info.moves > 0 && after > before,
        "{before} -> {after} {info:?} {:?} {:?}",
        g.reachable,
        g.history.iter().map(|h| h.len()).collect::<Vec<_>>()
    );
    // Admissible: a prism area (m²), not a negative excess.
    assert!(after > 0.0, "{after}");
    // No combination of the final contours (each finger staying or taking a reachable,
    // collision-free contour point) is admissible and larger.
    let mut reach =
        HandReach::new(&hand, &g.fingers, g.palm_pose, g.q.clone(), params.reach).unwrap();
    let cap = params.reach.unreachable_magnitude;
    let options: Vec<Vec<usize>> = (0..3)
        .map(|k| {
            let mut ring = Vec::new();
            rings_of(&grid, g.targets[k], params.contour_rings, &mut ring);
            std::iter::once(g.targets[k])
                .chain(ring.into_iter().filter(|&j| {
                    let cand = reach
                        .evaluate(k, &grid.points[j], &grid.normals[j])
                        .unwrap();
                    cand.reachable && cand.collision < cap
                }))
                .collect()
        })
        .collect();
    let mut combinations = 0;
    for &a in &options[0] {
        for &b in &options[1] {
            for &c in &options[2] {
                if a == b || b == c || a == c {
                    continue;
                }
                combinations += 1;
                if let Ok(v) = value_of(&[a, b, c]) {
                    assert!(
                        v <= after + 1e-12 * after,
                        "{:?} gives {v} > {after}",
                        [a, b, c]
                    );
                }
            }
        }
    }
    assert!(combinations > 100, "{combinations}");
}
