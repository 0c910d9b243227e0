//! Runs the whole visual grasp of the default scene (the bottle-like object, the DEXMART-like
//! hand, 3 fingers, deterministic lock-step feed) twice — with the pipeline's default rule
//! and with the user's `WideRadialGrasp` index driving the parallel planner — and prints
//! both grasps with each one's value of the user's index.
//!
//! `cargo run -p custom-quality-index --release`

use std::sync::Arc;

use custom_quality_index::WideRadialGrasp;
use grasp_core::{Contact, ContactModel, GraspQualityIndex, GraspQuery};
use grasp_pipeline::hand_model::{DEXMART_LIKE_URDF, Hand, HandOptions};
use grasp_pipeline::{
    FeedMode, GraspApproach, PlannerRule, VisualGrasp, VisualGraspParams,
    triangle_mesh::bottle_like_mesh, visual_grasp,
};

fn value(index: &dyn GraspQualityIndex, grasp: &VisualGrasp) -> f64 {
    let contacts: Vec<Contact> = grasp
        .contacts
        .iter()
        .map(|(p, n)| Contact::new(*p, n.into_inner(), ContactModel::Frictionless))
        .collect::<Result<_, _>>()
        .expect("unit normals");
    let com = grasp
        .surface
        .centroid()
        .unwrap_or(grasp.preshape.ellipsoid.center);
    index
        .evaluate(&GraspQuery {
            contacts: &contacts,
            center_of_mass: com,
        })
        .unwrap_or(f64::NAN)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let hand = Hand::from_urdf_str(DEXMART_LIKE_URDF, &HandOptions::default())?;
    let mesh = bottle_like_mesh(64, 64)?;
    let base = VisualGraspParams {
        approach: GraspApproach::Parallel {
            feed: FeedMode::LockStep { capacity: 4 },
        },
        ..VisualGraspParams::default()
    };
    let mine = Arc::new(WideRadialGrasp);
    let default = visual_grasp(&mesh, 0.0, &hand, &base)?;
    let custom = visual_grasp(
        &mesh,
        0.0,
        &hand,
        &VisualGraspParams {
            rule: PlannerRule::Index(mine.clone()),
            ..base.clone()
        },
    )?;
    for (name, g) in [("default rule", &default), ("wide_radial_grasp", &custom)] {
        println!(
            "{name:18} wide_radial_grasp {:.6} m²  Q3 {:.3}  status {:?}",
            value(mine.as_ref(), g),
            g.quality.q3_epsilon,
            g.acceptance.status
        );
        for (p, n) in &g.contacts {
            println!(
                "    contact ({:+.4}, {:+.4}, {:+.4}) m  normal ({:+.3}, {:+.3}, {:+.3})",
                p.x, p.y, p.z, n.x, n.y, n.z
            );
        }
    }
    Ok(())
}
