//! The camera file of real photos (TOML): views or a typed error (the images it names do
//! not exist here, so a well-formed file ends in an image error).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let dir = std::path::Path::new("/nonexistent-floatgrasp-fuzz");
        let _ = vision::load_views_from_str(text, &dir.join("cameras.toml"), dir);
    }
});
