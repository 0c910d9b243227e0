//! The visual preshape (thesis Sec. 3.2): detection on a top view, the acquisition stations,
//! silhouettes, the centre estimate, the bounding-box polyhedron and the enlarged ellipsoid —
//! everything before the elastic surface starts to move.

use std::time::Instant;

use rayon::prelude::*;

use grasp_core::{Camera, Point3, Vector3};
use preshape::{Preshape, PreshapeParams, ViewCone};
use serde::Serialize;
use triangle_mesh::TriangleMesh;
use vision::{
    CameraModel, RenderedView, SceneParams, Shadow, Silhouette, SilhouetteParams, StationParams,
    Triangulation,
};

use crate::error::PipelineError;

/// Intrinsics of the simulated eye-in-hand camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraIntrinsics {
    /// Focal length (pixels, both axes; default 525).
    pub focal: f64,
    /// Image width (pixels, default 640).
    pub width: u32,
    /// Image height (pixels, default 480).
    pub height: u32,
}

impl Default for CameraIntrinsics {
    fn default() -> Self {
        Self {
            focal: 525.0,
            width: 640,
            height: 480,
        }
    }
}

/// Parameters of [`visual_preshape`]; `Default` gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisualPreshapeParams {
    /// Camera intrinsics.
    pub camera: CameraIntrinsics,
    /// Height of the detection (top) view above the table (m, default 0.5).
    pub detection_height: f64,
    /// Height above the table at which the acquisition circles aim before the centre is
    /// known (m, default 0.08).
    pub aim_height: f64,
    /// Station layout (default: 13 views).
    pub stations: StationParams,
    /// Scene rendering (noise, blur, shadow on the table).
    pub scene: SceneParams,
    /// Silhouette extraction.
    pub silhouette: SilhouetteParams,
    /// Polyhedron and enlargement parameters.
    pub preshape: PreshapeParams,
    /// Pixels added around each bounding box before its planes are built (default 1.5).
    pub bbox_margin_px: f64,
}

impl Default for VisualPreshapeParams {
    fn default() -> Self {
        Self {
            camera: CameraIntrinsics::default(),
            detection_height: 0.5,
            aim_height: 0.08,
            stations: StationParams::default(),
            scene: SceneParams::default(),
            silhouette: SilhouetteParams::default(),
            preshape: PreshapeParams::default(),
            bbox_margin_px: 1.5,
        }
    }
}

/// Wall-clock timings (ms).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct PreshapeTimings {
    /// Rendering the synthetic views (not part of the vision budget).
    pub render: f64,
    /// Silhouettes, bounding boxes, triangulation.
    pub vision: f64,
    /// Halfspaces, polyhedron, moments, ellipsoid, enlargement.
    pub preshape: f64,
    /// vision + preshape.
    pub total: f64,
}

/// Everything the visual preshape produced.
#[derive(Debug, Clone)]
pub struct VisualPreshape {
    /// The acquisition cameras (13 by default).
    pub cameras: Vec<CameraModel>,
    /// Their rendered views.
    pub views: Vec<RenderedView>,
    /// Their silhouettes.
    pub silhouettes: Vec<Silhouette>,
    /// The centre estimate (least-squares triangulation of the centroid rays).
    pub centroid: Triangulation,
    /// Where detection put the object on the table.
    pub detected_table_point: Point3,
    /// The preshape.
    pub preshape: Preshape,
    /// Timings.
    pub timing_ms: PreshapeTimings,
}

fn camera_at(
    intr: &CameraIntrinsics,
    pose: grasp_core::Pose,
) -> Result<CameraModel, PipelineError> {
    let w = f64::from(intr.width);
    let h = f64::from(intr.height);
    Ok(CameraModel::pinhole(
        Camera::new(
            intr.focal,
            intr.focal,
            w / 2.0,
            h / 2.0,
            intr.width,
            intr.height,
            pose,
        )
        .map_err(vision::VisionError::from)?,
    ))
}

/// Where the silhouettes of an [`Acquisition`] come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewSegmentation {
    /// Extracted from each view's image (`vision::view_silhouette`: in colour when the view
    /// has colour); a rendered view's exact mask is ground truth and never used.
    #[default]
    FromImages,
    /// The user's own masks, in each view's `mask` ([`Acquisition::with_masks`]).
    GivenMasks,
}

/// The acquisition of a synthetic scene or of photos: the cameras, their views, where the
/// object stands on the table, and where the silhouettes come from.
#[derive(Debug, Clone)]
pub struct Acquisition {
    /// The acquisition cameras.
    pub cameras: Vec<CameraModel>,
    /// Their views (rendered, or photos with an empty or given mask).
    pub views: Vec<RenderedView>,
    /// Where detection put the object on the table.
    pub detected_table_point: Point3,
    /// Rendering time (ms; not part of the vision budget).
    pub render_ms: f64,
    /// Where the silhouettes come from.
    pub segmentation: ViewSegmentation,
}

impl Acquisition {
    /// The acquisition with the user's masks (one per view, the view's size, object 255)
    /// as its silhouettes' source instead of the images. Errors on a count or size that
    /// differs from the views'.
    pub fn with_masks(mut self, masks: Vec<vision::GrayImage>) -> Result<Self, PipelineError> {
        if masks.len() != self.views.len() {
            return Err(PipelineError::Usage {
                message: format!(
                    "{} masks for {} views: one mask per view",
                    masks.len(),
                    self.views.len()
                ),
            });
        }
        for (i, (v, m)) in self.views.iter_mut().zip(masks).enumerate() {
            if m.dimensions() != v.image.dimensions() {
                return Err(PipelineError::Usage {
                    message: format!(
                        "the mask of view {i} is {}x{} pixels, its image {}x{}",
                        m.width(),
                        m.height(),
                        v.image.width(),
                        v.image.height()
                    ),
                });
            }
            v.mask = m;
        }
        self.segmentation = ViewSegmentation::GivenMasks;
        Ok(self)
    }

    /// The vision stage on this acquisition: [`segment_views`] on the images, or on the
    /// given masks.
    pub fn segment(
        &self,
        params: &VisualPreshapeParams,
    ) -> Result<(Vec<Silhouette>, Triangulation), PipelineError> {
        let views: Vec<RenderedView> = match self.segmentation {
            ViewSegmentation::FromImages => {
                return segment_views(&self.cameras, &self.views, params);
            }
            ViewSegmentation::GivenMasks => self
                .views
                .iter()
                .map(|v| RenderedView::photo(v.mask.clone()))
                .collect(),
        };
        segment_views(&self.cameras, &views, params)
    }
}

/// Smallest largest-side (m) of an object the camera stations and the hand can work with.
pub const MIN_OBJECT_SIZE: f64 = 0.015;

/// Checks, before anything is rendered, that `mesh` (`world`, m) on a table at
/// `table_height` can be seen by the camera stations of `params`: the top view sees its
/// whole footprint, and from every acquisition station the object's bounding sphere (about
/// its bounding box's centre, through its farthest vertex) fits in the image. The
/// error names the measured size, the largest that fits and the fix (`--fit-size`; a mesh
/// in millimetres is a thousand times too big). Objects smaller than [`MIN_OBJECT_SIZE`]
/// are refused too.
pub fn check_object_fits(
    mesh: &TriangleMesh,
    table_height: f64,
    params: &VisualPreshapeParams,
) -> Result<(), PipelineError> {
    let (lo, hi) = mesh.bounds();
    let extent = hi - lo;
    let largest = extent.max();
    if !largest.is_finite() {
        return Err(PipelineError::Usage {
            message: "the object's bounding box is not finite".into(),
        });
    }
    let half_fov =
        (f64::from(params.camera.width.min(params.camera.height)) / 2.0 / params.camera.focal)
            .atan();
    // The largest bounding sphere every station sees whole, with a 10 % margin.
    let centre = nalgebra::center(&lo, &hi);
    let aim = Point3::new(centre.x, centre.y, table_height + params.aim_height);
    let stations = vision::acquisition_stations(&aim, &params.stations)?;
    let mut fits = f64::INFINITY;
    for s in &stations {
        let d = (s.camera_pose.translation.vector - centre.coords).norm();
        fits = fits.min(d * half_fov.sin());
    }
    let radius = mesh
        .vertices
        .iter()
        .map(|v| (v - centre).norm())
        .fold(0.0, f64::max);
    let hint = |what: &str| {
        format!(
            "the object's largest side is {largest:.3} m ({:.3} x {:.3} x {:.3} m, diagonal \
             {:.3} m): {what}; the camera stations see objects within a sphere of about \
             {:.2} m diameter, and the hand grasps objects from {MIN_OBJECT_SIZE} m. Is the \
             mesh in millimetres or another unit? Scale it with --fit-size 0.15 (metres)",
            extent.x,
            extent.y,
            extent.z,
            extent.norm(),
            2.0 * fits
        )
    };
    if radius > fits {
        return Err(PipelineError::Usage {
            message: hint("too big for the camera stations"),
        });
    }
    if largest < MIN_OBJECT_SIZE {
        return Err(PipelineError::Usage {
            message: hint("too small to see and grasp"),
        });
    }
    // The top view, straight down from `detection_height` above the origin, must see the
    // whole footprint.
    let reach = params.detection_height * half_fov.tan() * 0.95;
    let far = [lo.x, hi.x, lo.y, hi.y]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    if far > reach {
        return Err(PipelineError::Usage {
            message: format!(
                "the object spans x {:.3}..{:.3}, y {:.3}..{:.3} m but the top view that finds \
                 it sees only |x|, |y| <= {reach:.2} m around the world origin: place the \
                 mesh near the origin (its own frame is the world frame)",
                lo.x, hi.x, lo.y, hi.y
            ),
        });
    }
    Ok(())
}

/// Detection and acquisition on a synthetic scene: `mesh` in `world` on a table at `z =
/// table_height`, seen by the eye-in-hand camera. A top view from `detection_height` above
/// the world origin finds the object (blob analysis); the camera is centred over the blob
/// (Sec. 3.2), the stations are laid around the table point raised by `aim_height`, and
/// their views are rendered.
pub fn acquire_views(
    mesh: &TriangleMesh,
    table_height: f64,
    params: &VisualPreshapeParams,
) -> Result<Acquisition, PipelineError> {
    check_object_fits(mesh, table_height, params)?;
    let mut scene = params.scene;
    if let Shadow::OnPlane { darkening, .. } = scene.shadow {
        scene.shadow = Shadow::OnPlane {
            height: table_height,
            darkening,
        };
    }
    let top = vision::look_at(
        &Point3::new(0.0, 0.0, table_height + params.detection_height),
        &Point3::new(0.0, 0.0, table_height),
    )?;
    let top_cam = camera_at(&params.camera, top)?;
    let top_view = vision::render_views(mesh, &[top_cam], &scene)?;
    let detection =
        vision::detect_object(&top_view[0], &top_cam, table_height, &params.silhouette)?;
    let aim = detection.table_point + Vector3::z() * params.aim_height;
    let stations = vision::acquisition_stations(&aim, &params.stations)?;
    let cameras = stations
        .iter()
        .map(|s| camera_at(&params.camera, s.camera_pose))
        .collect::<Result<Vec<_>, _>>()?;
    let t0 = Instant::now();
    let views = vision::render_views(mesh, &cameras, &scene)?;
    Ok(Acquisition {
        cameras,
        views,
        detected_table_point: detection.table_point,
        render_ms: t0.elapsed().as_secs_f64() * 1e3,
        segmentation: ViewSegmentation::FromImages,
    })
}

/// The acquisition of real photos (`vision::load_views`): their calibrated cameras and
/// images, with the table at `z = 0` of `world`. A photo has no ground truth: each view's
/// `mask` is empty (0 × 0 pixels). `detected_table_point` is where the cameras' optical
/// axes meet (least squares), dropped onto the table. Errors on fewer than 3 or more than
/// [`vision::MAX_VIEWS`] views, and on optical axes that do not meet (all parallel).
pub fn acquisition_from_views(
    views: Vec<vision::LoadedView>,
) -> Result<Acquisition, PipelineError> {
    if !(3..=vision::MAX_VIEWS).contains(&views.len()) {
        return Err(PipelineError::Usage {
            message: format!(
                "{} views in the camera file; the preshape needs 3 ..= {} views from around the \
                 object (13 in the thesis)",
                views.len(),
                vision::MAX_VIEWS
            ),
        });
    }
    let cameras: Vec<CameraModel> = views.iter().map(|v| v.camera).collect();
    let aim = vision::optical_axes_meeting(&cameras)?.point;
    let views = views
        .into_iter()
        .map(|v| match v.colour {
            Some(colour) => RenderedView::colour_photo(colour, v.empty_table),
            None => RenderedView::photo(v.image),
        })
        .collect();
    Ok(Acquisition {
        cameras,
        views,
        detected_table_point: Point3::new(aim.x, aim.y, 0.0),
        render_ms: 0.0,
        segmentation: ViewSegmentation::FromImages,
    })
}

/// The vision stage (Sec. 3.2.2): silhouettes of the views (extracted in parallel,
/// `vision::view_silhouette`: colour views against the table's colours, grey ones by Otsu's
/// threshold) and the least-squares centre of their centroid rays.
pub fn segment_views(
    cameras: &[CameraModel],
    views: &[RenderedView],
    params: &VisualPreshapeParams,
) -> Result<(Vec<Silhouette>, Triangulation), PipelineError> {
    // The views are independent: extracted in parallel (rayon), collected in view order, so
    // the result does not depend on the thread count.
    let silhouettes = views
        .par_iter()
        .enumerate()
        .map(|(i, v)| vision::view_silhouette(v, i, &params.silhouette))
        .collect::<Result<Vec<_>, _>>()?;
    let rays: Vec<_> = cameras
        .iter()
        .zip(&silhouettes)
        .map(|(c, s)| vision::centroid_ray(c, s))
        .collect();
    let centroid = vision::triangulate_rays(&rays)?;
    Ok((silhouettes, centroid))
}

/// Runs the visual preshape on a synthetic scene: [`acquire_views`], then
/// [`segment_views`] and [`preshape_from_silhouettes`] (the planes, polyhedron, moments,
/// ellipsoid, enlargement; the ellipsoid contains `P` above the table at `table_height`
/// unless `params.preshape.table_height` names another).
pub fn visual_preshape(
    mesh: &TriangleMesh,
    table_height: f64,
    params: &VisualPreshapeParams,
) -> Result<VisualPreshape, PipelineError> {
    let mut on_table = *params;
    on_table.preshape.table_height.get_or_insert(table_height);
    preshape_from_acquisition(acquire_views(mesh, table_height, params)?, &on_table)
}

/// The visual preshape of an acquisition made already (rendered views, or photos with
/// [`acquisition_from_views`]): [`Acquisition::segment`], then [`preshape_from_silhouettes`].
pub fn preshape_from_acquisition(
    acq: Acquisition,
    params: &VisualPreshapeParams,
) -> Result<VisualPreshape, PipelineError> {
    let t1 = Instant::now();
    let (silhouettes, centroid) = acq.segment(params)?;
    let vision_ms = t1.elapsed().as_secs_f64() * 1e3;
    let t2 = Instant::now();
    let preshape = preshape_from_silhouettes(&acq.cameras, &silhouettes, params)?;
    let preshape_ms = t2.elapsed().as_secs_f64() * 1e3;
    Ok(VisualPreshape {
        cameras: acq.cameras,
        views: acq.views,
        silhouettes,
        centroid,
        detected_table_point: acq.detected_table_point,
        preshape,
        timing_ms: PreshapeTimings {
            render: acq.render_ms,
            vision: vision_ms,
            preshape: preshape_ms,
            total: vision_ms + preshape_ms,
        },
    })
}

/// The preshape of calibrated silhouettes: the view cones of their bounding boxes (grown by
/// `params.bbox_margin_px`) and the rays of their convex outlines, through
/// [`preshape::preshape`].
pub fn preshape_from_silhouettes(
    cameras: &[CameraModel],
    silhouettes: &[Silhouette],
    params: &VisualPreshapeParams,
) -> Result<Preshape, PipelineError> {
    let cones: Vec<ViewCone> = cameras
        .iter()
        .zip(silhouettes)
        .map(|(c, s)| {
            let (camera_center, corner_rays) =
                vision::bounding_box_rays(c, s, params.bbox_margin_px);
            ViewCone {
                camera_center,
                corner_rays,
            }
        })
        .collect();
    let boundary: Vec<(Point3, Vector3)> = cameras
        .iter()
        .zip(silhouettes)
        .flat_map(|(c, s)| vision::boundary_rays(c, s))
        .collect();
    Ok(preshape::preshape(&cones, &boundary, &params.preshape)?)
}
