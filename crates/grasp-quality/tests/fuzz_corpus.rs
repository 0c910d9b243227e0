//! Replays the committed fuzz corpora of the quality JSON (`fuzz/corpus/quality_request`,
//! `fuzz/corpus/quality_batch`, minimised by cargo-fuzz) under `cargo test`, with the
//! targets' own checks: a report of finite numbers whose Q3 > 0 exactly when force closure,
//! or an error; a batch answers every input line.

use grasp_quality::{QualityRequest, QualityWorkspace, evaluate_batch};
use repo_fixtures::fuzz_corpus as corpus;

#[test]
fn the_quality_request_corpus_reports_or_errors() {
    let mut ws = QualityWorkspace::new();
    let mut reported = 0;
    for bytes in corpus("quality_request") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(request) = QualityRequest::from_json(text) else {
            continue;
        };
        if let Ok(r) = request.evaluate(&mut ws) {
            assert!(r.q1_min_singular_value.is_finite() && r.q2_ellipsoid_volume.is_finite());
            assert!(r.q3_epsilon.is_finite() && r.q3_epsilon >= 0.0 && r.gws_volume.is_finite());
            assert_eq!(r.force_closure, r.q3_epsilon > 0.0);
            reported += 1;
        }
    }
    assert!(reported >= 1, "the seed requests give reports");
}

#[test]
fn the_quality_batch_corpus_answers_every_line() {
    for bytes in corpus("quality_batch") {
        let mut out = Vec::new();
        let summary = evaluate_batch(bytes.as_slice(), &mut out).unwrap();
        assert_eq!(
            out.iter().filter(|&&b| b == b'\n').count(),
            summary.requests
        );
        assert_eq!(summary.requests, summary.ok + summary.errors);
    }
}
