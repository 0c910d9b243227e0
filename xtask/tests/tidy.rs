//! `cargo test` enforces the architecture invariants, and the checks themselves catch
//! violations.

use xtask::tidy::{
    ALLOWED, DependencyGraph, check_all, check_dependencies, check_source, workspace_root,
};

#[test]
fn the_workspace_keeps_its_architecture_invariants() {
    let violations = check_all(&workspace_root()).unwrap();
    assert!(
        violations.is_empty(),
        "{}",
        violations
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn every_crate_of_the_design_exists() {
    let root = workspace_root();
    // Every crate of the architecture's map (docs/architecture.md) but xtask lives under
    // crates/, or examples/ for the users' example crates.
    for name in ALLOWED.iter().map(|(k, _)| *k).filter(|k| *k != "xtask") {
        let dir = ["crates", "examples"]
            .iter()
            .map(|d| root.join(d).join(name))
            .find(|d| d.join("Cargo.toml").is_file())
            .unwrap_or_else(|| panic!("{name}: no crates/{name} or examples/{name}"));
        assert!(dir.join("src/lib.rs").is_file(), "{name}");
    }
}

#[test]
fn dependency_rules_catch_violations() {
    let mut g = DependencyGraph::new();
    g.insert("grasp-core".into(), vec!["hand-model".into()]);
    g.insert(
        "hand-model".into(),
        vec!["grasp-core".into(), "urdf-rs".into()],
    );
    g.insert(
        "recon".into(),
        vec![
            "grasp-core".into(),
            "vision".into(),
            "crossbeam-channel".into(),
        ],
    );
    g.insert("vision".into(), vec!["grasp-core".into(), "urdf-rs".into()]);
    g.insert("clik".into(), vec!["contact-kinematics".into()]);
    g.insert("contact-kinematics".into(), vec!["clik".into()]);
    let v = check_dependencies(&g);
    let details: Vec<String> = v.iter().map(|x| x.detail.clone()).collect();
    assert_eq!(v.len(), 5, "{details:#?}");
    assert!(
        details
            .iter()
            .any(|d| d.contains("`grasp-core` must not depend on `hand-model`"))
    );
    assert!(
        details
            .iter()
            .any(|d| d.contains("`recon` must not depend on `vision`"))
    );
    assert!(
        details
            .iter()
            .any(|d| d.contains("`recon` depends on `crossbeam-channel`"))
    );
    assert!(
        details
            .iter()
            .any(|d| d.contains("`vision` depends on `urdf-rs`"))
    );
    assert!(
        details
            .iter()
            .any(|d| d.contains("`contact-kinematics` must not depend on `clik`"))
    );
}

#[test]
fn source_rules_catch_violations() {
    let members = ["grasp-core", "hand-model", "grasp-pipeline"];
    let bad = "use std::fmt;\npub use grasp_core::Pose;\nfn f() { println!(\"x\"); std::thread::spawn(|| ()); }\n";
    let v = check_source(
        "hand-model",
        "crates/hand-model/src/x.rs",
        bad,
        true,
        &members,
    );
    let rules: Vec<&str> = v.iter().map(|x| x.rule).collect();
    assert_eq!(
        rules,
        ["module-doc", "no-sibling-reexport", "stdout", "threads"]
    );
    let good = "//! Docs.\npub use crate::x::Y;\n/// println!(\"in a doc\")\nfn f() {}\n";
    assert!(
        check_source(
            "hand-model",
            "crates/hand-model/src/x.rs",
            good,
            true,
            &members
        )
        .is_empty()
    );
    // The facade may re-export, and its binary may print.
    let facade = "//! Docs.\npub use {grasp_core, hand_model};\nfn main() { println!(\"ok\"); }\n";
    assert!(
        check_source(
            "grasp-pipeline",
            "crates/grasp-pipeline/src/main.rs",
            facade,
            true,
            &members
        )
        .is_empty()
    );
}
