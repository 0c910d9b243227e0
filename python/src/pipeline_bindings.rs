//! The visual grasp of a mesh from Python: [`plan_json`] takes an object request (the JSON
//! of a dataset manifest line: `mesh`, `fit_size`, `hand`, `fingers`, `kcm`, `approach`,
//! `feed`, `points`) and writes the grasp folder as `grasp plan --object` does, returning
//! its `grasp.json`; [`reconstruct_json`] writes and returns `grasp reconstruct`'s
//! `report.json`. Both release the GIL while they run.

use std::path::PathBuf;

use grasp_reports::{ObjectGraspRequest, ReconstructionRequest, plan_object, write_reconstruction};
use pyo3::prelude::*;

use crate::{guarded, to_py_err};

/// Plans the object of `request_json` into the folder `out`; returns `grasp.json`'s content
/// as JSON (status `ok` or `failed` with its reasons; bad input raises).
#[pyfunction]
fn plan_json(py: Python<'_>, request_json: &str, out: PathBuf) -> PyResult<String> {
    let request: ObjectGraspRequest = serde_json::from_str(request_json).map_err(to_py_err)?;
    let file = py.detach(|| guarded(|| plan_object(&request, &out).map_err(to_py_err)))?;
    serde_json::to_string(&file).map_err(to_py_err)
}

/// Reconstructs the object of `request_json` (`mesh`, `fit_size`, `points`, `view_count`,
/// `hull_voxel`) into the folder `out`; returns `report.json`'s content as JSON.
#[pyfunction]
fn reconstruct_json(py: Python<'_>, request_json: &str, out: PathBuf) -> PyResult<String> {
    let request: ReconstructionRequest = serde_json::from_str(request_json).map_err(to_py_err)?;
    let report =
        py.detach(|| guarded(|| write_reconstruction(&request, &out).map_err(to_py_err)))?;
    serde_json::to_string(&report).map_err(to_py_err)
}

/// Adds the functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_json, m)?)?;
    m.add_function(wrap_pyfunction!(reconstruct_json, m)?)?;
    Ok(())
}
