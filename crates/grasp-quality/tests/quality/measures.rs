//! Measure selection (`QualityMeasures`): a selection computes exactly its measures, each
//! equal to the full report's; the full selection's batch is the plain batch, line for line.

use grasp_quality::{
    MeasuredQuality, QualityMeasure, QualityMeasures, QualityReport, QualityRequest,
    QualityWorkspace, evaluate_batch, evaluate_batch_measures, evaluate_requests,
    evaluate_requests_measures,
};

/// `n` 4-contact hard-finger requests with contacts spread over a 5 cm sphere (outward
/// normals), deterministic: some force closure, some not (all on one hemisphere).
fn requests(n: usize) -> Vec<QualityRequest> {
    (0..n)
        .map(|i| {
            let contacts: Vec<String> = (0..4)
                .map(|k| {
                    let a = 0.7 * (i * 4 + k) as f64;
                    let z = ((i * 7 + k * 3) % 11) as f64 / 5.5 - 1.0 + 0.04;
                    let z = if i % 5 == 0 { z.abs() } else { z };
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let nrm = [r * a.cos(), r * a.sin(), z];
                    format!(
                        r#"{{"position":[{},{},{}],"normal":[{},{},{}]}}"#,
                        0.05 * nrm[0],
                        0.05 * nrm[1],
                        0.05 * nrm[2],
                        nrm[0],
                        nrm[1],
                        nrm[2]
                    )
                })
                .collect();
            QualityRequest::from_json(&format!(
                r#"{{"contacts":[{}],"friction":0.5,"cone_edges":8}}"#,
                contacts.join(",")
            ))
            .unwrap()
        })
        .collect()
}

#[test]
fn a_selection_computes_exactly_its_measures_with_the_full_reports_values() {
    let reqs = requests(40);
    let sel: QualityMeasures = "q1,q3,force_closure".parse().unwrap();
    let mut ws = QualityWorkspace::new();
    let (mut closed, mut open) = (0, 0);
    for r in &reqs {
        let full = r.evaluate(&mut ws).unwrap();
        let part = r.evaluate_measures(sel, &mut ws).unwrap();
        assert_eq!(
            part,
            MeasuredQuality {
                q1_min_singular_value: Some(full.q1_min_singular_value),
                q3_epsilon: Some(full.q3_epsilon),
                force_closure: Some(full.force_closure),
                ..MeasuredQuality::default()
            }
        );
        if full.force_closure {
            closed += 1;
        } else {
            open += 1;
        }
        // Q2 alone, the volume alone.
        let q2 = r
            .evaluate_measures(QualityMeasures::NONE.with(QualityMeasure::Q2), &mut ws)
            .unwrap();
        assert_eq!(q2.q2_ellipsoid_volume, Some(full.q2_ellipsoid_volume));
        assert_eq!((q2.q1_min_singular_value, q2.q3_epsilon), (None, None));
        let v = r
            .evaluate_measures(
                QualityMeasures::NONE.with(QualityMeasure::GwsVolume),
                &mut ws,
            )
            .unwrap();
        assert_eq!(v.gws_volume, Some(full.gws_volume));
        assert_eq!(v.force_closure, None);
        // The full selection converts back to the report; a partial one does not.
        let all = r
            .evaluate_measures(QualityMeasures::FULL_REPORT, &mut ws)
            .unwrap();
        assert_eq!(QualityReport::try_from(all).unwrap(), full);
        let e = QualityReport::try_from(part).unwrap_err().to_string();
        assert!(e.contains("q2 was not measured"), "{e}");
    }
    // Both verdicts occur, so the selection's closure is checked both ways.
    assert!(closed > 0 && open > 0, "closed {closed}, open {open}");
}

#[test]
fn q3_linf_is_a_measure_and_still_follows_the_requests_linf() {
    let mut ws = QualityWorkspace::new();
    let reqs = requests(40);
    let r = reqs
        .iter()
        .find(|r| r.evaluate(&mut ws).unwrap().force_closure)
        .unwrap();
    let m = r
        .evaluate_measures(QualityMeasures::NONE.with(QualityMeasure::Q3Linf), &mut ws)
        .unwrap();
    let linf = m.q3_linf_epsilon.unwrap();
    assert!(linf > 0.0 && m.q3_epsilon.is_none());
    let mut asked = r.clone();
    asked.linf = true;
    assert_eq!(asked.evaluate(&mut ws).unwrap().q3_linf_epsilon, Some(linf));
}

#[test]
fn the_full_selections_batch_is_the_plain_batch_and_a_selection_keeps_input_order() {
    let reqs = requests(300);
    let mut input = String::new();
    for (i, r) in reqs.iter().enumerate() {
        input += &serde_json::to_string(r).unwrap();
        input += "\n";
        if i == 7 {
            input += "not json\n";
        }
    }
    let (mut plain, mut full) = (Vec::new(), Vec::new());
    evaluate_batch(input.as_bytes(), &mut plain).unwrap();
    evaluate_batch_measures(input.as_bytes(), &mut full, QualityMeasures::FULL_REPORT).unwrap();
    assert_eq!(
        String::from_utf8(plain).unwrap(),
        String::from_utf8(full).unwrap()
    );

    let sel: QualityMeasures = "q3".parse().unwrap();
    let mut out = Vec::new();
    let s = evaluate_batch_measures(input.as_bytes(), &mut out, sel).unwrap();
    assert_eq!((s.requests, s.ok, s.errors), (301, 300, 1));
    let lines: Vec<&str> = std::str::from_utf8(&out).unwrap().lines().collect();
    assert!(lines[8].contains("\"line\":9"), "{}", lines[8]);
    let lib = evaluate_requests_measures(&reqs, sel);
    let whole = evaluate_requests(&reqs);
    for (k, r) in reqs.iter().enumerate() {
        let line = lines[if k <= 7 { k } else { k + 1 }];
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let q3 = r.evaluate(&mut QualityWorkspace::new()).unwrap().q3_epsilon;
        assert_eq!(v.as_object().unwrap().len(), 1, "{line}");
        assert_eq!(v["q3_epsilon"].as_f64(), Some(q3));
        assert_eq!(lib[k].as_ref().unwrap().q3_epsilon, Some(q3));
        assert_eq!(whole[k].as_ref().unwrap().q3_epsilon, q3);
    }
}
