//! `--views CAMERA_FILE [--mask-dir DIR]`: the photos of `grasp plan` and `grasp
//! reconstruct`, loaded into an acquisition.

use std::path::Path;

use grasp_pipeline::{Acquisition, PipelineError, acquisition_from_views, vision};

/// The acquisition of the photos listed in `camera_file` (`vision::load_views`), their
/// silhouettes from the masks in `mask_dir` when given. A `--views` value that is a number
/// and no file is told that `--views` takes a camera file.
pub fn photo_acquisition(
    camera_file: &Path,
    mask_dir: Option<&Path>,
) -> Result<Acquisition, PipelineError> {
    let as_count = camera_file.to_str().and_then(|s| s.parse::<usize>().ok());
    if let (Some(n), false) = (as_count, camera_file.exists()) {
        return Err(PipelineError::Usage {
            message: format!(
                "--views {n}: --views takes a camera file of photos (TOML); the number of \
                 rendered views of a mesh is --view-count {n}"
            ),
        });
    }
    let loaded = vision::load_views(camera_file)?;
    let masks = match mask_dir {
        Some(dir) => Some(vision::load_masks(&loaded, dir)?),
        None => None,
    };
    let photos = acquisition_from_views(loaded)?;
    match masks {
        Some(masks) => photos.with_masks(masks),
        None => Ok(photos),
    }
}
