//! The command line's side of the checks before any work: the object of `--object` (or the
//! usage error asking for it). The checks themselves (`--points`, `--fingers`, a writable
//! `--out`) are grasp-reports' (`check_points`, `check_fingers`, `check_writable`), named
//! by the flag.

use std::path::Path;

use grasp_pipeline::PipelineError;

/// The mesh of `--object MESH`, scaled by `--fit-size` when given; without `--object`, the
/// usage error that asks for it or for `--views`.
pub fn load_object(
    object: Option<&Path>,
    fit_size: Option<f64>,
) -> Result<(triangle_mesh::TriangleMesh, &Path), PipelineError> {
    let object = object.ok_or(PipelineError::Usage {
        message: "give the object: --object MESH or --views CAMERA_FILE".into(),
    })?;
    Ok((grasp_reports::load_object(object, fit_size)?, object))
}
