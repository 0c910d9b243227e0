//! The checks a user can act on before any work (`--points`, `--fingers`, a writable
//! `--out`), and the file helpers every subcommand shares.

use std::path::Path;

use grasp_pipeline::PipelineError;
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::recon::Reticulum;

/// The I/O error of `path`, as a [`PipelineError::Io`].
pub fn io_err(path: &Path) -> impl Fn(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<(), PipelineError> {
    std::fs::write(path, text).map_err(io_err(path))
}

/// Creates `path` for writing.
pub fn create_file(path: &Path) -> Result<std::fs::File, PipelineError> {
    std::fs::File::create(path).map_err(io_err(path))
}

/// Saves a picture as PNG (the format follows the extension).
pub fn save_png(img: &image::RgbImage, path: &Path) -> Result<(), PipelineError> {
    img.save(path).map_err(|e| PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// The mesh of `--object MESH`, scaled by `--fit-size` when given; without `--object`, the
/// usage error that asks for it or for `--views`.
pub fn load_object(
    object: Option<&Path>,
    fit_size: Option<f64>,
) -> Result<(triangle_mesh::TriangleMesh, &Path), PipelineError> {
    let object = object.ok_or(PipelineError::Usage {
        message: "give the object: --object MESH or --views CAMERA_FILE".into(),
    })?;
    let mut mesh = triangle_mesh::TriangleMesh::load(object)?;
    if let Some(s) = fit_size {
        mesh.fit_size(s)?;
    }
    Ok((mesh, object))
}

/// The hand of `--hand FILE`, or the bundled DEXMART-like hand.
pub fn load_hand(path: Option<&Path>) -> Result<Hand, PipelineError> {
    Ok(match path {
        Some(p) => Hand::from_urdf_file(p, &HandOptions::default())?,
        None => Hand::from_urdf_str(
            grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
            &HandOptions::default(),
        )?,
    })
}

/// `--points` against the reticulum's range.
pub fn check_points(points: usize) -> Result<(), PipelineError> {
    if !(Reticulum::MIN_POINTS..=Reticulum::MAX_POINTS).contains(&points) {
        return Err(PipelineError::Usage {
            message: format!(
                "--points {points}: the reticulum takes {} ..= {} points (the thesis uses 1500)",
                Reticulum::MIN_POINTS,
                Reticulum::MAX_POINTS
            ),
        });
    }
    Ok(())
}

/// `--fingers` against the hand (3 ..= its fingers) and, for the Mirtich–Canny rule
/// (`exactly_three`), exactly 3.
pub fn check_fingers(
    fingers: usize,
    hand: &Hand,
    exactly_three: bool,
) -> Result<(), PipelineError> {
    let available = hand.fingers().len();
    if exactly_three && fingers != 3 {
        return Err(PipelineError::Usage {
            message: format!(
                "--fingers {fingers} with --rule mirtich-canny: the Mirtich-Canny index is \
                 defined for exactly 3 fingers; use --fingers 3 or another --rule"
            ),
        });
    }
    if !(3..=available).contains(&fingers) {
        return Err(PipelineError::Usage {
            message: format!(
                "--fingers {fingers}: expected 3 ..= {available} (this hand has {available} \
                 fingers; fewer than 3 hard-finger contacts are never force closure in 3-D)"
            ),
        });
    }
    Ok(())
}

/// Creates `out` and writes and removes a probe file in it, so an unwritable folder is
/// reported before any computation.
pub fn check_writable(out: &Path) -> Result<(), PipelineError> {
    let fix = |source: std::io::Error| PipelineError::Usage {
        message: format!(
            "--out {}: cannot write there ({source}); choose a writable folder",
            out.display()
        ),
    };
    std::fs::create_dir_all(out).map_err(fix)?;
    let probe = out.join(".grasp-write-probe");
    std::fs::write(&probe, b"").map_err(fix)?;
    std::fs::remove_file(&probe).map_err(fix)?;
    Ok(())
}
