//! # repo-fixtures
//!
//! Where the repository keeps its committed test data, for the workspace's tests, benches
//! and bench report (never a dependency of a library a user links):
//!
//! - [`fixture`]: a file under `fixtures/` — the bundled scenes, the photo set, and
//!   `fixtures/third_party/` (real hands and objects, each with its attribution);
//! - [`bundled_hand`]: a hand hand-model compiles in (`crates/hand-model/hands/`);
//! - [`fuzz_corpus`]: the minimised inputs of one cargo-fuzz target under `fuzz/corpus/`,
//!   which the crates' tests replay on stable.
//!
//! The paths are resolved from this crate's place in the workspace (`crates/repo-fixtures`),
//! so they hold in any checkout and from any working directory.

use std::path::{Path, PathBuf};

/// The repository root (the workspace directory).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `fixtures/<rel>` (the path is returned whether or not the file exists).
pub fn fixture(rel: &str) -> PathBuf {
    repo_root().join("fixtures").join(rel)
}

/// One of the hands hand-model bundles, `crates/hand-model/hands/<file>` (the DEXMART-like
/// hands; they live in that crate because it compiles them in).
pub fn bundled_hand(file: &str) -> PathBuf {
    repo_root().join("crates/hand-model/hands").join(file)
}

/// `fixtures/<rel>` as a string, for a command line.
pub fn fixture_arg(rel: &str) -> String {
    fixture(rel).display().to_string()
}

/// Every file of `fuzz/corpus/<target>/`, in file-name order.
///
/// # Panics
/// When the corpus folder cannot be read or is empty, or a file cannot be read: a test
/// that replays a corpus must not pass on a missing one.
pub fn fuzz_corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = repo_root().join("fuzz/corpus").join(target);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            e.unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
                .path()
        })
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "{target}: empty corpus");
    paths
        .iter()
        .map(|p| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixtures_and_corpora_are_found() {
        assert!(fixture("third_party").is_dir());
        assert!(bundled_hand("dexmart_like.urdf").is_file());
        assert!(repo_root().join("Cargo.toml").is_file());
        assert!(!fuzz_corpus("urdf").is_empty());
    }

    #[test]
    #[should_panic(expected = "no_such_target")]
    fn a_missing_corpus_is_a_failure() {
        fuzz_corpus("no_such_target");
    }
}
