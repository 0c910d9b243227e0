//! Measures the segmentation of photo-like views: for each object (the meshes given on the
//! command line, scaled to a 14 cm largest side and stood on the table at the origin, plus
//! the procedural shapes), the 13 acquisition views are rendered with
//! [`vision::PhotoLook`] (a blue object on a striped wooden table, soft shadow, uneven
//! light, noise, blur, JPEG) for three seeds and three object colours, and each view's
//! silhouette is compared with the exact mask (IoU) for three methods: Otsu's grey level on
//! the luma, colour against the image border, colour against the empty-table photo.
//!
//! ```text
//! cargo run --release -p vision --example photo_segmentation -- fixtures/third_party/*.obj
//! ```
//!
//! Prints one line per object and colour (the worst and median view IoU of each method over
//! 3 seeds × 13 views), then the worst IoU over all and the worst share of an object's
//! pixels that its silhouette holds.

use grasp_core::{Camera, Point3, Vector3};
use triangle_mesh::TriangleMesh;
use vision::{
    CameraModel, PhotoLook, RenderedView, SceneLook, SceneParams, Shadow, SilhouetteParams,
    StationParams, acquisition_stations, extract_colour_silhouette, extract_silhouette, mask_iou,
};

/// IoU with the exact mask, and the share of the object's pixels the silhouette holds
/// (0 and 0 on an error).
fn iou_or_zero(
    result: Result<vision::Silhouette, vision::VisionError>,
    truth: &RenderedView,
) -> (f64, f64) {
    result
        .map(|s| {
            let object = truth.mask.pixels().filter(|p| p[0] != 0).count();
            let held = s
                .mask
                .pixels()
                .zip(truth.mask.pixels())
                .filter(|(a, b)| a[0] != 0 && b[0] != 0)
                .count();
            (
                mask_iou(&s.mask, &truth.mask),
                held as f64 / object.max(1) as f64,
            )
        })
        .unwrap_or((0.0, 0.0))
}

fn stats(values: &mut [f64]) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    (values[0], values[values.len() / 2])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut objects: Vec<(String, TriangleMesh)> = Vec::new();
    for path in std::env::args().skip(1) {
        let mesh = TriangleMesh::load(std::path::Path::new(&path))?;
        let name = std::path::Path::new(&path)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or(path.clone());
        objects.push((name, mesh));
    }
    objects.extend(triangle_mesh::procedural_shapes()?);
    let albedos = [
        ("blue", [0.10, 0.25, 0.75]),
        ("yellow", [0.85, 0.70, 0.10]),
        ("grey", [0.45, 0.45, 0.45]),
    ];
    let params = SilhouetteParams::default();
    let mut worst = [1.0f64; 3];
    let mut worst_held = [1.0f64; 3];
    println!(
        "{:<28} {:>7}   {:>15} {:>15} {:>15}   worst share of the object held (grey, border, empty)",
        "object", "colour", "grey Otsu", "colour/border", "colour/empty"
    );
    for (name, mesh) in &mut objects {
        mesh.fit_size(0.14)?;
        let (lo, hi) = mesh.bounds();
        let centre = nalgebra::center(&lo, &hi);
        let placed = mesh.transformed(
            &grasp_core::Matrix3::identity(),
            &Vector3::new(-centre.x, -centre.y, -lo.z),
        );
        let aim = Point3::new(0.0, 0.0, 0.08);
        let cameras: Vec<CameraModel> = acquisition_stations(&aim, &StationParams::default())?
            .iter()
            .map(|s| {
                Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, s.camera_pose)
                    .map(CameraModel::pinhole)
            })
            .collect::<Result<_, _>>()?;
        for (colour_name, albedo) in albedos {
            let mut iou: [Vec<f64>; 3] = Default::default();
            let mut held: [Vec<f64>; 3] = Default::default();
            for seed in 1..=3 {
                let scene = SceneParams {
                    seed,
                    shadow: Shadow::OnPlane {
                        height: 0.0,
                        darkening: 0.0,
                    },
                    noise_sigma: 3.0,
                    blur_sigma: 0.8,
                    look: SceneLook::Photo(PhotoLook {
                        object_albedo: albedo,
                        ..PhotoLook::default()
                    }),
                    ..SceneParams::default()
                };
                for (i, v) in vision::render_views(&placed, &cameras, &scene)?
                    .iter()
                    .enumerate()
                {
                    let colour = v.colour.as_ref().expect("a photo-look view has colour");
                    let results = [
                        iou_or_zero(extract_silhouette(&v.image, i, &params), v),
                        iou_or_zero(extract_colour_silhouette(colour, None, i, &params), v),
                        iou_or_zero(
                            extract_colour_silhouette(colour, v.empty_table.as_ref(), i, &params),
                            v,
                        ),
                    ];
                    for (m, (a, b)) in results.into_iter().enumerate() {
                        iou[m].push(a);
                        held[m].push(b);
                    }
                }
            }
            let s: Vec<(f64, f64)> = iou.iter_mut().map(|v| stats(v)).collect();
            for (w, (min, _)) in worst.iter_mut().zip(&s) {
                *w = w.min(*min);
            }
            let h: Vec<f64> = held.iter_mut().map(|v| stats(v).0).collect();
            for (w, m) in worst_held.iter_mut().zip(&h) {
                *w = w.min(*m);
            }
            println!(
                "{:<28} {:>7}   {:.3} / {:.3}   {:.3} / {:.3}   {:.3} / {:.3}   held {:.3} {:.3} {:.3}",
                name, colour_name, s[0].0, s[0].1, s[1].0, s[1].1, s[2].0, s[2].1, h[0], h[1], h[2]
            );
        }
    }
    println!(
        "worst view IoU over all: grey Otsu {:.3}, colour/border {:.3}, colour/empty {:.3}",
        worst[0], worst[1], worst[2]
    );
    println!(
        "worst share of the object's pixels inside the silhouette: grey Otsu {:.3}, \
         colour/border {:.3}, colour/empty {:.3}",
        worst_held[0], worst_held[1], worst_held[2]
    );
    Ok(())
}
