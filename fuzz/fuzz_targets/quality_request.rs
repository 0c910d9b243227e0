//! A `grasp quality` request: parsed, validated and evaluated; a report (every number
//! finite, Q3 > 0 exactly when force closure) or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(request) = grasp_quality::QualityRequest::from_json(text) else {
        return;
    };
    if let Ok(report) = request.evaluate(&mut grasp_quality::QualityWorkspace::new()) {
        assert!(report.q1_min_singular_value.is_finite());
        assert!(report.q2_ellipsoid_volume.is_finite());
        assert!(report.q3_epsilon.is_finite() && report.q3_epsilon >= 0.0);
        assert!(report.gws_volume.is_finite());
        assert_eq!(report.force_closure, report.q3_epsilon > 0.0);
    }
});
