//! Grasp quality from Python: one request as the JSON of `grasp quality` ([`quality_json`],
//! the same parser and measures as the command line), and a batch of `B` grasps of `k`
//! contacts as numpy arrays ([`quality_batch`]), evaluated in parallel on every core with
//! the GIL released.

use grasp_pipeline::grasp_quality::{
    ContactSpec, MeasuredQuality, QualityMeasure, QualityMeasures, QualityRequest,
    QualityWorkspace, evaluate_requests_measures,
};
use numpy::{IntoPyArray, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::to_py_err;

fn measures_of(measures: Option<&str>) -> PyResult<QualityMeasures> {
    match measures {
        None => Ok(QualityMeasures::FULL_REPORT),
        Some(list) => list
            .parse()
            .map_err(|e| to_py_err(format!("measures {list}: {e}"))),
    }
}

/// The report of one request given as the JSON of `grasp quality` (a JSON string back,
/// with the keys of `grasp quality`'s answer).
#[pyfunction]
#[pyo3(signature = (request_json, measures=None))]
fn quality_json(py: Python<'_>, request_json: &str, measures: Option<&str>) -> PyResult<String> {
    let measures = measures_of(measures)?;
    let request = QualityRequest::from_json(request_json).map_err(to_py_err)?;
    let report = py
        .detach(|| request.evaluate_measures(measures, &mut QualityWorkspace::new()))
        .map_err(to_py_err)?;
    serde_json::to_string(&report).map_err(to_py_err)
}

/// The measures of `B` grasps: `positions` and `normals` `(B, k, 3)` (object frame, m;
/// normals outward), `centers` `(B, 3)`; the other options as in a request, shared by
/// every grasp. Returns a dict of numpy arrays of length `B`, one per field of the measures
/// asked for (NaN, or False for `force_closure`, where the grasp is invalid), plus `valid` (bool) and
/// `errors` (a list of `B` strings, empty where valid).
#[pyfunction]
#[pyo3(signature = (positions, normals, centers, *, contact_model, friction, torsional_friction, cone_edges, planar, plane_normal, measures=None))]
#[allow(clippy::too_many_arguments)]
fn quality_batch<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray3<'py, f64>,
    normals: PyReadonlyArray3<'py, f64>,
    centers: PyReadonlyArray2<'py, f64>,
    contact_model: String,
    friction: f64,
    torsional_friction: f64,
    cone_edges: usize,
    planar: bool,
    plane_normal: [f64; 3],
    measures: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let measures = measures_of(measures)?;
    let p = positions.as_array();
    let n = normals.as_array();
    let c = centers.as_array();
    let (b, k, three) = p.dim();
    if three != 3 || n.dim() != (b, k, 3) || c.dim() != (b, 3) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "expected positions and normals of shape (B, k, 3) and centers (B, 3); got {:?}, \
             {:?} and {:?}",
            p.dim(),
            n.dim(),
            c.dim()
        )));
    }
    let requests: Vec<QualityRequest> = (0..b)
        .map(|g| QualityRequest {
            contacts: (0..k)
                .map(|i| ContactSpec {
                    position: [p[[g, i, 0]], p[[g, i, 1]], p[[g, i, 2]]],
                    normal: [n[[g, i, 0]], n[[g, i, 1]], n[[g, i, 2]]],
                })
                .collect(),
            contact_model: contact_model.clone(),
            friction,
            torsional_friction,
            cone_edges,
            center: [c[[g, 0]], c[[g, 1]], c[[g, 2]]],
            object_radius: None,
            torque_scale: None,
            planar,
            plane_normal,
            linf: false,
        })
        .collect();
    let results = py.detach(|| evaluate_requests_measures(&requests, measures));
    let out = PyDict::new(py);
    type Getter = fn(&MeasuredQuality) -> Option<f64>;
    // The columns follow the measures asked for, whatever the grasps gave (NaN where a
    // grasp is invalid, or where a measure is undefined, e.g. Mirtich-Canny beyond three
    // contacts).
    let floats: [(&str, QualityMeasure, Getter); 7] = [
        ("q1_min_singular_value", QualityMeasure::Q1, |m| {
            m.q1_min_singular_value
        }),
        ("q2_ellipsoid_volume", QualityMeasure::Q2, |m| {
            m.q2_ellipsoid_volume
        }),
        ("q3_epsilon", QualityMeasure::Q3, |m| m.q3_epsilon),
        ("q3_linf_epsilon", QualityMeasure::Q3Linf, |m| {
            m.q3_linf_epsilon
        }),
        ("gws_volume", QualityMeasure::GwsVolume, |m| m.gws_volume),
        ("cei_deg", QualityMeasure::MirtichCanny, |m| m.cei_deg),
        ("eegi_deg", QualityMeasure::MirtichCanny, |m| m.eegi_deg),
    ];
    for (name, measure, get) in floats {
        if measures.contains(measure) {
            let values: Vec<f64> = results
                .iter()
                .map(|r| r.as_ref().ok().and_then(get).unwrap_or(f64::NAN))
                .collect();
            out.set_item(name, values.into_pyarray(py))?;
        }
    }
    if measures.contains(QualityMeasure::ForceClosure) {
        let fc: Vec<bool> = results
            .iter()
            .map(|r| {
                r.as_ref()
                    .ok()
                    .and_then(|m| m.force_closure)
                    .unwrap_or(false)
            })
            .collect();
        out.set_item("force_closure", fc.into_pyarray(py))?;
    }
    let valid: Vec<bool> = results.iter().map(Result::is_ok).collect();
    let errors: Vec<String> = results
        .iter()
        .map(|r| r.as_ref().err().map(|e| e.to_string()).unwrap_or_default())
        .collect();
    out.set_item("valid", valid.into_pyarray(py))?;
    out.set_item("errors", errors)?;
    Ok(out)
}

/// Adds the functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(quality_json, m)?)?;
    m.add_function(wrap_pyfunction!(quality_batch, m)?)?;
    Ok(())
}
