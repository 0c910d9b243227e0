//! The checks a user can act on before any work — the reticulum's size, the number of
//! fingers against the hand, a writable output folder — and the loading of the object mesh
//! and the hand they are checked against. Shared by the `grasp` subcommands (whose flags
//! name the option, e.g. `--fingers`) and by the dataset runner (whose manifest fields do,
//! e.g. `fingers`): each check takes the option's `name` for its message.

use std::path::Path;

use grasp_pipeline::PipelineError;
use grasp_pipeline::hand_model::{Hand, HandOptions};
use grasp_pipeline::recon::Reticulum;
use grasp_pipeline::triangle_mesh::TriangleMesh;

/// The mesh at `object` (OBJ or STL), scaled about its origin so that its largest
/// bounding-box side is `fit_size` metres when given.
pub fn load_object(object: &Path, fit_size: Option<f64>) -> Result<TriangleMesh, PipelineError> {
    let mut mesh = TriangleMesh::load(object)?;
    if let Some(s) = fit_size {
        mesh.fit_size(s)?;
    }
    Ok(mesh)
}

/// The hand of the URDF at `path`, or the bundled DEXMART-like hand.
pub fn load_hand(path: Option<&Path>) -> Result<Hand, PipelineError> {
    Ok(match path {
        Some(p) => Hand::from_urdf_file(p, &HandOptions::default())?,
        None => Hand::from_urdf_str(
            grasp_pipeline::hand_model::DEXMART_LIKE_URDF,
            &HandOptions::default(),
        )?,
    })
}

/// The reticulum's points n_s (option `name`) against its range.
pub fn check_points(name: &str, points: usize) -> Result<(), PipelineError> {
    if !(Reticulum::MIN_POINTS..=Reticulum::MAX_POINTS).contains(&points) {
        return Err(PipelineError::Usage {
            message: format!(
                "{name} {points}: the reticulum takes {} ..= {} points (the thesis uses 1500)",
                Reticulum::MIN_POINTS,
                Reticulum::MAX_POINTS
            ),
        });
    }
    Ok(())
}

/// The number of fingers (option `name`) against the hand (3 ..= its fingers) and, for the
/// Mirtich–Canny rule (`exactly_three`), exactly 3.
pub fn check_fingers(
    name: &str,
    fingers: usize,
    hand: &Hand,
    exactly_three: bool,
) -> Result<(), PipelineError> {
    let available = hand.fingers().len();
    if exactly_three && fingers != 3 {
        return Err(PipelineError::Usage {
            message: format!(
                "{name} {fingers} with the Mirtich-Canny rule: the Mirtich-Canny index is \
                 defined for exactly 3 fingers; use 3 fingers or another rule"
            ),
        });
    }
    if !(3..=available).contains(&fingers) {
        return Err(PipelineError::Usage {
            message: format!(
                "{name} {fingers}: expected 3 ..= {available} (this hand has {available} \
                 fingers; fewer than 3 hard-finger contacts are never force closure in 3-D)"
            ),
        });
    }
    Ok(())
}

/// The gain k_cm (option `name`): finite and ≥ 0.
pub fn check_kcm(name: &str, k_cm: f64) -> Result<(), PipelineError> {
    if !(k_cm.is_finite() && k_cm >= 0.0) {
        return Err(PipelineError::Usage {
            message: format!("{name} {k_cm}: expected a finite value >= 0"),
        });
    }
    Ok(())
}

/// Creates the folder `out` (option `name`) and writes and removes a probe file in it, so
/// an unwritable folder is reported before any computation. The probe's name is unique to
/// the process and the call, so shards of one `grasp batch` starting together in a shared
/// folder do not remove each other's probe.
pub fn check_writable(name: &str, out: &Path) -> Result<(), PipelineError> {
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let fix = |source: std::io::Error| PipelineError::Usage {
        message: format!(
            "{name} {}: cannot write there ({source}); choose a writable folder",
            out.display()
        ),
    };
    std::fs::create_dir_all(out).map_err(fix)?;
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let probe = out.join(format!(".grasp-write-probe-{}-{call}", std::process::id()));
    std::fs::write(&probe, b"").map_err(fix)?;
    std::fs::remove_file(&probe).map_err(fix)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check_writable;

    #[test]
    fn concurrent_checks_of_one_folder_do_not_remove_each_others_probe() {
        // Shards of one batch start together in a shared output folder.
        let dir = std::env::temp_dir().join(format!("grasp_probe_race_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::thread::scope(|s| {
            for _ in 0..8 {
                s.spawn(|| {
                    for _ in 0..200 {
                        check_writable("--out", &dir).unwrap();
                    }
                });
            }
        });
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "a probe was left"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
