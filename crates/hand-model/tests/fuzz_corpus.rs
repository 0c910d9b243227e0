//! Replays the `urdf` fuzz target's committed corpus (`fuzz/corpus/urdf`, minimised by
//! cargo-fuzz) through the loader under `cargo test`: every input loads or gives a
//! `HandError`, never a panic — the fuzzer's findings stay fixed without the nightly
//! toolchain.

use std::path::PathBuf;

use hand_model::{Hand, HandOptions};

#[test]
fn the_urdf_fuzz_corpus_loads_or_errors() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/urdf");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    assert!(
        entries.len() >= 4,
        "the corpus holds at least the seed hands"
    );
    let mut loaded = 0;
    for path in &entries {
        let bytes = std::fs::read(path).unwrap();
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(hand) = Hand::from_urdf_str(text, &HandOptions::default())
        {
            let q = hand.mid_configuration();
            hand.link_poses(&q).unwrap();
            loaded += 1;
        }
    }
    // The seed hands (DEXMART-like, coupled, Allegro, Schunk SVH) are among them.
    assert!(loaded >= 4, "{loaded} of {} loaded", entries.len());
}
