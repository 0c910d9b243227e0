//! Architecture invariants (`docs/architecture.md`), checked from
//! `cargo metadata` and the source tree:
//!
//! 1. Workspace dependencies follow the allowed directions ([`ALLOWED`]): everything may use
//!    `grasp-core`, which uses no workspace crate; `recon` uses neither `vision` nor
//!    `preshape`; only the composition and report crates use `clik`.
//! 2. Only `grasp-pipeline` depends on crossbeam; only `hand-model` on `urdf-rs` (normal
//!    dependencies; dev-dependencies such as the `k` benchmark peer are exempt).
//! 3. Every Rust source file under `crates/`, `examples/` and `xtask/` opens with a `//!`
//!    module doc.
//! 4. No crate but `grasp-pipeline` re-exports a workspace sibling (`pub use sibling…`).
//! 5. Only `grasp-cli` (the `grasp` binary), the example programs (`examples/*/src/main.rs`)
//!    and `xtask` print to stdout; only `grasp-pipeline` and `xtask` spawn threads.
//! 6. No crate declares a dependency it does not use ([`check_unused`]); clap and
//!    tracing-subscriber only in `grasp-cli`, plotters and gltf only in `grasp-reports`, image
//!    only in `vision`, `grasp-reports` and `grasp-cli` ([`RESTRICTED`]).
//! 7. `grasp-pipeline/src` stays within [`PIPELINE_CODE_LINE_BUDGET`] code lines.
//! 8. The documentation is self-contained ([`check_links`]): no pointer to a file outside
//!    the repository or to an issue number, and every relative Markdown link resolves inside
//!    the repository.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use anyhow::Context;

/// Allowed workspace dependencies per crate (normal and build dependencies).
pub const ALLOWED: &[(&str, &[&str])] = &[
    ("grasp-core", &[]),
    ("triangle-mesh", &["grasp-core"]),
    ("hand-model", &["grasp-core", "triangle-mesh"]),
    ("vision", &["grasp-core", "triangle-mesh"]),
    ("preshape", &["grasp-core", "vision"]),
    ("recon", &["grasp-core"]),
    ("grasp-quality", &["grasp-core"]),
    (
        "grasp-planner",
        &["grasp-core", "grasp-quality", "hand-model"],
    ),
    ("contact-kinematics", &["grasp-core", "hand-model"]),
    ("clik", &["grasp-core"]),
    (
        "clik-scenarios",
        &["grasp-core", "contact-kinematics", "hand-model", "clik"],
    ),
    (
        "grasp-pipeline",
        &[
            "grasp-core",
            "triangle-mesh",
            "hand-model",
            "vision",
            "preshape",
            "recon",
            "grasp-quality",
            "grasp-planner",
            "contact-kinematics",
            "clik",
            "clik-scenarios",
        ],
    ),
    (
        "grasp-reports",
        &[
            "grasp-core",
            "hand-model",
            "vision",
            "recon",
            "grasp-planner",
            "contact-kinematics",
            "clik-scenarios",
            "grasp-pipeline",
        ],
    ),
    (
        "grasp-dataset",
        &["grasp-core", "grasp-pipeline", "grasp-reports"],
    ),
    (
        "grasp-bench",
        &[
            "grasp-core",
            "triangle-mesh",
            "hand-model",
            "vision",
            "grasp-quality",
            "grasp-planner",
            "clik-scenarios",
            "grasp-pipeline",
            "grasp-reports",
            "repo-fixtures",
        ],
    ),
    (
        "grasp-cli",
        &[
            "triangle-mesh",
            "grasp-pipeline",
            "grasp-reports",
            "grasp-bench",
            "grasp-dataset",
        ],
    ),
    ("xtask", &[]),
    // The Python bindings: the composition layers, as the CLI.
    (
        "floatgrasp-python",
        &["grasp-pipeline", "grasp-reports", "grasp-dataset"],
    ),
    // The committed test data's locations (tests, benches and the bench report).
    ("repo-fixtures", &[]),
    // A user's index crate: the vocabulary, and the pipeline to run it.
    ("custom-quality-index", &["grasp-core", "grasp-pipeline"]),
];

/// External crates only some workspace crates may depend on: (crate prefix, allowed users).
pub const RESTRICTED: &[(&str, &[&str])] = &[
    ("crossbeam", &["grasp-pipeline", "xtask"]),
    ("urdf-rs", &["hand-model"]),
    // The command line is the CLI's; drawing is the reports' (vision reads and renders
    // images, the CLI saves them).
    ("clap", &["grasp-cli"]),
    ("tracing-subscriber", &["grasp-cli"]),
    ("plotters", &["grasp-reports"]),
    ("image", &["vision", "grasp-reports", "grasp-cli"]),
    // The 3-D scene file is a report.
    ("gltf", &["grasp-reports"]),
    // Tables of results are the dataset runner's.
    ("parquet", &["grasp-dataset"]),
    ("arrow", &["grasp-dataset"]),
];

/// The most code lines (not blank, not a `//` comment, not in a `#[cfg(test)]` module)
/// `grasp-pipeline/src` may hold: it composes the stages and wires them, nothing more.
pub const PIPELINE_CODE_LINE_BUDGET: usize = 2_500;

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

/// `cargo metadata` of the workspace at `root` (members only), read once per check.
pub fn workspace_metadata(root: &Path) -> anyhow::Result<cargo_metadata::Metadata> {
    cargo_metadata::MetadataCommand::new()
        .manifest_path(root.join("Cargo.toml"))
        .no_deps()
        .exec()
        .context("running cargo metadata")
}

/// The dependency graph of the workspace members.
pub fn dependency_graph(meta: &cargo_metadata::Metadata) -> DependencyGraph {
    meta.workspace_packages()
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
        .collect()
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

/// The crate a source path belongs to (`crates/<name>/...`, `examples/<name>/...`,
/// `python/...` (the bindings, `floatgrasp-python`) or `xtask`).
fn crate_of(root: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(root).unwrap_or(path);
    let mut parts = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned());
    match parts.next().as_deref() {
        Some("crates" | "examples") => parts.next().unwrap_or_default(),
        Some("python") => "floatgrasp-python".to_string(),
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
                // `pub use clik::…`, `pub use clik;`, `pub use {clik, …}` (not a module
                // whose name merely starts with a sibling's, such as `preshape_pictures`).
                let names_sibling = |rest: Option<&str>| {
                    rest.is_some_and(|r| {
                        r.is_empty() || r.starts_with("::") || r.starts_with([';', ',', ' ', '}'])
                    })
                };
                if ident != krate.replace('-', "_")
                    && (names_sibling(line.strip_prefix(&format!("pub use {ident}")))
                        || names_sibling(
                            line.split_once(&format!("pub use {{{ident}"))
                                .map(|(_, r)| r),
                        ))
                {
                    out.push(Violation {
                        rule: "no-sibling-reexport",
                        detail: format!("{display} re-exports `{ident}`: only grasp-pipeline may"),
                    });
                }
            }
        }
        let printer = krate == "xtask"
            || krate == "grasp-cli"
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

/// Code lines of one source text: not blank, not a `//` comment, and before a file-level
/// `#[cfg(test)]` (the unit tests at the end of a module).
pub fn code_lines(text: &str) -> usize {
    text.lines()
        .take_while(|l| !l.starts_with("#[cfg(test)]"))
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .count()
}

/// Rule 7: the pipeline's code lines against [`PIPELINE_CODE_LINE_BUDGET`].
pub fn check_pipeline_budget(root: &Path) -> anyhow::Result<Vec<Violation>> {
    let mut files = Vec::new();
    rust_files(&root.join("crates/grasp-pipeline/src"), &mut files)?;
    let mut total = 0;
    for f in &files {
        total += code_lines(&std::fs::read_to_string(f).with_context(|| f.display().to_string())?);
    }
    Ok((total > PIPELINE_CODE_LINE_BUDGET)
        .then(|| Violation {
            rule: "pipeline-budget",
            detail: format!(
                "crates/grasp-pipeline/src has {total} code lines, over its budget of \
                 {PIPELINE_CODE_LINE_BUDGET}: move what is not stage composition or wiring \
                 to the stage crates, grasp-reports or grasp-cli"
            ),
        })
        .into_iter()
        .collect())
}

/// Rule 6 on one crate: every declared dependency (normal ones in `normal`, dev ones in
/// `dev`, by the name the code uses, `-` as `_`) appears in the crate's sources
/// (`sources`: every `.rs` file of the crate with its text) as `name::`, `use name` or
/// `name!`; a normal dependency must appear outside `tests/`, `benches/` and `examples/`.
pub fn check_unused(
    krate: &str,
    normal: &[String],
    dev: &[String],
    sources: &[(String, String)],
) -> Vec<Violation> {
    let uses = |ident: &str, text: &str| {
        text.contains(&format!("{ident}::"))
            || text.contains(&format!("use {ident}"))
            || text.contains(&format!("{ident}!"))
            || text.contains(&format!("extern crate {ident}"))
            || reexported_in_braces(ident, text)
    };
    let is_lib_code = |path: &str| {
        !path
            .split('/')
            .any(|c| matches!(c, "tests" | "benches" | "examples"))
    };
    let mut out = Vec::new();
    for (deps, kind) in [(normal, "dependency"), (dev, "dev-dependency")] {
        for dep in deps {
            let ident = dep.replace('-', "_");
            let used = sources
                .iter()
                .filter(|(path, _)| kind == "dev-dependency" || is_lib_code(path))
                .any(|(_, text)| uses(&ident, text));
            if !used {
                out.push(Violation {
                    rule: "unused-dependency",
                    detail: format!("`{krate}` declares the {kind} `{dep}` but never uses it"),
                });
            }
        }
    }
    out
}

/// Whether `text` names `ident` in a `pub use { … };` list (the facade's re-exports).
fn reexported_in_braces(ident: &str, text: &str) -> bool {
    text.match_indices("pub use {").any(|(i, _)| {
        let list = &text[i + 9..];
        let list = &list[..list.find('}').unwrap_or(list.len())];
        list.split([',', ' ', '\n'])
            .any(|name| name.trim() == ident)
    })
}

/// Rule 6 over the workspace (from `cargo metadata`; renamed dependencies by their new
/// name).
pub fn check_unused_dependencies(
    meta: &cargo_metadata::Metadata,
) -> anyhow::Result<Vec<Violation>> {
    let mut out = Vec::new();
    for p in meta.workspace_packages() {
        let dir = p
            .manifest_path
            .parent()
            .map(|d| d.as_std_path().to_path_buf())
            .unwrap_or_default();
        let mut files = Vec::new();
        for sub in ["src", "tests", "benches", "examples"] {
            rust_files(&dir.join(sub), &mut files)?;
        }
        if dir.join("build.rs").is_file() {
            files.push(dir.join("build.rs"));
        }
        let sources: Vec<(String, String)> = files
            .iter()
            .map(|f| {
                let rel = f.strip_prefix(&dir).unwrap_or(f).display().to_string();
                std::fs::read_to_string(f).map(|t| (rel, t))
            })
            .collect::<Result<_, _>>()?;
        let name = |d: &cargo_metadata::Dependency| d.rename.clone().unwrap_or(d.name.clone());
        let of_kind = |k: cargo_metadata::DependencyKind| -> Vec<String> {
            p.dependencies
                .iter()
                .filter(|d| d.kind == k)
                .map(name)
                .collect()
        };
        out.extend(check_unused(
            &p.name,
            &of_kind(cargo_metadata::DependencyKind::Normal),
            &of_kind(cargo_metadata::DependencyKind::Development),
            &sources,
        ));
    }
    Ok(out)
}

/// Markdown and script files of the repository the link rule reads: the README, `docs/`,
/// every crate's and example's README, the fuzz, fixtures, Python and deploy READMEs,
/// `.ci/run`.
fn documentation_files(root: &Path) -> anyhow::Result<Vec<PathBuf>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
        if !dir.exists() {
            return Ok(());
        }
        for entry in std::fs::read_dir(dir)? {
            let path = entry?.path();
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            if path.is_dir() {
                if !matches!(name.as_deref(), Some("target" | "corpus" | "artifacts")) {
                    walk(&path, out)?;
                }
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
        Ok(())
    }
    let mut out = vec![root.join("README.md"), root.join(".ci/run")];
    for dir in [
        "docs", "crates", "examples", "fuzz", "fixtures", "python", "deploy",
    ] {
        walk(&root.join(dir), &mut out)?;
    }
    out.retain(|p| p.is_file());
    out.sort();
    Ok(out)
}

/// Names of files that live outside the repository (a developer's notes), which no file
/// of the repository may point to.
fn outside_names() -> [String; 3] {
    [
        ["design", ".md"].concat(),
        ["DEVELOPERS", ".md"].concat(),
        ["..", "/shared"].concat(),
    ]
}

/// Rule 8 on one file's text (`path`, relative to the repository `root`): no mention of a
/// file outside the repository, no issue numbers (`issue #N`, `#N` alone), and every
/// relative Markdown link resolves to a file or folder inside the repository.
pub fn check_links(root: &Path, path: &Path, text: &str) -> Vec<Violation> {
    let display = path
        .strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string();
    let mut out = Vec::new();
    for name in outside_names() {
        if text.contains(&name) {
            out.push(Violation {
                rule: "self-contained-docs",
                detail: format!("{display} points to `{name}`, which is not in the repository"),
            });
        }
    }
    let lower = text.to_lowercase();
    for (i, _) in lower.match_indices("issue #") {
        let rest = &lower[i + 7..];
        if rest.starts_with(|c: char| c.is_ascii_digit()) {
            out.push(Violation {
                rule: "self-contained-docs",
                detail: format!("{display} cites an issue number: say what the issue says instead"),
            });
        }
    }
    if path.extension().is_some_and(|e| e == "md") {
        let base = path.parent().unwrap_or(root);
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = rest[..end].split('#').next().unwrap_or("").trim();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            // Lexically: `..` pops a component, so a link that leaves the root is caught
            // whether or not its target exists.
            let mut resolved = PathBuf::new();
            for c in base.join(target).components() {
                match c {
                    std::path::Component::ParentDir => {
                        resolved.pop();
                    }
                    std::path::Component::CurDir => {}
                    other => resolved.push(other),
                }
            }
            if !resolved.starts_with(root) {
                out.push(Violation {
                    rule: "self-contained-docs",
                    detail: format!("{display} links to `{target}`, outside the repository"),
                });
            } else if !resolved.exists() {
                out.push(Violation {
                    rule: "self-contained-docs",
                    detail: format!("{display} links to `{target}`, which does not exist"),
                });
            }
        }
    }
    out
}

/// Every invariant over the workspace at `root`.
pub fn check_all(root: &Path) -> anyhow::Result<Vec<Violation>> {
    let meta = workspace_metadata(root)?;
    let graph = dependency_graph(&meta);
    let mut out = check_dependencies(&graph);
    out.extend(check_unused_dependencies(&meta)?);
    out.extend(check_pipeline_budget(root)?);
    for path in documentation_files(root)? {
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        out.extend(check_links(root, &path, &text));
    }
    let members: Vec<&str> = graph.keys().map(String::as_str).collect();
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files)?;
    rust_files(&root.join("xtask"), &mut files)?;
    rust_files(&root.join("examples"), &mut files)?;
    rust_files(&root.join("python"), &mut files)?;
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
