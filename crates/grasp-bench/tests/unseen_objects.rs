//! Objects of the unseen-objects set whose free-running grasps used to fail, through the
//! set as the benchmark builds it ([`unseen_object_set`]).

use grasp_bench::unseen_object_set;
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::{GraspStatus, ReasonCode, VisualGraspParams, visual_grasp};

fn hand() -> Hand {
    Hand::from_urdf_str(
        grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
        &HandOptions::default(),
    )
    .unwrap()
}

/// Objects whose free-running grasps used to fail. The scorpion: the kept climb's end was
/// planar force closure with a low margin but not force closure in 3-D; now another end that
/// is replaces it — three runs, every one accepted. The cylinder lying on the table: the idle
/// fingers, parked open, went through the table when the palm came low from the side; now
/// they bend up, and the planner keeps every finger link above the table — most runs are
/// accepted, and a run whose idle fingers find no free bend (about one in five, free-running)
/// is refused as `below_table`: never accepted with a link under the table, and a refused
/// run always says why.
#[test]
fn low_and_spiky_objects_are_grasped_or_honestly_refused() {
    let hand = hand();
    let fixtures = repo_fixtures::fixture("third_party");
    let set = unseen_object_set(&fixtures).unwrap();
    let mesh = |name: &str| &set.iter().find(|(n, _)| n == name).unwrap().1;
    let scorpion = mesh("scorpion");
    for run in 0..3 {
        let table = scorpion.bounds().0.z;
        let g = visual_grasp(scorpion, table, &hand, &VisualGraspParams::default()).unwrap();
        assert_eq!(
            g.acceptance.status,
            GraspStatus::Ok,
            "scorpion, run {run}: {}",
            g.acceptance.summary()
        );
        assert!(g.acceptance.checks.force_closure_3d);
        assert!(g.acceptance.checks.min_link_height_m >= -0.001);
    }
    let cylinder = mesh("cylinder lying");
    for run in 0..3 {
        let table = cylinder.bounds().0.z;
        let g = visual_grasp(cylinder, table, &hand, &VisualGraspParams::default()).unwrap();
        let below = g.acceptance.checks.min_link_height_m < -0.001;
        match g.acceptance.status {
            GraspStatus::Ok => assert!(!below, "cylinder, run {run}: accepted below the table"),
            _ => assert!(
                !g.acceptance.reasons.is_empty()
                    && (!below
                        || g.acceptance
                            .reasons
                            .iter()
                            .any(|r| r.code == ReasonCode::BelowTable)),
                "cylinder, run {run}: {}",
                g.acceptance.summary()
            ),
        }
    }
}
