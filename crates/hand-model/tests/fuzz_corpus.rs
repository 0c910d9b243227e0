//! Replays the `urdf` fuzz target's committed corpus (`fuzz/corpus/urdf`, minimised by
//! cargo-fuzz) through the loader under `cargo test`: every input loads or gives a
//! `HandError`, never a panic — the fuzzer's findings stay fixed without the nightly
//! toolchain.

use hand_model::{Hand, HandOptions};

#[test]
fn the_urdf_fuzz_corpus_loads_or_errors() {
    let entries = repo_fixtures::fuzz_corpus("urdf");
    assert!(
        entries.len() >= 4,
        "the corpus holds at least the seed hands"
    );
    let mut loaded = 0;
    for bytes in &entries {
        if let Ok(text) = std::str::from_utf8(bytes)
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
