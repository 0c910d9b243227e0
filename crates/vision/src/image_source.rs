//! Real images: PNG/JPEG files plus a camera file, so photos from a real eye-in-hand camera
//! can be fed to the pipeline.
//!
//! The camera file is TOML (paths relative to it):
//!
//! ```toml
//! [camera]                       # intrinsics; or: camera_info = "eye.yaml" (ROS camera_info)
//! fx = 525.0
//! fy = 525.0
//! cx = 319.5
//! cy = 239.5
//! width = 640
//! height = 480
//! distortion = [0.0, 0.0, 0.0, 0.0, 0.0]   # optional plumb_bob k1 k2 p1 p2 k3
//!
//! [[view]]
//! image = "view_00.png"
//! position = [0.0, 0.0, 0.5]               # camera centre in world (m)
//! quaternion = [1.0, 0.0, 0.0, 0.0]        # x y z w of R_world_camera (optical frame)
//! background = "empty/view_00.png"         # optional: the empty table from the same pose
//! ```
//!
//! A colour image (one whose channels differ somewhere by more than a few levels) is kept
//! in colour and segmented against the table's colours
//! ([`extract_colour_silhouette`](crate::extract_colour_silhouette)); a grey one by Otsu's
//! threshold. With `background`, both images are segmented in colour, the empty table
//! pixel by pixel.

use std::path::{Path, PathBuf};

use grasp_core::{Camera, Pose, Quaternion, Translation3, UnitQuaternion};
use image::{GrayImage, RgbImage};
use serde::Deserialize;

use crate::camera_model::{CameraModel, Distortion};
use crate::error::VisionError;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Intrinsics {
    camera_info: Option<PathBuf>,
    fx: Option<f64>,
    fy: Option<f64>,
    cx: Option<f64>,
    cy: Option<f64>,
    width: Option<u32>,
    height: Option<u32>,
    distortion: Option<[f64; 5]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewEntry {
    image: PathBuf,
    position: [f64; 3],
    quaternion: [f64; 4],
    background: Option<PathBuf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    camera: Intrinsics,
    view: Vec<ViewEntry>,
}

/// One `[[view]]` of a camera file: the image, the optional empty-table image from the same
/// pose (paths relative to the camera file) and `T_world_camera`.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFileView {
    /// The image file.
    pub image: String,
    /// The empty-table image file, if any.
    pub background: Option<String>,
    /// The camera's pose, `T_world_camera` (optical frame), world = the table frame.
    pub pose: Pose,
}

/// The camera file (TOML, module docs) of `views` taken with one camera: `[camera]` reads
/// `camera_info` when given (a ROS `camera_info` YAML beside the file, e.g. written by
/// [`CameraModel::to_camera_info_yaml`]), else `camera`'s intrinsics inline; one `[[view]]`
/// per view, the quaternion `[x, y, z, w]` of `R_world_camera` in the optical frame (z
/// forward, x right, y down), positions to the micrometre and quaternions to 9 decimals
/// (re-normalised on reading). [`load_views`] reads it back.
pub fn camera_file_toml(
    camera: &CameraModel,
    camera_info: Option<&str>,
    views: &[CameraFileView],
) -> String {
    let c = &camera.pinhole;
    let mut out = String::from(
        "# floatgrasp camera file: world = the table frame (z up, the table at z = 0), metres\n",
    );
    out.push_str("[camera]\n");
    match camera_info {
        Some(info) => out.push_str(&format!("camera_info = {info:?}\n")),
        None => {
            out.push_str(&format!(
                "fx = {:?}\nfy = {:?}\ncx = {:?}\ncy = {:?}\nwidth = {}\nheight = {}\n",
                c.fx, c.fy, c.cx, c.cy, c.width, c.height
            ));
            if let Distortion::RadialTangential { k1, k2, p1, p2, k3 } = camera.distortion {
                out.push_str(&format!(
                    "distortion = [{k1:?}, {k2:?}, {p1:?}, {p2:?}, {k3:?}]\n"
                ));
            }
        }
    }
    for view in views {
        let t = view.pose.translation.vector;
        let q = view.pose.rotation.quaternion();
        out.push_str(&format!(
            "\n[[view]]\nimage = {:?}\nposition = [{:.6}, {:.6}, {:.6}]\nquaternion = [{:.9}, {:.9}, {:.9}, {:.9}]\n",
            view.image, t.x, t.y, t.z, q.i, q.j, q.k, q.w
        ));
        if let Some(background) = &view.background {
            out.push_str(&format!("background = {background:?}\n"));
        }
    }
    out
}

/// One loaded view: its calibrated camera and images.
#[derive(Debug, Clone)]
pub struct LoadedView {
    /// The camera (intrinsics + pose).
    pub camera: CameraModel,
    /// The image, converted to 8-bit gray.
    pub image: GrayImage,
    /// The image in colour, when it has colour or a `background` (module docs).
    pub colour: Option<RgbImage>,
    /// The empty-table image from the same pose (`background`), in colour.
    pub empty_table: Option<RgbImage>,
    /// The file it was read from.
    pub image_path: PathBuf,
}

/// Whether an RGB image has colour: at least 0.1 % of its pixels have two channels more
/// than 8 levels apart (a grey photo stored as RGB has none).
fn has_colour(image: &RgbImage) -> bool {
    let coloured = image
        .pixels()
        .filter(|p| {
            let [r, g, b] = p.0.map(i16::from);
            (r - g).abs().max((g - b).abs()).max((r - b).abs()) > 8
        })
        .count();
    coloured * 1000 >= image.pixels().len().max(1)
}

/// The object masks a user's own segmentation made for `views`: `dir/<image stem>.png`
/// for each view (e.g. `masks/view_00.png` for `view_00.jpg`), of the image's size, the
/// object bright (> 127) on a dark background; returned as 0 / 255. Errors name the file:
/// a missing or unreadable mask, one of another size, and one with no object pixel or
/// nothing but object.
pub fn load_masks(views: &[LoadedView], dir: &Path) -> Result<Vec<GrayImage>, VisionError> {
    views
        .iter()
        .enumerate()
        .map(|(view, v)| {
            let stem = v
                .image_path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| format!("view_{view:02}"));
            let path = dir.join(format!("{stem}.png"));
            let image_err = |message: String| VisionError::Image {
                path: path.clone(),
                message,
            };
            let mask = image::open(&path)
                .map_err(|e| image_err(format!("{e} (the mask of view {view})")))?
                .to_luma8();
            if mask.dimensions() != v.image.dimensions() {
                return Err(VisionError::ImageSize {
                    view,
                    width: v.image.width(),
                    height: v.image.height(),
                    found_width: mask.width(),
                    found_height: mask.height(),
                });
            }
            let binary = GrayImage::from_fn(mask.width(), mask.height(), |x, y| {
                image::Luma([if mask.get_pixel(x, y)[0] > 127 { 255 } else { 0 }])
            });
            let object = binary.pixels().filter(|p| p[0] == 255).count();
            if object == 0 || object == binary.pixels().len() {
                return Err(image_err(format!(
                    "the mask of view {view} is {}: a mask marks the object bright (> 127) on a dark background",
                    if object == 0 { "all dark (no object)" } else { "all bright (no background)" }
                )));
            }
            Ok(binary)
        })
        .collect()
}

/// Loads every view listed in a camera file (see the module docs). Errors on unreadable
/// files, invalid intrinsics, a non-unit quaternion and images whose size differs from the
/// intrinsics.
pub fn load_views(camera_file: &Path) -> Result<Vec<LoadedView>, VisionError> {
    let io = |source| VisionError::Io {
        path: camera_file.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(camera_file).map_err(io)?.len();
    if size > MAX_CAMERA_FILE_BYTES {
        return Err(VisionError::Parse {
            path: camera_file.to_path_buf(),
            message: format!(
                "{size} bytes: a camera file is at most {MAX_CAMERA_FILE_BYTES} bytes \
                 (MAX_CAMERA_FILE_BYTES)"
            ),
        });
    }
    let text = std::fs::read_to_string(camera_file).map_err(io)?;
    let dir = camera_file.parent().unwrap_or(Path::new("."));
    load_views_from_str(&text, camera_file, dir)
}

/// Largest camera file (and ROS `camera_info` file) read: 1 MiB.
pub const MAX_CAMERA_FILE_BYTES: u64 = 1 << 20;

/// [`load_views`] on the camera file's text `text` (named `camera_file` in errors), with
/// image and `camera_info` paths relative to `dir`. At most [`crate::MAX_VIEWS`] views;
/// each image's header is checked against the intrinsics' size before it is decoded.
pub fn load_views_from_str(
    text: &str,
    camera_file: &Path,
    dir: &Path,
) -> Result<Vec<LoadedView>, VisionError> {
    let parse = |message: String| VisionError::Parse {
        path: camera_file.to_path_buf(),
        message,
    };
    let file: CameraFile = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
    if file.view.len() > crate::MAX_VIEWS {
        return Err(parse(format!(
            "{} views; at most {} (MAX_VIEWS)",
            file.view.len(),
            crate::MAX_VIEWS
        )));
    }
    let base = match &file.camera.camera_info {
        Some(info) => CameraModel::from_camera_info_file(&dir.join(info), Pose::identity())?,
        None => {
            let need = |v: Option<f64>, name: &str| {
                v.ok_or_else(|| parse(format!("[camera] needs `{name}` (or `camera_info`)")))
            };
            let c = &file.camera;
            let w = c
                .width
                .ok_or_else(|| parse("[camera] needs `width`".into()))?;
            let h = c
                .height
                .ok_or_else(|| parse("[camera] needs `height`".into()))?;
            let pinhole = Camera::new(
                need(c.fx, "fx")?,
                need(c.fy, "fy")?,
                need(c.cx, "cx")?,
                need(c.cy, "cy")?,
                w,
                h,
                Pose::identity(),
            )?;
            let distortion = match c.distortion {
                Some(d) if d.iter().any(|v| *v != 0.0) => {
                    if d.iter().any(|v| !v.is_finite()) {
                        return Err(parse("non-finite distortion coefficient".into()));
                    }
                    Distortion::RadialTangential {
                        k1: d[0],
                        k2: d[1],
                        p1: d[2],
                        p2: d[3],
                        k3: d[4],
                    }
                }
                _ => Distortion::None,
            };
            CameraModel {
                pinhole,
                distortion,
            }
        }
    };
    if file.view.is_empty() {
        return Err(VisionError::TooFewViews {
            operation: "loading views",
            needed: 1,
            found: 0,
        });
    }
    let mut out = Vec::with_capacity(file.view.len());
    for (view, entry) in file.view.iter().enumerate() {
        let [x, y, z, w] = entry.quaternion;
        let q = Quaternion::new(w, x, y, z);
        if entry
            .position
            .iter()
            .chain(entry.quaternion.iter())
            .any(|v| !v.is_finite())
            || (q.norm() - 1.0).abs() > 1e-6
        {
            return Err(parse(format!(
                "view {view}: position must be finite and quaternion a unit [x, y, z, w]"
            )));
        }
        let pose = Pose::from_parts(
            Translation3::new(entry.position[0], entry.position[1], entry.position[2]),
            UnitQuaternion::new_normalize(q),
        );
        let path = dir.join(&entry.image);
        let img = read_image(&path, view, &base)?;
        let empty_table = match &entry.background {
            Some(b) => Some(read_image(&dir.join(b), view, &base)?.to_rgb8()),
            None => None,
        };
        let rgb = img.to_rgb8();
        let colour = (empty_table.is_some() || has_colour(&rgb)).then_some(rgb);
        let img = img.to_luma8();
        let camera = CameraModel {
            pinhole: Camera::new(
                base.pinhole.fx,
                base.pinhole.fy,
                base.pinhole.cx,
                base.pinhole.cy,
                base.pinhole.width,
                base.pinhole.height,
                pose,
            )?,
            distortion: base.distortion,
        };
        if img.dimensions() != (camera.pinhole.width, camera.pinhole.height) {
            return Err(VisionError::ImageSize {
                view,
                width: camera.pinhole.width,
                height: camera.pinhole.height,
                found_width: img.width(),
                found_height: img.height(),
            });
        }
        out.push(LoadedView {
            camera,
            image: img,
            colour,
            empty_table,
            image_path: path,
        });
    }
    Ok(out)
}

/// Reads the image at `path` for view `view`, its header checked against `base`'s size
/// before it is decoded (a forged header cannot make it allocate).
fn read_image(
    path: &Path,
    view: usize,
    base: &CameraModel,
) -> Result<image::DynamicImage, VisionError> {
    let image_err = |e: &dyn std::fmt::Display| VisionError::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let (found_width, found_height) = image::ImageReader::open(path)
        .map_err(|e| image_err(&e))?
        .with_guessed_format()
        .map_err(|e| image_err(&e))?
        .into_dimensions()
        .map_err(|e| image_err(&e))?;
    if (found_width, found_height) != (base.pinhole.width, base.pinhole.height) {
        return Err(VisionError::ImageSize {
            view,
            width: base.pinhole.width,
            height: base.pinhole.height,
            found_width,
            found_height,
        });
    }
    image::open(path).map_err(|e| image_err(&e))
}
