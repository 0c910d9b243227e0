//! `grasp quality --batch` on arbitrary bytes: one output line per input line.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut out = Vec::new();
    let summary = grasp_quality::evaluate_batch(std::io::Cursor::new(data), &mut out)
        .expect("in-memory I/O cannot fail");
    let lines = out.iter().filter(|&&b| b == b'\n').count();
    assert_eq!(lines, summary.requests);
    assert_eq!(summary.requests, summary.ok + summary.errors);
});
