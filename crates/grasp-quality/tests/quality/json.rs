//! The JSON contract (docs/conventions.md, File contracts): round trip, every validation error, the batch.

use grasp_quality::{
    BatchError, QualityError, QualityReport, QualityRequest, QualityWorkspace, evaluate_batch,
};

fn disk_request(model: &str) -> String {
    let mut contacts = Vec::new();
    for i in 0..3 {
        let a = std::f64::consts::TAU * i as f64 / 3.0;
        contacts.push(format!(
            r#"{{"position":[{c},{s},0.0],"normal":[{c},{s},0.0]}}"#,
            c = a.cos(),
            s = a.sin()
        ));
    }
    format!(
        r#"{{"contacts":[{}],"contact_model":"{model}","friction":0.5,"cone_edges":8,"center":[0,0,0],"planar":true,"plane_normal":[0,0,1]}}"#,
        contacts.join(",")
    )
}

/// The report's `cei_deg` / `eegi_deg`: three contacts on the unit circle with normals
/// tilted out of the grip plane by 10°, 20°, 30° (ϑⱼ = 80°, 70°, 60°: CEI = 20°) and
/// projected normals 120° apart (EEGI = 0); absent for four contacts and for collinear
/// contacts (grip plane undefined).
#[test]
fn mirtich_canny_fields_for_three_contacts_only() {
    let tilts = [10f64, 20.0, 30.0];
    let mut cs = Vec::new();
    for (i, t) in tilts.iter().enumerate() {
        let a = std::f64::consts::TAU * i as f64 / 3.0;
        let t = t.to_radians();
        cs.push(format!(
            r#"{{"position":[{},{},0.0],"normal":[{},{},{}]}}"#,
            a.cos(),
            a.sin(),
            t.cos() * a.cos(),
            t.cos() * a.sin(),
            t.sin()
        ));
    }
    let text = format!(r#"{{"contacts":[{}],"friction":0.5}}"#, cs.join(","));
    let report = QualityRequest::from_json(&text)
        .unwrap()
        .evaluate(&mut QualityWorkspace::new())
        .unwrap();
    assert!((report.cei_deg.unwrap() - 20.0).abs() < 1e-9, "{report:?}");
    assert!(report.eegi_deg.unwrap().abs() < 1e-9, "{report:?}");
    let json: serde_json::Value = serde_json::to_value(&report).unwrap();
    assert!((json["cei_deg"].as_f64().unwrap() - 20.0).abs() < 1e-9);

    let four = r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]},{"position":[-1,0,0],"normal":[-1,0,0]},{"position":[0,1,0],"normal":[0,1,0]},{"position":[0,-1,0],"normal":[0,-1,0]}]}"#;
    let r = QualityRequest::from_json(four)
        .unwrap()
        .evaluate(&mut QualityWorkspace::new())
        .unwrap();
    assert_eq!((r.cei_deg, r.eegi_deg), (None, None));
    let json = serde_json::to_value(&r).unwrap();
    assert!(json.get("cei_deg").is_none() && json.get("eegi_deg").is_none());

    let collinear = r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]},{"position":[-1,0,0],"normal":[-1,0,0]},{"position":[0,0,0],"normal":[0,1,0]}]}"#;
    let r = QualityRequest::from_json(collinear)
        .unwrap()
        .evaluate(&mut QualityWorkspace::new())
        .unwrap();
    assert_eq!((r.cei_deg, r.eegi_deg), (None, None));
}

#[test]
fn request_round_trip_and_planar_disk_report() {
    let text = disk_request("hard_finger");
    let req = QualityRequest::from_json(&text).unwrap();
    let again: QualityRequest =
        serde_json::from_str(&serde_json::to_string(&req).unwrap()).unwrap();
    assert_eq!(req, again);
    let report = req.evaluate(&mut QualityWorkspace::new()).unwrap();
    assert!((report.q3_epsilon - 0.5).abs() < 1e-10);
    assert!(report.force_closure);
    assert!((report.q1_min_singular_value - 3f64.sqrt()).abs() < 1e-9);
    // Radial normals in the grip plane, 120° apart: the ideal Mirtich–Canny grasp.
    assert!(
        report.cei_deg.unwrap().abs() < 1e-10,
        "{:?}",
        report.cei_deg
    );
    assert!(
        report.eegi_deg.unwrap().abs() < 1e-10,
        "{:?}",
        report.eegi_deg
    );
    let json = serde_json::to_value(&report).unwrap();
    for key in [
        "q1_min_singular_value",
        "q2_ellipsoid_volume",
        "q3_epsilon",
        "force_closure",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert!(json["cei_deg"].as_f64().unwrap().abs() < 1e-10);
    assert!(json["eegi_deg"].as_f64().unwrap().abs() < 1e-10);
    let back: QualityReport = serde_json::from_value(json).unwrap();
    assert_eq!(back, report);
    // Frictionless radial: Q1 = Q2 = Q3 = 0, not force closure.
    let r = QualityRequest::from_json(&disk_request("frictionless"))
        .unwrap()
        .evaluate(&mut QualityWorkspace::new())
        .unwrap();
    assert_eq!(
        (
            r.q1_min_singular_value,
            r.q2_ellipsoid_volume,
            r.q3_epsilon,
            r.force_closure
        ),
        (0.0, 0.0, 0.0, false)
    );
}

fn field_of(text: &str) -> String {
    match QualityRequest::from_json(text).and_then(|r| r.validate().map(|_| ())) {
        Err(QualityError::InvalidInput { field, .. }) => field,
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn every_validation_error_names_its_field() {
    let good = r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]},{"position":[-1,0,0],"normal":[-1,0,0]}]}"#;
    assert!(QualityRequest::from_json(good).unwrap().validate().is_ok());
    assert_eq!(field_of(r#"{"contacts":[]}"#), "contacts");
    assert_eq!(
        field_of(
            r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]},{"position":[0,1,0],"normal":[0,0,0]}]}"#
        ),
        "contacts[1].normal"
    );
    assert_eq!(
        field_of(r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"friction":-0.1}"#),
        "friction"
    );
    assert_eq!(
        field_of(
            r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"contact_model":"sticky"}"#
        ),
        "contact_model"
    );
    assert_eq!(
        field_of(
            r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]},{"position":[1,0,0],"normal":[0,1,0]}]}"#
        ),
        "contacts[1]"
    );
    assert_eq!(
        field_of(r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"cone_edges":2}"#),
        "cone_edges"
    );
    assert_eq!(
        field_of(
            r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"planar":true,"plane_normal":[0,0,0]}"#
        ),
        "plane_normal"
    );
    assert_eq!(
        field_of(r#"{"contacts":[{"position":[1,0,0],"normal":[0,0,1]}],"planar":true}"#),
        "contacts[0].normal"
    );
    assert_eq!(
        field_of(r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"torque_scale":0}"#),
        "torque_scale"
    );
    assert_eq!(
        field_of(r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"object_radius":-1}"#),
        "object_radius"
    );
    assert_eq!(
        field_of(
            r#"{"contacts":[{"position":[1,0,0],"normal":[1,0,0]}],"contact_model":"soft_finger","torsional_friction":-1}"#
        ),
        "torsional_friction"
    );
    // Non-finite numbers cannot be written in JSON; build the request directly.
    let mut req = QualityRequest::from_json(good).unwrap();
    req.contacts[0].normal[2] = f64::NAN;
    assert!(
        matches!(req.validate(), Err(QualityError::InvalidInput { field, .. }) if field == "contacts[0].normal")
    );
    // Unknown fields are rejected by serde.
    let err = QualityRequest::from_json(r#"{"contacts":[],"frcition":0.5}"#).unwrap_err();
    assert!(err.to_string().contains("frcition"), "{err}");
}

#[test]
fn batch_keeps_order_and_reports_bad_lines() {
    let good = disk_request("hard_finger");
    let mut input = String::new();
    for i in 0..9000 {
        match i % 3 {
            0 => input.push_str(&good),
            1 => input.push_str(r#"{"contacts":[]}"#),
            _ => input.push_str("not json"),
        }
        input.push('\n');
        if i == 5 {
            input.push('\n'); // a blank line is skipped
        }
    }
    let mut out = Vec::new();
    let summary = evaluate_batch(input.as_bytes(), &mut out).unwrap();
    assert_eq!(
        (summary.requests, summary.ok, summary.errors),
        (9000, 3000, 6000)
    );
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9000);
    for (i, l) in lines.iter().enumerate() {
        // Input line numbers shift by one after the blank line at index 6.
        let line_no = if i <= 5 { i + 1 } else { i + 2 };
        match i % 3 {
            0 => {
                let r: QualityReport = serde_json::from_str(l).unwrap();
                assert!((r.q3_epsilon - 0.5).abs() < 1e-10);
            }
            1 => {
                let e: BatchError = serde_json::from_str(l).unwrap();
                assert_eq!(e.line, line_no);
                assert!(e.error.contains("contacts"), "{}", e.error);
            }
            _ => {
                let e: BatchError = serde_json::from_str(l).unwrap();
                assert_eq!(e.line, line_no);
                assert!(e.error.contains("json"));
            }
        }
    }
}
