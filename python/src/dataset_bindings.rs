//! The dataset runner from Python (grasp-dataset), so that an engine such as Ray writes
//! the same output as `grasp batch`: the manifest's entries ([`manifest_entries`]), one
//! entry planned into a result line ([`plan_manifest_line`], run in the workers), a
//! writer's result log held by the driver ([`PyResultLog`]: resumable, one flushed line per
//! object), the keys already done ([`done_keys`]) and the merge ([`merge_json`]).

use std::path::PathBuf;

use grasp_dataset::{ResultLog, merge, parse_entry, plan_entry, read_keys, read_manifest};
use pyo3::prelude::*;

use crate::to_py_err;

/// The manifest's objects as `(index, first_index, key, line)`: `first_index` the index of
/// the first line with the same key (a repeated object is planned once), `line` the
/// entry's fields as written (JSON), for [`plan_manifest_line`].
#[pyfunction]
fn manifest_entries(
    py: Python<'_>,
    path: PathBuf,
) -> PyResult<Vec<(usize, usize, String, String)>> {
    let entries = py.detach(|| read_manifest(&path)).map_err(to_py_err)?;
    entries
        .into_iter()
        .map(|e| {
            let line = serde_json::to_string(&e.fields).map_err(to_py_err)?;
            Ok((e.index, e.first_index, e.key, line))
        })
        .collect()
}

/// Plans the manifest line `line` (object `index`; relative paths from `base_dir`) into
/// `out/objects/KEY`; returns its result line (JSON). Never raises for the object itself:
/// an object that cannot be planned is a result with status `error`.
#[pyfunction]
fn plan_manifest_line(
    py: Python<'_>,
    line: &str,
    index: usize,
    base_dir: PathBuf,
    out: PathBuf,
) -> PyResult<String> {
    let entry = parse_entry(line, index, &base_dir).map_err(to_py_err)?;
    let result = py.detach(|| crate::guarded(|| Ok(plan_entry(&entry, &out))))?;
    serde_json::to_string(&result).map_err(to_py_err)
}

/// The keys of every object some result log of `out` holds.
#[pyfunction]
fn done_keys(py: Python<'_>, out: PathBuf) -> PyResult<Vec<String>> {
    let keys = py.detach(|| read_keys(&out)).map_err(to_py_err)?;
    let mut keys: Vec<String> = keys.into_iter().collect();
    keys.sort();
    Ok(keys)
}

/// Merges the result logs of `out` into `results.jsonl` and `results.parquet`; returns the
/// summary as JSON (with `missing` when `manifest` is given).
#[pyfunction]
#[pyo3(signature = (out, manifest=None))]
fn merge_json(py: Python<'_>, out: PathBuf, manifest: Option<PathBuf>) -> PyResult<String> {
    let summary = py
        .detach(|| merge(&out, manifest.as_deref()))
        .map_err(to_py_err)?;
    serde_json::to_string(&summary).map_err(to_py_err)
}

/// One writer's result log (`out/part-WRITER.jsonl`), held open and locked until
/// [`PyResultLog::close`]: opening it cuts off a torn last line.
#[pyclass(name = "ResultLog", module = "floatgrasp._native")]
pub struct PyResultLog {
    log: Option<ResultLog>,
    keys: Vec<String>,
}

#[pymethods]
impl PyResultLog {
    /// Opens (creating) writer `writer`'s log in `out`.
    #[new]
    fn new(py: Python<'_>, out: PathBuf, writer: &str) -> PyResult<Self> {
        let (log, keys) = py
            .detach(|| ResultLog::open(&out, writer))
            .map_err(to_py_err)?;
        Ok(Self {
            log: Some(log),
            keys,
        })
    }

    /// The keys of the results this log held when it was opened.
    #[getter]
    fn keys(&self) -> Vec<String> {
        self.keys.clone()
    }

    /// The log's file.
    #[getter]
    fn path(&self) -> PyResult<String> {
        Ok(self.open_log()?.path().display().to_string())
    }

    /// Appends one result line (as [`plan_manifest_line`] returns it), flushed to disk.
    fn append_line(&mut self, py: Python<'_>, line: &str) -> PyResult<()> {
        match self.log.as_mut() {
            Some(log) => py.detach(|| log.append_line(line)).map_err(to_py_err),
            None => Err(to_py_err("the result log is closed")),
        }
    }

    /// Releases the log (and its lock).
    fn close(&mut self) {
        self.log = None;
    }
}

impl PyResultLog {
    fn open_log(&self) -> PyResult<&ResultLog> {
        self.log
            .as_ref()
            .ok_or_else(|| to_py_err("the result log is closed"))
    }
}

/// Adds the functions and the class to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(manifest_entries, m)?)?;
    m.add_function(wrap_pyfunction!(plan_manifest_line, m)?)?;
    m.add_function(wrap_pyfunction!(done_keys, m)?)?;
    m.add_function(wrap_pyfunction!(merge_json, m)?)?;
    m.add_class::<PyResultLog>()?;
    Ok(())
}
