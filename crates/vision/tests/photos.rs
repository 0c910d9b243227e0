//! Photos: the colour segmentation on photo-like renders and on hand-built scenes, the
//! photo look's and the calibration error's contracts, and colour camera files.

use grasp_core::{Camera, Point3, Pose, Vector3};
use image::{Rgb, RgbImage};
use triangle_mesh::TriangleMesh;
use vision::{
    CalibrationError, CameraFileView, CameraModel, ColourSegmentation, PhotoLook, RenderedView,
    SceneLook, SceneParams, SilhouetteParams, StationParams, VisionError, acquisition_stations,
    camera_file_toml, extract_colour_silhouette, extract_silhouette, load_views, mask_iou,
    render_views, view_silhouette,
};

fn station_cameras() -> Vec<CameraModel> {
    acquisition_stations(&Point3::new(0.0, 0.0, 0.08), &StationParams::default())
        .unwrap()
        .iter()
        .map(|s| {
            CameraModel::pinhole(
                Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, s.camera_pose).unwrap(),
            )
        })
        .collect()
}

fn photo_scene(albedo: [f64; 3], seed: u64) -> SceneParams {
    SceneParams {
        seed,
        noise_sigma: 3.0,
        blur_sigma: 0.8,
        look: SceneLook::Photo(PhotoLook {
            object_albedo: albedo,
            ..PhotoLook::default()
        }),
        ..SceneParams::default()
    }
}

/// Photo-like views (a striped wooden table, uneven light, a soft shadow, noise, blur,
/// JPEG) of a sphere and a box, blue and yellow: the colour segmentation's silhouettes match
/// the exact masks in every view (IoU ≥ 0.93 against the image border, ≥ 0.93 against the
/// empty table), where Otsu's grey level on the same views fails (worst IoU ≤ 0.5).
#[test]
fn photo_like_views_are_segmented_by_colour() {
    let cameras = station_cameras();
    let objects = [
        TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.05), 0.05, 24, 48),
        TriangleMesh::cuboid(Point3::new(0.0, 0.0, 0.06), Vector3::new(0.03, 0.05, 0.06)),
    ];
    let params = SilhouetteParams::default();
    let mut grey_worst = 1.0f64;
    for mesh in &objects {
        for (albedo, seed) in [([0.10, 0.25, 0.75], 1), ([0.85, 0.70, 0.10], 2)] {
            let views = render_views(mesh, &cameras, &photo_scene(albedo, seed)).unwrap();
            for (i, v) in views.iter().enumerate() {
                let colour = v.colour.as_ref().unwrap();
                assert_eq!(v.image.dimensions(), colour.dimensions());
                let border = extract_colour_silhouette(colour, None, i, &params).unwrap();
                let empty =
                    extract_colour_silhouette(colour, v.empty_table.as_ref(), i, &params).unwrap();
                let (b, e) = (
                    mask_iou(&border.mask, &v.mask),
                    mask_iou(&empty.mask, &v.mask),
                );
                assert!(b >= 0.93, "view {i}, albedo {albedo:?}: border IoU {b}");
                assert!(
                    e >= 0.93,
                    "view {i}, albedo {albedo:?}: empty-table IoU {e}"
                );
                // `view_silhouette` takes the view's own empty table.
                let auto = view_silhouette(v, i, &params).unwrap();
                assert_eq!(auto.mask, empty.mask);
                let grey = extract_silhouette(&v.image, i, &params)
                    .map(|s| mask_iou(&s.mask, &v.mask))
                    .unwrap_or(0.0);
                grey_worst = grey_worst.min(grey);
            }
        }
    }
    assert!(grey_worst <= 0.5, "the views are photo-like: {grey_worst}");
}

/// A hand-built scene: orange and brown planks, a shadow that halves one region's light,
/// a blue disc. The disc is the silhouette, grown by at most the pre-blur's edge pixels
/// (mixed pixels count as object, on the visual hull's safe side); neither the shadow nor
/// the planks are.
#[test]
fn texture_and_shadow_are_table() {
    let (w, h) = (200u32, 160u32);
    let (cx, cy, r) = (100.0, 80.0, 30.0);
    let inside = |x: u32, y: u32| {
        let (dx, dy) = (f64::from(x) + 0.5 - cx, f64::from(y) + 0.5 - cy);
        dx * dx + dy * dy <= r * r
    };
    let image = RgbImage::from_fn(w, h, |x, y| {
        if inside(x, y) {
            return Rgb([25, 60, 180]);
        }
        let plank: [f64; 3] = if (y / 12) % 2 == 0 {
            [180.0, 130.0, 80.0]
        } else {
            [120.0, 78.0, 45.0]
        };
        // The shadow: a band to the disc's lower right, half the light.
        let shade = if x > 110 && x < 170 && y > 90 && y < 130 {
            0.5
        } else {
            1.0
        };
        Rgb(plank.map(|c| (c * shade) as u8))
    });
    let truth = image::GrayImage::from_fn(w, h, |x, y| image::Luma([255 * u8::from(inside(x, y))]));
    let s = extract_colour_silhouette(&image, None, 0, &SilhouetteParams::default()).unwrap();
    let iou = mask_iou(&s.mask, &truth);
    assert!(iou >= 0.93, "{iou}");
    for (x, y, p) in s.mask.enumerate_pixels() {
        let (dx, dy) = (f64::from(x) + 0.5 - cx, f64::from(y) + 0.5 - cy);
        let d = (dx * dx + dy * dy).sqrt();
        assert!(p[0] == 255 || d > r, "({x}, {y}) of the disc is missing");
        assert!(
            p[0] == 0 || d <= r + 2.0,
            "({x}, {y}) is {d} px from the centre"
        );
    }
    assert!(!s.touches_border);
    // The centroid is the disc's centre.
    assert!((s.centroid.0 - cx).abs() < 0.5 && (s.centroid.1 - cy).abs() < 0.5);
}

/// With an empty-table photo, an object whose colour the table's border also shows (a
/// multicoloured table) is still found pixel by pixel; against the border alone it is not.
#[test]
fn an_empty_table_photo_separates_what_the_border_cannot() {
    let (w, h) = (160u32, 120u32);
    let palette = [
        [200u8, 40, 40],
        [40, 160, 60],
        [40, 60, 200],
        [220, 200, 60],
    ];
    let table = RgbImage::from_fn(w, h, |x, y| {
        Rgb(palette[(((x / 10) + (y / 10)) % 4) as usize])
    });
    let object = |x: u32, y: u32| (60..100).contains(&x) && (40..80).contains(&y);
    let image = RgbImage::from_fn(w, h, |x, y| {
        if object(x, y) {
            Rgb([40, 60, 200]) // the table's own blue
        } else {
            *table.get_pixel(x, y)
        }
    });
    let truth = image::GrayImage::from_fn(w, h, |x, y| image::Luma([255 * u8::from(object(x, y))]));
    let params = SilhouetteParams::default();
    let s = extract_colour_silhouette(&image, Some(&table), 0, &params).unwrap();
    // The object's pixels that happen to match the table's blue squares are table: IoU is
    // the share of the object on the other three colours.
    let iou = mask_iou(&s.mask, &truth);
    assert!(iou >= 0.7, "{iou}");
    let border = extract_colour_silhouette(&image, None, 0, &params);
    assert!(
        !matches!(&border, Ok(b) if mask_iou(&b.mask, &truth) > 0.5),
        "the border knows every colour of this object"
    );
}

#[test]
fn colour_segmentation_refuses_bad_input() {
    let params = SilhouetteParams::default();
    let table = RgbImage::from_pixel(64, 48, Rgb([170, 120, 80]));
    assert!(matches!(
        extract_colour_silhouette(&RgbImage::new(0, 0), None, 2, &params),
        Err(VisionError::EmptyImage { view: 2 })
    ));
    assert!(matches!(
        extract_colour_silhouette(&table, None, 1, &params),
        Err(VisionError::NoObject { view: 1 })
    ));
    assert!(matches!(
        extract_colour_silhouette(&table, Some(&RgbImage::new(32, 24)), 0, &params),
        Err(VisionError::ImageSize {
            found_width: 32,
            ..
        })
    ));
    // Not the table at all but for a frame: the object would reach every border.
    let framed = RgbImage::from_fn(64, 48, |x, y| {
        if x < 3 || y < 3 || x > 60 || y > 44 {
            Rgb([170, 120, 80])
        } else {
            Rgb([20, 50, 200])
        }
    });
    let err = extract_colour_silhouette(&framed, None, 0, &params).unwrap_err();
    assert!(
        matches!(
            err,
            VisionError::TableNotSeparated { sides: 4, .. } | VisionError::AllForeground { .. }
        ),
        "{err}"
    );
    let bad = SilhouetteParams {
        colour: ColourSegmentation {
            min_angle: f64::NAN,
            ..ColourSegmentation::default()
        },
        ..SilhouetteParams::default()
    };
    assert!(matches!(
        extract_colour_silhouette(&framed, None, 0, &bad),
        Err(VisionError::InvalidParameter {
            name: "min_angle",
            ..
        })
    ));
}

#[test]
fn photo_look_refuses_bad_parameters() {
    let cameras = &station_cameras()[..1];
    let mesh = TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.05), 0.05, 8, 16);
    for (look, name) in [
        (
            PhotoLook {
                jpeg_quality: 0,
                ..PhotoLook::default()
            },
            "PhotoLook::jpeg_quality",
        ),
        (
            PhotoLook {
                object_albedo: [0.1, 1.5, 0.2],
                ..PhotoLook::default()
            },
            "PhotoLook colour",
        ),
        (
            PhotoLook {
                plank_width: -0.01,
                ..PhotoLook::default()
            },
            "PhotoLook::plank_width",
        ),
    ] {
        let scene = SceneParams {
            look: SceneLook::Photo(look),
            ..SceneParams::default()
        };
        let err = render_views(&mesh, cameras, &scene).unwrap_err();
        assert!(
            matches!(err, VisionError::InvalidParameter { name: n, .. } if n == name),
            "{err}"
        );
    }
}

/// The calibration error moves each pose by exactly its size, about a seeded direction,
/// the same on every call; zero is no error; a negative size is refused.
#[test]
fn calibration_error_has_its_size() {
    let pose = vision::look_at(&Point3::new(0.3, -0.1, 0.4), &Point3::origin()).unwrap();
    let error = CalibrationError {
        translation: 0.002,
        rotation: 0.5f64.to_radians(),
        seed: 7,
    };
    for view in 0..5 {
        let p = error.apply(&pose, view).unwrap();
        let shift = (p.translation.vector - pose.translation.vector).norm();
        assert!((shift - 0.002).abs() < 1e-12, "{shift}");
        let angle = p.rotation.angle_to(&pose.rotation);
        assert!((angle - 0.5f64.to_radians()).abs() < 1e-9, "{angle}");
        assert_eq!(p, error.apply(&pose, view).unwrap());
    }
    assert_ne!(
        error.apply(&pose, 0).unwrap(),
        error.apply(&pose, 1).unwrap()
    );
    let none = CalibrationError {
        translation: 0.0,
        rotation: 0.0,
        seed: 7,
    };
    let p = none.apply(&pose, 3).unwrap();
    assert!((p.translation.vector - pose.translation.vector).norm() < 1e-15);
    assert!(p.rotation.angle_to(&pose.rotation) < 1e-12);
    let negative = CalibrationError {
        translation: -0.001,
        ..error
    };
    assert!(matches!(
        negative.apply(&pose, 0),
        Err(VisionError::InvalidParameter { .. })
    ));
}

/// A camera file with colour JPEGs and `background` images loads them in colour; a grey
/// photo stored as RGB stays grey (Otsu's path).
#[test]
fn colour_camera_files_load_their_empty_tables() {
    let dir = std::env::temp_dir().join(format!("vision_colour_photos_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let camera = CameraModel::pinhole(
        Camera::new(100.0, 100.0, 40.0, 30.0, 80, 60, Pose::identity()).unwrap(),
    );
    let photo = RgbImage::from_fn(80, 60, |x, _| {
        if (30..50).contains(&x) {
            Rgb([30, 60, 200])
        } else {
            Rgb([170, 120, 80])
        }
    });
    let grey = RgbImage::from_fn(80, 60, |x, y| {
        let g = (x + y) as u8;
        Rgb([g, g, g])
    });
    photo.save(dir.join("a.png")).unwrap();
    RgbImage::from_pixel(80, 60, Rgb([170, 120, 80]))
        .save(dir.join("empty/a.png"))
        .unwrap();
    grey.save(dir.join("b.png")).unwrap();
    let pose = vision::look_at(&Point3::new(0.0, 0.0, 0.5), &Point3::origin()).unwrap();
    let views = [
        CameraFileView {
            image: "a.png".into(),
            background: Some("empty/a.png".into()),
            pose,
        },
        CameraFileView {
            image: "b.png".into(),
            background: None,
            pose,
        },
    ];
    let text = camera_file_toml(&camera, None, &views);
    assert!(text.contains("background = \"empty/a.png\""), "{text}");
    std::fs::write(dir.join("cameras.toml"), text).unwrap();
    let loaded = load_views(&dir.join("cameras.toml")).unwrap();
    assert_eq!(loaded[0].colour.as_ref(), Some(&photo));
    assert_eq!(
        loaded[0].empty_table.as_ref().map(|e| *e.get_pixel(0, 0)),
        Some(Rgb([170, 120, 80]))
    );
    assert!(loaded[1].colour.is_none() && loaded[1].empty_table.is_none());
    // The colour view's silhouette is the blue band.
    let view = RenderedView::colour_photo(
        loaded[0].colour.clone().unwrap(),
        loaded[0].empty_table.clone(),
    );
    let s = view_silhouette(&view, 0, &SilhouetteParams::default()).unwrap();
    // Columns 30..=49, grown by the pre-blur's mixed edge pixels at most.
    assert!((29..=30).contains(&s.bbox.u_min), "{:?}", s.bbox);
    assert!((49..=50).contains(&s.bbox.u_max), "{:?}", s.bbox);
    // A missing background image is an error naming it.
    std::fs::write(
        dir.join("missing.toml"),
        camera_file_toml(
            &camera,
            None,
            &[CameraFileView {
                image: "a.png".into(),
                background: Some("empty/none.png".into()),
                pose,
            }],
        ),
    )
    .unwrap();
    let err = load_views(&dir.join("missing.toml")).unwrap_err();
    assert!(err.to_string().contains("none.png"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The optical axes of cameras aimed at a point meet there; parallel axes are refused.
#[test]
fn optical_axes_meet_where_the_cameras_look() {
    let target = Point3::new(0.02, -0.03, 0.05);
    let cameras: Vec<CameraModel> = [
        Point3::new(0.3, 0.0, 0.3),
        Point3::new(-0.2, 0.25, 0.35),
        Point3::new(0.0, -0.3, 0.25),
    ]
    .iter()
    .map(|eye| {
        let pose = vision::look_at(eye, &target).unwrap();
        CameraModel::pinhole(Camera::new(500.0, 500.0, 320.0, 240.0, 640, 480, pose).unwrap())
    })
    .collect();
    let meeting = vision::optical_axes_meeting(&cameras).unwrap();
    assert!(
        (meeting.point - target).norm() < 1e-9,
        "{:?}",
        meeting.point
    );
    assert!(meeting.max_distance < 1e-9);
    let parallel: Vec<CameraModel> = [0.0, 0.1, 0.2]
        .iter()
        .map(|&x| {
            let pose =
                vision::look_at(&Point3::new(x, 0.0, 0.5), &Point3::new(x, 0.0, 0.0)).unwrap();
            CameraModel::pinhole(Camera::new(500.0, 500.0, 320.0, 240.0, 640, 480, pose).unwrap())
        })
        .collect();
    assert!(matches!(
        vision::optical_axes_meeting(&parallel),
        Err(VisionError::DegenerateRays { .. })
    ));
}
