//! The reconstruction on every object of the unseen set (the real meshes and the procedural
//! shapes): the preshaped ellipsoid contains the visual hull, the surface never goes below
//! the table and rests on it where the object does, and on the objects whose hull is
//! star-shaped about the centroid it is within 1.25× the hull's own accuracy.

use grasp_bench::{TABLE_TOLERANCE, reconstruction_accuracy_benchmark, unseen_object_set};
use repo_fixtures::fixture;

#[test]
fn every_object_is_wrapped_kept_above_the_table_and_star_shaped_ones_reach_their_hull() {
    let set = unseen_object_set(&fixture("third_party")).unwrap();
    let rows = reconstruction_accuracy_benchmark(&set, &[1500], 0.002).unwrap();
    assert_eq!(rows.len(), set.len());
    let mut reconstructed = 0;
    for row in &rows {
        let a = match &row.result {
            Ok(a) => a,
            Err(e) => {
                // Only the two objects no closed surface about one centre can be: a hole
                // through the middle, two separate pieces.
                assert!(
                    ["torus", "two cubes"].contains(&row.object.as_str()),
                    "{}: {e}",
                    row.object
                );
                continue;
            }
        };
        reconstructed += 1;
        eprintln!("{}: {a:?}", row.object);
        assert!(a.converged, "{}", row.object);
        assert_eq!(
            a.hull_vertices_outside_preshape, 0,
            "{}: hull outside the ellipsoid",
            row.object
        );
        assert_eq!(
            a.wrap_factor, 1.0,
            "{}: the ellipsoid needed growing",
            row.object
        );
        assert!(a.containment_factor > 0.0 && a.silhouette_factor > 0.0);
        assert_eq!(
            a.points_below_table, 0,
            "{}: lowest {} mm",
            row.object, a.lowest_above_table_mm
        );
        assert!(a.lowest_above_table_mm > -TABLE_TOLERANCE * 1e3);
        // The surface rests on the table, except under thin legs (scorpion) and a keel
        // (boat) the 1,500-point reticulum spans.
        if !["scorpion", "toy boat"].contains(&row.object.as_str()) {
            assert!(
                a.lowest_above_table_mm < 0.05,
                "{}: {} mm",
                row.object,
                a.lowest_above_table_mm
            );
        }
        // Star-shaped about the centroid: within 1.25× the hull (the limbs, legs and head of
        // the koala, the scorpion and the bust are bridged: docs/bench.md).
        if !["koala", "scorpion", "Demosthenes bust"].contains(&row.object.as_str()) {
            assert!(a.ratio <= 1.25, "{}: {:.2}× the hull", row.object, a.ratio);
        }
    }
    assert_eq!(reconstructed, set.len() - 2);
}
