//! `floatgrasp._native`, the compiled half of the `floatgrasp` Python package (pyo3, abi3):
//! the grasp-quality indices one grasp at a time and in parallel batches
//! ([`quality_bindings`]), hands from URDF with their kinematics ([`hand_bindings`]), the
//! visual grasp and reconstruction of a mesh ([`pipeline_bindings`]), and the dataset
//! runner's manifest, result logs and merge ([`dataset_bindings`]). The Python package
//! (`floatgrasp/__init__.py`) wraps these in the documented API; every long call releases
//! the GIL, and every Rust error is raised as `floatgrasp.FloatgraspError` with the Rust
//! message.

use pyo3::prelude::*;

mod dataset_bindings;
mod hand_bindings;
mod pipeline_bindings;
mod quality_bindings;

pyo3::create_exception!(
    _native,
    FloatgraspError,
    pyo3::exceptions::PyException,
    "An error of floatgrasp (bad input, an unreadable file, no solution): the message is the \
     Rust library's, naming the field and the fix."
);

/// The Python error of a Rust error: a `FloatgraspError` with its message.
pub(crate) fn to_py_err(e: impl std::fmt::Display) -> PyErr {
    FloatgraspError::new_err(e.to_string())
}

/// Runs `work` and turns a panic inside it into a `FloatgraspError` (an internal error: the
/// libraries return errors for bad input; a panic is a bug to report), so no call of the
/// bindings raises Python's `PanicException`.
pub(crate) fn guarded<T>(work: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        Err(to_py_err(format!(
            "internal error (please report it): {what}"
        )))
    })
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FloatgraspError", m.py().get_type::<FloatgraspError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    quality_bindings::register(m)?;
    hand_bindings::register(m)?;
    pipeline_bindings::register(m)?;
    dataset_bindings::register(m)?;
    Ok(())
}
