//! Architecture invariants (`docs/architecture.md`), checked from
//! `cargo metadata` and the source tree:
//!
//! 1. Workspace dependencies follow the allowed directions ([`ALLOWED`]): everything may use
//!    `grasp-core`, which uses no workspace crate; `recon` uses neither `vision` nor
//!    `preshape`; nothing but `grasp-pipeline` (and `xtask`) uses `clik`.
//! 2. Only `grasp-pipeline` depends on crossbeam; only `hand-model` on `urdf-rs` (normal
//!    dependencies; dev-dependencies such as the `k` benchmark peer are exempt).
//! 3. Every Rust source file under `crates/`, `examples/` and `xtask/` opens with a `//!`
//!    module doc.
//! 4. No crate but `grasp-pipeline` re-exports a workspace sibling (`pub use sibling…`).
//! 5. Only `grasp-pipeline`'s binary, the example programs (`examples/*/src/main.rs`) and
//!    `xtask` print to stdout; only `grasp-pipeline` and `xtask` spawn threads.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use anyhow::Context;

/// Allowed workspace dependencies per crate (normal and build dependencies).
pub const ALLOWED: &[(&str, &[&str])] = &[
    ("grasp-core", &[]),
    ("hand-model", &["grasp-core"]),
    ("vision", &["grasp-core"]),
    ("preshape", &["grasp-core", "vision"]),
    ("recon", &["grasp-core"]),
    ("grasp-quality", &["grasp-core"]),
    (
        "grasp-planner",
        &["grasp-core", "grasp-quality", "hand-model"],
    ),
    ("contact-kinematics", &["grasp-core", "hand-model"]),
    ("clik", &["grasp-core", "contact-kinematics", "hand-model"]),
    (
        "grasp-pipeline",
        &[
            "grasp-core",
            "hand-model",
            "vision",
            "preshape",
            "recon",
            "grasp-quality",
            "grasp-planner",
            "contact-kinematics",
            "clik",
        ],
    ),
    ("xtask", &[]),
    // A user's index crate: the vocabulary, and the pipeline to run it.
    ("custom-quality-index", &["grasp-core", "grasp-pipeline"]),
];

/// External crates only some workspace crates may depend on: (crate prefix, allowed users).
pub const RESTRICTED: &[(&str, &[&str])] = &[
    ("crossbeam", &["grasp-pipeline", "xtask"]),
    ("urdf-rs", &["hand-model"]),
];

/// One broken invariant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// Which invariant.
    pub rule: &'static str,
    /// Where and what.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {}", self.rule, self.detail)
    }
}

/// The workspace root (the parent of `xtask/`).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Each workspace crate's non-dev dependencies, by name.
pub type DependencyGraph = BTreeMap<String, Vec<String>>;

/// Reads the dependency graph of the workspace members from `cargo metadata`.
pub fn dependency_graph(root: &Path) -> anyhow::Result<DependencyGraph> {
    let meta = cargo_metadata::MetadataCommand::new()
        .manifest_path(root.join("Cargo.toml"))
        .no_deps()
        .exec()
        .context("running cargo metadata")?;
    Ok(meta
        .workspace_packages()
        .iter()
        .map(|p| {
            let deps = p
                .dependencies
                .iter()
                .filter(|d| d.kind != cargo_metadata::DependencyKind::Development)
                .map(|d| d.name.clone())
                .collect();
            (p.name.to_string(), deps)
        })
        .collect())
}

/// Rules 1 and 2 on a dependency graph.
pub fn check_dependencies(graph: &DependencyGraph) -> Vec<Violation> {
    let members: Vec<&str> = graph.keys().map(String::as_str).collect();
    let mut out = Vec::new();
    for (krate, deps) in graph {
        let allowed = ALLOWED.iter().find(|(k, _)| k == krate).map(|(_, a)| *a);
        let Some(allowed) = allowed else {
            out.push(Violation {
                rule: "dependency-direction",
                detail: format!("crate `{krate}` is not in the architecture's crate map (xtask/src/tidy.rs ALLOWED)"),
            });
            continue;
        };
        for dep in deps {
            if members.contains(&dep.as_str()) && !allowed.contains(&dep.as_str()) {
                out.push(Violation {
                    rule: "dependency-direction",
                    detail: format!("`{krate}` must not depend on `{dep}` (allowed: {allowed:?})"),
                });
            }
            for (prefix, users) in RESTRICTED {
                if dep.starts_with(prefix) && !users.contains(&krate.as_str()) {
                    out.push(Violation {
                        rule: "restricted-dependency",
                        detail: format!("`{krate}` depends on `{dep}`; only {users:?} may"),
                    });
                }
            }
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            rust_files(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    Ok(())
}

/// The crate a source path belongs to (`crates/<name>/...`, `examples/<name>/...` or
/// `xtask`).
fn crate_of(root: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(root).unwrap_or(path);
    let mut parts = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned());
    match parts.next().as_deref() {
        Some("crates" | "examples") => parts.next().unwrap_or_default(),
        Some(other) => other.to_string(),
        None => String::new(),
    }
}

/// Rules 3–5 on one source file's text. `in_src` says whether the file is library/binary
/// code (`src/`) rather than a test, bench or example.
pub fn check_source(
    krate: &str,
    display: &str,
    text: &str,
    in_src: bool,
    members: &[&str],
) -> Vec<Violation> {
    let mut out = Vec::new();
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    if !first.starts_with("//!") {
        out.push(Violation {
            rule: "module-doc",
            detail: format!("{display} does not open with a `//!` module doc"),
        });
    }
    if !in_src {
        return out;
    }
    let code_lines = text.lines().map(str::trim).filter(|l| !l.starts_with("//"));
    for line in code_lines {
        if krate != "grasp-pipeline" {
            for m in members {
                let ident = m.replace('-', "_");
                if ident != krate.replace('-', "_")
                    && (line.starts_with(&format!("pub use {ident}"))
                        || line.contains(&format!("pub use {{{ident}")))
                {
                    out.push(Violation {
                        rule: "no-sibling-reexport",
                        detail: format!("{display} re-exports `{ident}`: only grasp-pipeline may"),
                    });
                }
            }
        }
        let printer = krate == "xtask"
            || (krate == "grasp-pipeline" && display.ends_with("src/main.rs"))
            || (display.starts_with("examples/") && display.ends_with("src/main.rs"));
        if !printer && (line.contains("println!(") || line.contains("print!(")) {
            out.push(Violation {
                rule: "stdout",
                detail: format!("{display} prints to stdout: only the CLI may"),
            });
        }
        if !matches!(krate, "grasp-pipeline" | "xtask") && line.contains("thread::spawn") {
            out.push(Violation {
                rule: "threads",
                detail: format!("{display} spawns a thread: only grasp-pipeline may (use rayon for data parallelism)"),
            });
        }
    }
    out
}

/// Every invariant over the workspace at `root`.
pub fn check_all(root: &Path) -> anyhow::Result<Vec<Violation>> {
    let graph = dependency_graph(root)?;
    let mut out = check_dependencies(&graph);
    let members: Vec<&str> = graph.keys().map(String::as_str).collect();
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files)?;
    rust_files(&root.join("xtask"), &mut files)?;
    rust_files(&root.join("examples"), &mut files)?;
    files.sort();
    for path in files {
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let krate = crate_of(root, &path);
        let rel = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        let in_src = rel.split('/').any(|c| c == "src");
        out.extend(check_source(&krate, &rel, &text, in_src, &members));
    }
    Ok(out)
}
