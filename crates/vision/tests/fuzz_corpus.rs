//! Replays the committed fuzz corpora of the vision parsers (`fuzz/corpus/{camera_toml,
//! camera_info_yaml}`, minimised by cargo-fuzz) under `cargo test`: every input parses or
//! gives a `VisionError`, never a panic. (The mesh corpora are replayed by triangle-mesh.)

use std::path::Path;

use repo_fixtures::fuzz_corpus as corpus;
use vision::{CameraModel, load_views_from_str};

#[test]
fn the_camera_fuzz_corpora_parse_or_error() {
    let dir = Path::new("/nonexistent-floatgrasp-fuzz");
    for bytes in corpus("camera_toml") {
        if let Ok(text) = std::str::from_utf8(&bytes) {
            // The images named do not exist: a well-formed file ends in an image error.
            assert!(load_views_from_str(text, &dir.join("cameras.toml"), dir).is_err());
        }
    }
    let mut parsed = 0;
    for bytes in corpus("camera_info_yaml") {
        if let Ok(text) = std::str::from_utf8(&bytes)
            && CameraModel::from_camera_info_yaml(text, grasp_core::Pose::identity()).is_ok()
        {
            parsed += 1;
        }
    }
    assert!(parsed >= 1, "camera_info_yaml: the seed parses");
}
