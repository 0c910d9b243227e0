//! `cargo test` enforces the architecture invariants, and the checks themselves catch
//! violations.

use xtask::tidy::{
    ALLOWED, DependencyGraph, check_all, check_dependencies, check_links, check_source,
    check_unused, code_lines, workspace_root,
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
    // crates/, or examples/ for the users' example crates; the Python bindings in python/.
    for name in ALLOWED.iter().map(|(k, _)| *k).filter(|k| *k != "xtask") {
        let dir = ["crates", "examples"]
            .iter()
            .map(|d| root.join(d).join(name))
            .chain((name == "floatgrasp-python").then(|| root.join("python")))
            .find(|d| d.join("Cargo.toml").is_file())
            .unwrap_or_else(|| panic!("{name}: no crates/{name} or examples/{name}"));
        assert!(
            dir.join("src/lib.rs").is_file() || dir.join("src/main.rs").is_file(),
            "{name}"
        );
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
    assert_eq!(v.len(), 6, "{details:#?}");
    // clik holds the laws alone: even the contact kinematics are the scenarios' business.
    assert!(
        details
            .iter()
            .any(|d| d.contains("`clik` must not depend on `contact-kinematics`"))
    );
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
    // The facade may re-export; the CLI may print.
    let facade = "//! Docs.\npub use {grasp_core, hand_model};\n";
    assert!(
        check_source(
            "grasp-pipeline",
            "crates/grasp-pipeline/src/lib.rs",
            facade,
            true,
            &members
        )
        .is_empty()
    );
    let cli = "//! Docs.\nfn main() { println!(\"ok\"); eprintln!(\"e\"); }\n";
    assert!(
        check_source(
            "grasp-cli",
            "crates/grasp-cli/src/main.rs",
            cli,
            true,
            &members
        )
        .is_empty()
    );
    let printing_library = check_source(
        "grasp-pipeline",
        "crates/grasp-pipeline/src/lib.rs",
        cli,
        true,
        &members,
    );
    assert_eq!(printing_library.len(), 1, "{printing_library:?}");
    assert_eq!(printing_library[0].rule, "stdout");
}

#[test]
fn unused_dependencies_are_caught() {
    let sources = vec![
        (
            "src/lib.rs".to_string(),
            "use nalgebra::Vector3;\npub use {clik, grasp_core};\nfn f() { serde_json::json!({}); }"
                .to_string(),
        ),
        (
            "tests/t.rs".to_string(),
            "use proptest::prelude::*; use rand::Rng;".to_string(),
        ),
    ];
    let v = check_unused(
        "demo",
        &[
            "nalgebra".into(),
            "serde-json".into(),
            "rand".into(),
            "anyhow".into(),
            "clik".into(),
        ],
        &["proptest".into(), "criterion".into()],
        &sources,
    );
    let details: Vec<&str> = v.iter().map(|x| x.detail.as_str()).collect();
    // `rand` is only used by a test: unused as a normal dependency.
    assert_eq!(
        details,
        [
            "`demo` declares the dependency `rand` but never uses it",
            "`demo` declares the dependency `anyhow` but never uses it",
            "`demo` declares the dev-dependency `criterion` but never uses it",
        ]
    );
}

#[test]
fn code_lines_skip_blanks_comments_and_unit_tests() {
    let text =
        "//! doc\n\nfn a() {}\n    // note\nfn b() {}\n#[cfg(test)]\nmod tests { fn c() {} }\n";
    assert_eq!(code_lines(text), 2);
}

#[test]
fn documentation_pointing_outside_the_repository_is_caught() {
    let root = workspace_root();
    let readme = root.join("README.md");
    assert!(check_links(&root, &readme, "See [the map](docs/architecture.md).").is_empty());
    let outside = ["see ../", "shared/", "design", ".md and issue #", "12"].concat();
    let v = check_links(&root, &readme, &outside);
    assert_eq!(v.len(), 3, "{v:?}");
    let v = check_links(
        &root,
        &readme,
        "[up](../../etc/passwd) [gone](docs/nowhere.md)",
    );
    let details: Vec<&str> = v.iter().map(|x| x.detail.as_str()).collect();
    assert_eq!(details.len(), 2, "{details:?}");
    assert!(details[0].contains("outside the repository"), "{details:?}");
    assert!(details[1].contains("does not exist"), "{details:?}");
}
