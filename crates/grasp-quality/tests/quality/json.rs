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
fn batch_keeps_order_and_answers_every_line() {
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
            input.push('\n'); // a blank line gets its own answer
        }
    }
    let mut out = Vec::new();
    let summary = evaluate_batch(input.as_bytes(), &mut out).unwrap();
    assert_eq!(
        (summary.requests, summary.ok, summary.errors),
        (9001, 3000, 6001)
    );
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9001);
    for (k, l) in lines.iter().enumerate() {
        // Output line k answers input line k + 1; the blank line is input line 7.
        let line_no = k + 1;
        if line_no == 7 {
            let e: BatchError = serde_json::from_str(l).unwrap();
            assert_eq!(e.line, 7);
            assert!(e.error.contains("blank line"), "{}", e.error);
            continue;
        }
        let i = if line_no < 7 { k } else { k - 1 };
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

/// A byte-order mark on the first line is skipped; CRLF line ends are read; a line over
/// `MAX_BATCH_LINE_BYTES` and a line that is not UTF-8 get error answers without stopping
/// the batch; the answers stay one per input line.
#[test]
fn batch_tolerates_a_bom_crlf_and_answers_long_and_binary_lines() {
    use grasp_quality::MAX_BATCH_LINE_BYTES;
    let good = disk_request("hard_finger");
    let mut input: Vec<u8> = Vec::new();
    input.extend_from_slice("\u{feff}".as_bytes());
    input.extend_from_slice(good.as_bytes());
    input.extend_from_slice(b"\r\n");
    input.extend(std::iter::repeat_n(b' ', MAX_BATCH_LINE_BYTES + 10));
    input.push(b'\n');
    input.extend_from_slice(&[0xff, 0xfe, 0x00, b'{']);
    input.push(b'\n');
    input.extend_from_slice(good.as_bytes()); // no final newline
    let mut out = Vec::new();
    let summary = evaluate_batch(input.as_slice(), &mut out).unwrap();
    assert_eq!((summary.requests, summary.ok, summary.errors), (4, 2, 2));
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    for k in [0, 3] {
        let r: QualityReport = serde_json::from_str(lines[k]).unwrap();
        assert!((r.q3_epsilon - 0.5).abs() < 1e-10);
    }
    let long: BatchError = serde_json::from_str(lines[1]).unwrap();
    assert_eq!(long.line, 2);
    assert!(
        long.error.contains("MAX_BATCH_LINE_BYTES"),
        "{}",
        long.error
    );
    let binary: BatchError = serde_json::from_str(lines[2]).unwrap();
    assert_eq!(binary.line, 3);
    assert!(binary.error.contains("UTF-8"), "{}", binary.error);
}

/// Every resource a request can make large is bounded, and the error names the limit:
/// contacts, cone edges, primitive wrenches (contacts × cone edges), friction.
#[test]
fn request_sizes_and_friction_are_bounded() {
    use grasp_quality::{MAX_CONE_EDGES, MAX_CONTACTS, MAX_FRICTION, MAX_PRIMITIVE_WRENCHES};
    let sphere = |n: usize| -> Vec<serde_json::Value> {
        (0..n)
            .map(|i| {
                let z = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                let t = 2.399_963 * i as f64;
                let r = (1.0 - z * z).sqrt();
                let p = [r * t.cos(), r * t.sin(), z];
                serde_json::json!({"position": p, "normal": p})
            })
            .collect()
    };
    let request = |v: serde_json::Value| QualityRequest::from_json(&v.to_string()).unwrap();
    let field_of = |r: &QualityRequest| match r.validate() {
        Err(QualityError::InvalidInput { field, reason }) => (field, reason),
        other => panic!("expected an invalid-input error, got {other:?}"),
    };
    // cone_edges 1 000 000 with 6 contacts (was: killed at 22 GB).
    let (field, reason) = field_of(&request(
        serde_json::json!({"contacts": sphere(6), "cone_edges": 1_000_000}),
    ));
    assert_eq!(field, "cone_edges");
    assert!(reason.contains("MAX_CONE_EDGES"), "{reason}");
    // 200 000 contacts (was: killed at 24 GB).
    let (field, reason) = field_of(&request(serde_json::json!({"contacts": sphere(200_000)})));
    assert_eq!(field, "contacts");
    assert!(reason.contains("MAX_CONTACTS"), "{reason}");
    // Within each bound but not their product.
    let (field, reason) = field_of(&request(
        serde_json::json!({"contacts": sphere(MAX_CONTACTS), "cone_edges": MAX_CONE_EDGES}),
    ));
    assert_eq!(field, "contacts");
    assert!(reason.contains("MAX_PRIMITIVE_WRENCHES"), "{reason}");
    // At the product's bound it is evaluated.
    let n = MAX_PRIMITIVE_WRENCHES / 32;
    let ok = request(serde_json::json!({"contacts": sphere(n), "cone_edges": 32, "planar": false}));
    let report = ok
        .evaluate(&mut grasp_quality::QualityWorkspace::new())
        .unwrap();
    assert!(report.force_closure && report.q3_epsilon > 0.0);
    // μ = 10¹² (was: Q3 7.3e11).
    let (field, reason) = field_of(&request(
        serde_json::json!({"contacts": sphere(3), "friction": 1e12}),
    ));
    assert_eq!(field, "friction");
    assert!(reason.contains("MAX_FRICTION"), "{reason}");
    assert!(
        request(serde_json::json!({"contacts": sphere(3), "friction": MAX_FRICTION}))
            .validate()
            .is_ok()
    );
}

/// Every reported number is finite: requests at the edge of f64's range give a report of
/// finite numbers or an error, never a `null` in the JSON.
#[test]
fn reports_never_carry_non_finite_numbers() {
    for scale in [1e-150, 1e-9, 1.0, 1e9, 1e100, 1e150, 1e200, 1e300] {
        let p = |x: f64, y: f64, z: f64| [x * scale, y * scale, z * scale];
        let v = serde_json::json!({
            "contacts": [
                {"position": p(1.0, 0.0, 0.0), "normal": [1.0, 0.0, 0.0]},
                {"position": p(-0.5, 0.866, 0.0), "normal": [-0.5, 0.866, 0.0]},
                {"position": p(-0.5, -0.866, 0.0), "normal": [-0.5, -0.866, 0.0]},
                {"position": p(0.0, 0.0, 1.0), "normal": [0.0, 0.0, 1.0]},
            ],
            "planar": false
        });
        let r = QualityRequest::from_json(&v.to_string()).unwrap();
        if let Ok(report) = r.evaluate(&mut grasp_quality::QualityWorkspace::new()) {
            let json = serde_json::to_string(&report).unwrap();
            assert!(!json.contains("null"), "scale {scale}: {json}");
            assert_eq!(
                report.force_closure,
                report.q3_epsilon > 0.0,
                "scale {scale}"
            );
        }
    }
}

/// The centre of mass 10⁶ m from the contacts: Q3 and force closure agree (Q3 was 3.5e-7
/// with `force_closure: false`).
#[test]
fn a_far_centre_keeps_q3_and_force_closure_in_agreement() {
    let mut req = QualityRequest::from_json(&disk_request("hard_finger")).unwrap();
    for center in [[1e6, 0.0, 0.0], [0.0, 1e6, 1e6], [-1e9, 0.0, 0.0]] {
        req.center = center;
        let report = req.evaluate(&mut QualityWorkspace::new()).unwrap();
        assert_eq!(
            report.force_closure,
            report.q3_epsilon > 0.0,
            "{center:?}: {report:?}"
        );
        assert!(report.q3_epsilon.is_finite() && report.q1_min_singular_value.is_finite());
    }
}
