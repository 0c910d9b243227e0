//! The URDF loader on arbitrary text: a `Hand` or a `HandError`, never a panic, an abort or
//! unbounded memory.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(hand) = hand_model::Hand::from_urdf_str(text, &hand_model::HandOptions::default())
    {
        // A loaded hand answers its basic queries.
        let q = hand.mid_configuration();
        let _ = hand.link_poses(&q);
    }
});
