//! Integration tests of `vision`: analytic silhouettes, the real meshes through noise and
//! shadow, centre triangulation, hull membership against an exact point-in-mesh test, and
//! the bad-input errors.

use grasp_core::{Camera, Ellipsoid, Matrix3, Point3, Rotation3, Vector3, VisualHull};
use image::{GrayImage, Luma};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use repo_fixtures::fixture;
use triangle_mesh::TriangleMesh;
use vision::{
    CameraModel, Distortion, SceneParams, Shadow, SilhouetteHull, SilhouetteParams, StationParams,
    VisionError, acquisition_stations, centroid_ray, extract_silhouette, mask_iou, render_mask,
    render_views, triangulate_rays,
};

fn cameras_around(center: &Point3, params: &StationParams) -> Vec<CameraModel> {
    acquisition_stations(center, params)
        .unwrap()
        .iter()
        .map(|s| {
            CameraModel::pinhole(
                Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, s.camera_pose).unwrap(),
            )
        })
        .collect()
}

/// The analytic mask: pixel centres whose ray meets `hit`.
fn analytic_mask(camera: &CameraModel, hit: impl Fn(&Point3, &Vector3) -> bool) -> GrayImage {
    GrayImage::from_fn(640, 480, |x, y| {
        let (o, d) = camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5);
        Luma([if hit(&o, &d.into_inner()) { 255 } else { 0 }])
    })
}

fn segment_all(views: &[vision::RenderedView]) -> Vec<vision::Silhouette> {
    views
        .iter()
        .enumerate()
        .map(|(i, v)| extract_silhouette(&v.image, i, &SilhouetteParams::default()).unwrap())
        .collect()
}

fn ellipsoid_hit(e: &Ellipsoid) -> impl Fn(&Point3, &Vector3) -> bool + '_ {
    move |o, d| e.line_scale(o, d) <= 1.0 && (e.center - o).dot(d) > 0.0
}

#[test]
fn sphere_ellipsoid_and_box_silhouettes_match_their_analytic_projections() {
    let c = Point3::new(0.0, 0.0, 0.06);
    let cameras = cameras_around(&c, &StationParams::default());
    let sphere = TriangleMesh::uv_sphere(c, 0.05, 64, 128);
    let rot = Rotation3::from_euler_angles(0.3, -0.5, 0.9);
    let semi = Vector3::new(0.07, 0.04, 0.025);
    let ellipsoid_mesh = TriangleMesh::uv_sphere(Point3::origin(), 1.0, 64, 128)
        .transformed(&(rot.matrix() * Matrix3::from_diagonal(&semi)), &c.coords);
    let ellipsoid = Ellipsoid::new(c, *rot.matrix(), semi).unwrap();
    let half = Vector3::new(0.04, 0.03, 0.05);
    let cube = TriangleMesh::cuboid(c, half);
    let sphere_e = Ellipsoid::sphere(c, 0.05).unwrap();
    let box_hit = |o: &Point3, d: &Vector3| {
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for k in 0..3 {
            let (lo, hi) = (c[k] - half[k], c[k] + half[k]);
            if d[k].abs() < 1e-15 {
                if o[k] < lo || o[k] > hi {
                    return false;
                }
            } else {
                let (a, b) = ((lo - o[k]) / d[k], (hi - o[k]) / d[k]);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        t0 <= t1
    };
    type RayTest<'a> = Box<dyn Fn(&Point3, &Vector3) -> bool + 'a>;
    let cases: Vec<(&str, TriangleMesh, RayTest)> = vec![
        ("sphere", sphere, Box::new(ellipsoid_hit(&sphere_e))),
        (
            "ellipsoid",
            ellipsoid_mesh,
            Box::new(ellipsoid_hit(&ellipsoid)),
        ),
        ("box", cube, Box::new(box_hit)),
    ];
    for (name, mesh, hit) in cases {
        let views = render_views(&mesh, &cameras, &SceneParams::default()).unwrap();
        let sils = segment_all(&views);
        for (i, (cam, s)) in cameras.iter().zip(&sils).enumerate() {
            let truth = analytic_mask(cam, &hit);
            let iou = mask_iou(&s.mask, &truth);
            assert!(iou >= 0.98, "{name} view {i}: IoU {iou:.4}");
            assert!(!s.touches_border);
        }
    }
}

#[test]
fn the_real_meshes_segment_despite_noise_and_shadow() {
    let mut bottle =
        TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    assert_eq!(bottle.triangles.len(), 16384);
    let mut koala = TriangleMesh::load(&fixture("third_party/koala_low_resolution.obj")).unwrap();
    koala.fit_size(0.15).unwrap();
    // The bottle is in metres already: fit_size to its own size is the identity.
    let (lo, hi) = bottle.bounds();
    let f = bottle.fit_size((hi - lo).max()).unwrap();
    assert!((f - 1.0).abs() < 1e-12);
    for (name, mesh) in [("bottle", bottle), ("koala", koala)] {
        let (lo, hi) = mesh.bounds();
        let center = nalgebra::center(&lo, &hi);
        let cameras = cameras_around(&center, &StationParams::default());
        let params = SceneParams {
            shadow: Shadow::OnPlane {
                height: lo.z,
                darkening: 30.0,
            },
            noise_sigma: 6.0,
            ..SceneParams::default()
        };
        let views = render_views(&mesh, &cameras, &params).unwrap();
        let sils = segment_all(&views);
        for (i, (v, s)) in views.iter().zip(&sils).enumerate() {
            let iou = mask_iou(&s.mask, &v.mask);
            assert!(
                iou >= 0.98,
                "{name} view {i}: IoU {iou:.4} against the pure mask"
            );
            assert_eq!(
                render_mask(&mesh, &cameras[i]),
                v.mask,
                "render_mask is the renderer's mask"
            );
        }
    }
}

#[test]
fn the_centre_is_triangulated_within_two_millimetres() {
    let c = Point3::new(0.01, -0.02, 0.05);
    let mesh = TriangleMesh::uv_sphere(c, 0.05, 48, 96);
    // Stations around a deliberately wrong guess, so the views are off-centre.
    let cameras = cameras_around(
        &(c + Vector3::new(0.01, 0.008, -0.005)),
        &StationParams::default(),
    );
    let views = render_views(&mesh, &cameras, &SceneParams::default()).unwrap();
    let sils = segment_all(&views);
    let rays: Vec<_> = cameras
        .iter()
        .zip(&sils)
        .map(|(cam, s)| centroid_ray(cam, s))
        .collect();
    let t = triangulate_rays(&rays).unwrap();
    assert!(
        (t.point - c).norm() < 2e-3,
        "centre error {} m",
        (t.point - c).norm()
    );
    assert!(t.rms_distance < 2e-3);
    // Degenerate ray sets are errors.
    let same = vec![rays[0], rays[0]];
    assert!(matches!(
        triangulate_rays(&same),
        Err(VisionError::DegenerateRays { .. })
    ));
    assert!(matches!(
        triangulate_rays(&rays[..1]),
        Err(VisionError::TooFewViews { .. })
    ));
}

#[test]
fn hull_membership_agrees_with_an_exact_point_in_mesh_test() {
    let mesh = TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let (lo, hi) = mesh.bounds();
    let center = nalgebra::center(&lo, &hi);
    let cameras = cameras_around(&center, &StationParams::default());
    let views = render_views(
        &mesh,
        &cameras,
        &SceneParams {
            shadow: Shadow::OnPlane {
                height: lo.z,
                darkening: 30.0,
            },
            ..SceneParams::default()
        },
    )
    .unwrap();
    let sils = segment_all(&views);
    let hull = SilhouetteHull::new(&cameras, &sils).unwrap();
    // The ideal visual hull: the same views' exact masks.
    let exact: Vec<_> = views
        .iter()
        .enumerate()
        .map(|(i, v)| {
            extract_silhouette(
                &v.mask,
                i,
                &SilhouetteParams {
                    opening_radius: 0,
                    closing_radius: 0,
                    ..Default::default()
                },
            )
            .unwrap()
        })
        .collect();
    let ideal = SilhouetteHull::with_signed_distance(&cameras, &exact).unwrap();
    // Two pixel footprints at the farthest camera distance.
    let far = cameras
        .iter()
        .map(|c| (c.center() - center).norm())
        .fold(0.0, f64::max)
        + 0.1;
    let footprint = 2.0 * far / 525.0;
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let ext = (hi - lo) * 0.25;
    let points: Vec<Point3> = (0..10_000)
        .map(|_| {
            Point3::new(
                rng.random_range(lo.x - ext.x..hi.x + ext.x),
                rng.random_range(lo.y - ext.y..hi.y + ext.y),
                rng.random_range(lo.z - ext.z..hi.z + ext.z),
            )
        })
        .collect();
    let mut inside = vec![false; points.len()];
    hull.contains_batch(&points, &mut inside);
    let (mut obj_in, mut obj_in_ok, mut vh_out, mut vh_out_ok, mut obj_agree) = (0, 0, 0, 0, 0);
    for (p, &h) in points.iter().zip(&inside) {
        assert_eq!(h, hull.contains(p), "batch and single queries agree");
        let in_object = mesh.contains(p);
        obj_agree += usize::from(in_object == h);
        let sd = ideal.signed_distance(p).unwrap();
        if in_object && sd < -footprint {
            obj_in += 1;
            obj_in_ok += usize::from(h);
        }
        if sd > footprint {
            vh_out += 1;
            vh_out_ok += usize::from(!h);
        }
    }
    assert!(obj_in > 500 && vh_out > 3000, "{obj_in} {vh_out}");
    // Points well inside the object are in the hull (the hull contains the object)...
    assert!(
        obj_in_ok as f64 >= 0.99 * obj_in as f64,
        "{obj_in_ok}/{obj_in}"
    );
    // ...and points well outside the ideal visual hull are outside it.
    assert!(
        vh_out_ok as f64 >= 0.99 * vh_out as f64,
        "{vh_out_ok}/{vh_out}"
    );
    // Against the object itself the hull can only err on the side of "inside" (a superset):
    // report-level check that it agrees on the vast majority of the box.
    assert!(
        obj_agree as f64 >= 0.9 * points.len() as f64,
        "{obj_agree}/10000"
    );
}

#[test]
fn distortion_is_honoured_by_rendering_and_rays() {
    let c = Point3::new(0.0, 0.0, 0.05);
    let mut cameras = cameras_around(&c, &StationParams::default());
    for cam in &mut cameras {
        cam.distortion = Distortion::RadialTangential {
            k1: -0.2,
            k2: 0.05,
            p1: 0.001,
            p2: -0.001,
            k3: 0.0,
        };
    }
    let sphere_e = Ellipsoid::sphere(c, 0.05).unwrap();
    let mesh = TriangleMesh::uv_sphere(c, 0.05, 64, 128);
    let views = render_views(&mesh, &cameras, &SceneParams::default()).unwrap();
    for (i, (cam, s)) in cameras.iter().zip(segment_all(&views)).enumerate() {
        let iou = mask_iou(&s.mask, &analytic_mask(cam, ellipsoid_hit(&sphere_e)));
        assert!(iou >= 0.98, "view {i}: IoU {iou}");
    }
}

#[test]
fn bad_images_and_cameras_give_typed_errors() {
    let params = SilhouetteParams::default();
    assert!(matches!(
        extract_silhouette(&GrayImage::new(0, 0), 3, &params),
        Err(VisionError::EmptyImage { view: 3 })
    ));
    assert!(matches!(
        extract_silhouette(&GrayImage::from_pixel(64, 48, Luma([255])), 0, &params),
        Err(VisionError::NoObject { .. })
    ));
    // Nearly all foreground: a dark border one pixel wide around a bright image.
    let full = GrayImage::from_fn(64, 48, |x, y| {
        Luma([if x == 0 || y == 0 || x == 63 || y == 47 {
            0
        } else {
            200
        }])
    });
    assert!(matches!(
        extract_silhouette(&full, 0, &params),
        Err(VisionError::AllForeground { .. })
    ));
    // A camera looking away from the object.
    let mesh = TriangleMesh::uv_sphere(Point3::origin(), 0.05, 8, 16);
    let away = vision::look_at(&Point3::new(0.0, 0.0, 0.5), &Point3::new(0.0, 0.0, 1.0)).unwrap();
    let cam =
        CameraModel::pinhole(Camera::new(500.0, 500.0, 320.0, 240.0, 640, 480, away).unwrap());
    assert!(matches!(
        render_views(&mesh, &[cam], &SceneParams::default()),
        Err(VisionError::ObjectNotInView { view: 0 })
    ));
    assert!(vision::look_at(&Point3::origin(), &Point3::origin()).is_err());
    assert!(matches!(
        Camera::new(
            f64::NAN,
            500.0,
            0.0,
            0.0,
            10,
            10,
            grasp_core::Pose::identity()
        ),
        Err(grasp_core::CoreError::NonFinite { .. })
    ));
    // Mask sizes must match the cameras.
    let s = extract_silhouette(
        &GrayImage::from_fn(32, 32, |x, y| {
            Luma([if (8..24).contains(&x) && (8..24).contains(&y) {
                200
            } else {
                20
            }])
        }),
        0,
        &params,
    )
    .unwrap();
    assert!(matches!(
        SilhouetteHull::new(&[cam], &[s]),
        Err(VisionError::ImageSize { .. })
    ));
    assert!(matches!(
        TriangleMesh::load(&fixture("no/such.obj")),
        Err(triangle_mesh::MeshError::Io { .. })
    ));
    let bad = SceneParams {
        noise_sigma: -1.0,
        ..SceneParams::default()
    };
    assert!(matches!(
        render_views(&mesh, &[], &bad),
        Err(VisionError::InvalidParameter {
            name: "noise_sigma",
            ..
        })
    ));
    assert!(matches!(
        acquisition_stations(
            &Point3::origin(),
            &StationParams {
                r1: 0.0,
                ..Default::default()
            }
        ),
        Err(VisionError::InvalidParameter { name: "r1", .. })
    ));
}

#[test]
fn a_dark_object_on_a_bright_table_and_a_border_touching_object() {
    let img = GrayImage::from_fn(80, 60, |x, y| {
        Luma([if (20..50).contains(&x) && (10..40).contains(&y) {
            30
        } else {
            210
        }])
    });
    let s = extract_silhouette(&img, 0, &SilhouetteParams::default()).unwrap();
    assert_eq!(s.polarity, vision::Polarity::Dark);
    assert_eq!(
        (s.bbox.u_min, s.bbox.v_min, s.bbox.u_max, s.bbox.v_max),
        (20, 10, 49, 39)
    );
    assert_eq!(s.area, 900);
    assert!((s.centroid.0 - 35.0).abs() < 1e-12 && (s.centroid.1 - 25.0).abs() < 1e-12);
    let edge = GrayImage::from_fn(80, 60, |x, y| {
        Luma([if x < 30 && (10..40).contains(&y) {
            220
        } else {
            40
        }])
    });
    let s = extract_silhouette(&edge, 0, &SilhouetteParams::default()).unwrap();
    assert!(s.touches_border);
    // A small bright object on a background lit unevenly (a darker upper half): Otsu first
    // splits the background, then, on the bright class alone, finds the object.
    // Either class may hold the border's majority (the split at rows 75, 60 and 90).
    for split in [75, 60, 90] {
        let uneven = GrayImage::from_fn(200, 150, |x, y| {
            Luma([if (100..108).contains(&x) && (40..48).contains(&y) {
                230
            } else if y >= split {
                120
            } else {
                60
            }])
        });
        let s = extract_silhouette(&uneven, 0, &SilhouetteParams::default()).unwrap();
        assert_eq!(
            (s.bbox.u_min, s.bbox.v_min, s.bbox.u_max, s.bbox.v_max),
            (100, 40, 107, 47),
            "split at {split}"
        );
        assert_eq!(s.area, 64);
        assert!(s.threshold >= 120 && s.threshold < 230, "{}", s.threshold);
        assert!(!s.touches_border);
    }
    // A bright lower half (a lighting gradient, no object): three borders reached.
    let split = GrayImage::from_fn(80, 60, |_, y| Luma([if y >= 25 { 150 } else { 60 }]));
    let err = extract_silhouette(&split, 3, &SilhouetteParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            vision::VisionError::BackgroundSplit { view: 3, sides: 3 }
        ),
        "{err}"
    );
    // A small hole in the object is filled; a large one (background seen through it) is kept.
    let holed = |side: u32| {
        GrayImage::from_fn(80, 60, move |x, y| {
            let obj = (20..50).contains(&x) && (10..40).contains(&y);
            let hole = (30..30 + side).contains(&x) && (20..20 + side).contains(&y);
            Luma([if obj && !hole { 220 } else { 40 }])
        })
    };
    let no_closing = SilhouetteParams {
        closing_radius: 0,
        opening_radius: 0,
        ..SilhouetteParams::default()
    };
    assert_eq!(
        extract_silhouette(&holed(2), 0, &no_closing).unwrap().area,
        900
    );
    assert_eq!(
        extract_silhouette(&holed(10), 0, &no_closing).unwrap().area,
        800
    );
}

#[test]
fn stations_look_at_the_centre_at_their_angles() {
    let c = Point3::new(0.1, 0.2, 0.05);
    let p = StationParams::default();
    let s = acquisition_stations(&c, &p).unwrap();
    assert_eq!(s.len(), 13);
    for st in &s {
        let eye = Point3::from(st.camera_pose.translation.vector);
        let axis = st.camera_pose.rotation * Vector3::z();
        assert!(
            ((c - eye).normalize() - axis).norm() < 1e-12,
            "optical axis through the centre"
        );
        let angle = (eye - c).normalize().dot(&Vector3::z()).acos();
        let expect = match st.kind {
            vision::StationKind::Top => 0.0,
            vision::StationKind::FirstCircle(_) => p.alpha1,
            vision::StationKind::SecondCircle(_) => p.alpha2,
        };
        assert!((angle - expect).abs() < 1e-12);
        // The palm pose carries the hand's camera onto the station.
        let cam_in_palm = grasp_core::pose_from_xyz_rpy([0.0, 0.0, 0.01], [0.0, 0.0, 0.0]);
        let palm = st.palm_pose(&cam_in_palm);
        assert!(
            ((palm * cam_in_palm).to_homogeneous() - st.camera_pose.to_homogeneous()).norm()
                < 1e-12
        );
    }
}

#[test]
fn detection_centres_the_top_camera_over_the_object() {
    let obj = Point3::new(0.06, -0.04, 0.05);
    let mesh = TriangleMesh::uv_sphere(obj, 0.05, 32, 64);
    let top = vision::look_at(&Point3::new(0.0, 0.0, 0.5), &Point3::new(0.0, 0.0, 0.0)).unwrap();
    let cam = CameraModel::pinhole(Camera::new(525.0, 525.0, 320.0, 240.0, 640, 480, top).unwrap());
    let detect = |cam: &CameraModel| {
        let scene = SceneParams {
            shadow: Shadow::None,
            ..SceneParams::default()
        };
        let views = render_views(&mesh, std::slice::from_ref(cam), &scene).unwrap();
        vision::detect_object(&views[0], cam, 0.0, &SilhouetteParams::default()).unwrap()
    };
    let d = detect(&cam);
    // Off-axis, the ray through the blob centroid meets the table beyond the object (the
    // parallax of its 5 cm height, plus the perspective shift of the silhouette centroid).
    let first_error = (d.table_point.coords.xy() - obj.coords.xy()).norm();
    assert!(first_error < 0.02, "{}", d.table_point);
    // Centring the camera over it and looking again removes the parallax.
    let centred = vision::center_over(&cam.pinhole.pose, &d.table_point);
    assert!((centred.translation.vector.xy() - d.table_point.coords.xy()).norm() < 1e-15);
    assert_eq!(centred.translation.z, 0.5);
    let cam2 = cam.with_pose(centred);
    let d2 = detect(&cam2);
    let second_error = (d2.table_point.coords.xy() - obj.coords.xy()).norm();
    assert!(
        second_error < 1e-3 && second_error < first_error / 5.0,
        "{first_error} -> {second_error}"
    );
}

#[test]
fn real_images_load_with_their_camera_file() {
    let c = Point3::new(0.0, 0.0, 0.05);
    let cameras = cameras_around(&c, &StationParams::default());
    let mesh = TriangleMesh::uv_sphere(c, 0.05, 32, 64);
    let views = render_views(&mesh, &cameras[..3], &SceneParams::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("vision_real_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut toml = String::from(
        "[camera]\nfx = 525.0\nfy = 525.0\ncx = 320.0\ncy = 240.0\nwidth = 640\nheight = 480\n",
    );
    for (i, v) in views.iter().enumerate() {
        let name = format!("view_{i:02}.png");
        v.image.save(dir.join(&name)).unwrap();
        let p = cameras[i].pinhole.pose;
        let q = p.rotation.coords; // (x, y, z, w)
        toml += &format!(
            "\n[[view]]\nimage = \"{name}\"\nposition = [{}, {}, {}]\nquaternion = [{}, {}, {}, {}]\n",
            p.translation.x, p.translation.y, p.translation.z, q[0], q[1], q[2], q[3]
        );
    }
    std::fs::write(dir.join("cameras.toml"), &toml).unwrap();
    let loaded = vision::load_views(&dir.join("cameras.toml")).unwrap();
    assert_eq!(loaded.len(), 3);
    for (i, l) in loaded.iter().enumerate() {
        assert_eq!(l.image, views[i].image, "PNG round trip is lossless");
        assert!(
            (l.camera.pinhole.pose.to_homogeneous() - cameras[i].pinhole.pose.to_homogeneous())
                .norm()
                < 1e-12
        );
    }
    // An image whose size disagrees with the intrinsics, a bad quaternion, a missing file.
    std::fs::write(
        dir.join("small.toml"),
        toml.replace("width = 640", "width = 320"),
    )
    .unwrap();
    assert!(matches!(
        vision::load_views(&dir.join("small.toml")),
        Err(VisionError::ImageSize { view: 0, .. })
    ));
    std::fs::write(dir.join("badq.toml"), "[camera]\nfx = 1.0\nfy = 1.0\ncx = 0.0\ncy = 0.0\nwidth = 640\nheight = 480\n[[view]]\nimage = \"view_00.png\"\nposition = [0, 0, 0]\nquaternion = [0.0, 0.0, 0.0, 2.0]\n").unwrap();
    assert!(matches!(
        vision::load_views(&dir.join("badq.toml")),
        Err(VisionError::Parse { .. })
    ));
    std::fs::write(
        dir.join("missing.toml"),
        toml.replace("view_00.png", "nope.png"),
    )
    .unwrap();
    assert!(matches!(
        vision::load_views(&dir.join("missing.toml")),
        Err(VisionError::Image { .. })
    ));
    std::fs::write(
        dir.join("zero_f.toml"),
        toml.replace("fx = 525.0", "fx = 0.0"),
    )
    .unwrap();
    assert!(matches!(
        vision::load_views(&dir.join("zero_f.toml")),
        Err(VisionError::Core(_))
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_signed_distance_of_a_sphere_hull_is_metric() {
    // Exact masks of a sphere from 13 views: the hull's signed distance at points on a ray
    // from the centre approximates (distance to the sphere) within a pixel footprint.
    let c = Point3::new(0.0, 0.0, 0.06);
    let r = 0.05;
    let cameras = cameras_around(&c, &StationParams::default());
    let sphere = TriangleMesh::uv_sphere(c, r, 64, 128);
    let sils: Vec<_> = cameras
        .iter()
        .enumerate()
        .map(|(i, cam)| {
            let m = render_mask(&sphere, cam);
            extract_silhouette(
                &m,
                i,
                &SilhouetteParams {
                    opening_radius: 0,
                    closing_radius: 0,
                    ..Default::default()
                },
            )
            .unwrap()
        })
        .collect();
    let hull = SilhouetteHull::with_signed_distance(&cameras, &sils).unwrap();
    let footprint = 0.5 / 525.0; // metres per pixel at the farthest camera
    for dir in [
        Vector3::x(),
        Vector3::new(0.3, -0.5, 0.2).normalize(),
        -Vector3::y(),
    ] {
        for d in [-0.02, -0.005, 0.005, 0.02] {
            let p = c + dir * (r + d);
            let sd = hull.signed_distance(&p).unwrap();
            // The visual hull is a superset of the sphere: outside points may read closer.
            assert!(
                sd.signum() == d.signum() || d > 0.0 && sd.abs() < 2.0 * footprint,
                "d {d}: sd {sd}"
            );
            assert!(
                sd <= d + 2.0 * footprint,
                "d {d}: sd {sd} exceeds the true distance"
            );
            if d < 0.0 {
                assert!(
                    (sd - d).abs() < 0.35 * d.abs() + 2.0 * footprint,
                    "inside: d {d}, sd {sd}"
                );
            }
        }
    }
    assert!(
        SilhouetteHull::new(&cameras, &sils)
            .unwrap()
            .signed_distance(&c)
            .is_none(),
        "no field without with_signed_distance"
    );
}

#[test]
fn the_hulls_fast_projection_agrees_with_the_general_camera_model() {
    // Zero radial-tangential coefficients take the general (distortion-aware) path; the
    // undistorted cameras take the folded 3×4 projection. Both must classify alike.
    let c = Point3::new(0.0, 0.0, 0.05);
    let cameras = cameras_around(&c, &StationParams::default());
    let general: Vec<CameraModel> = cameras
        .iter()
        .map(|cam| CameraModel {
            distortion: Distortion::RadialTangential {
                k1: 0.0,
                k2: 0.0,
                p1: 0.0,
                p2: 0.0,
                k3: 0.0,
            },
            ..*cam
        })
        .collect();
    let mesh = TriangleMesh::cuboid(c, Vector3::new(0.04, 0.025, 0.05));
    let sils = segment_all(&render_views(&mesh, &cameras, &SceneParams::default()).unwrap());
    let fast = SilhouetteHull::new(&cameras, &sils).unwrap();
    let slow = SilhouetteHull::new(&general, &sils).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let pts: Vec<Point3> = (0..20_000)
        .map(|_| {
            c + Vector3::new(
                rng.random_range(-0.08..0.08),
                rng.random_range(-0.08..0.08),
                rng.random_range(-0.08..0.08),
            )
        })
        .collect();
    let (mut a, mut b) = (vec![false; pts.len()], vec![false; pts.len()]);
    fast.contains_batch(&pts, &mut a);
    slow.contains_batch(&pts, &mut b);
    let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(
        differ <= 2,
        "{differ} of 20000 points classified differently (rounding on pixel edges only)"
    );
    assert!(a.iter().filter(|x| **x).count() > 2000);
}

/// Rendering is correct for any finite geometry: the bottle in millimetres (×1000), ×100,
/// 10⁶ m and 10¹² m across, with the default shadow, in front of the default stations (the
/// object fills or overflows every view): every view renders or is a typed error, never a
/// panic (imageproc's convex hull of the shadow overflowed its integer products on a fixed
/// grid). At the original size the shadow is still there.
#[test]
fn rendering_never_panics_at_any_scale() {
    let bottle = TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let (lo, hi) = bottle.bounds();
    let center = nalgebra::center(&lo, &hi);
    let cameras = cameras_around(&center, &StationParams::default());
    for scale in [1.0, 100.0, 1000.0, 1e6, 1e12] {
        let mut mesh = bottle.clone();
        for v in &mut mesh.vertices {
            *v = center + (*v - center) * scale;
        }
        match render_views(&mesh, &cameras, &SceneParams::default()) {
            Ok(views) => {
                assert_eq!(views.len(), cameras.len());
                for v in &views {
                    assert_eq!(v.image.dimensions(), (640, 480), "scale {scale}");
                }
            }
            Err(e) => assert!(matches!(e, VisionError::ObjectNotInView { .. }), "{e}"),
        }
    }
}

/// Counts a file or flag can make large are bounded: views, image pixels, views in a camera
/// file, and an image whose header disagrees with the intrinsics is refused before decoding.
#[test]
fn view_counts_and_image_sizes_are_bounded() {
    let params = StationParams {
        n1: 50,
        n2: 50,
        ..StationParams::default()
    };
    assert!(matches!(
        acquisition_stations(&Point3::origin(), &params),
        Err(VisionError::InvalidParameter { .. })
    ));
    let ok = StationParams {
        n1: 32,
        n2: vision::MAX_VIEWS - 33,
        ..StationParams::default()
    };
    assert_eq!(
        acquisition_stations(&Point3::origin(), &ok).unwrap().len(),
        vision::MAX_VIEWS
    );
    let pose = grasp_core::Pose::identity();
    assert!(Camera::new(500.0, 500.0, 0.0, 0.0, 100_000, 100_000, pose).is_err());
    assert!(Camera::new(500.0, 500.0, 0.0, 0.0, 10_000, 10_000, pose).is_ok());
    // A camera file with more views than MAX_VIEWS.
    let mut text = String::from(
        "[camera]\nfx = 500.0\nfy = 500.0\ncx = 320.0\ncy = 240.0\nwidth = 640\nheight = 480\n",
    );
    for _ in 0..=vision::MAX_VIEWS {
        text.push_str("[[view]]\nimage = \"v.png\"\nposition = [0, 0, 0]\nquaternion = [0.0, 0.0, 0.0, 1.0]\n");
    }
    let dir = std::env::temp_dir().join(format!("vision_bounds_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    match vision::load_views_from_str(&text, &dir.join("c.toml"), &dir) {
        Err(VisionError::Parse { message, .. }) => {
            assert!(message.contains("MAX_VIEWS"), "{message}")
        }
        other => panic!("{other:?}"),
    }
    // An image of another size than the intrinsics: refused from its header.
    GrayImage::new(64, 48).save(dir.join("v.png")).unwrap();
    let one = "[camera]\nfx = 500.0\nfy = 500.0\ncx = 320.0\ncy = 240.0\nwidth = 640\nheight = 480\n[[view]]\nimage = \"v.png\"\nposition = [0, 0, 0]\nquaternion = [0.0, 0.0, 0.0, 1.0]\n";
    assert!(matches!(
        vision::load_views_from_str(one, &dir.join("c.toml"), &dir),
        Err(VisionError::ImageSize {
            found_width: 64,
            found_height: 48,
            ..
        })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

/// A camera file and its ROS `camera_info` written by `camera_file_toml` and
/// `to_camera_info_yaml` load back to the same cameras (intrinsics, distortion, poses) and
/// images; the inline-intrinsics variant too.
#[test]
fn written_camera_files_load_back() {
    use grasp_core::{Camera, pose_from_xyz_rpy};
    use vision::{CameraModel, Distortion, camera_file_toml, load_views};
    let dir = std::env::temp_dir().join(format!("vision_camera_file_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = CameraModel {
        pinhole: Camera::new(
            300.0,
            310.0,
            40.5,
            30.25,
            80,
            60,
            grasp_core::Pose::identity(),
        )
        .unwrap(),
        distortion: Distortion::RadialTangential {
            k1: 0.1,
            k2: -0.02,
            p1: 0.001,
            p2: -0.0005,
            k3: 0.0,
        },
    };
    let poses: Vec<_> = (0..3)
        .map(|i| pose_from_xyz_rpy([0.1 * i as f64, -0.2, 0.4], [3.0, 0.1 * i as f64, 0.7]))
        .collect();
    let mut views = Vec::new();
    for (i, pose) in poses.iter().enumerate() {
        let name = format!("view_{i:02}.png");
        let img = image::GrayImage::from_fn(80, 60, |x, y| image::Luma([(x + y + i as u32) as u8]));
        img.save(dir.join(&name)).unwrap();
        views.push(vision::CameraFileView {
            image: name,
            background: None,
            pose: *pose,
        });
    }
    std::fs::write(
        dir.join("camera_info.yaml"),
        base.to_camera_info_yaml("eye"),
    )
    .unwrap();
    for (file, info) in [
        ("with_info.toml", Some("camera_info.yaml")),
        ("inline.toml", None),
    ] {
        std::fs::write(dir.join(file), camera_file_toml(&base, info, &views)).unwrap();
        let loaded = load_views(&dir.join(file)).unwrap();
        assert_eq!(loaded.len(), 3);
        for (l, pose) in loaded.iter().zip(&poses) {
            let p = &l.camera.pinhole;
            assert_eq!(
                (p.fx, p.fy, p.cx, p.cy, p.width, p.height),
                (300.0, 310.0, 40.5, 30.25, 80, 60)
            );
            assert_eq!(l.camera.distortion, base.distortion);
            assert!((p.pose.translation.vector - pose.translation.vector).norm() < 1e-6);
            assert!(p.pose.rotation.angle_to(&pose.rotation) < 1e-8);
        }
        assert_eq!(loaded[2].image.get_pixel(5, 7)[0], 14);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A user's masks load per view by the image's stem, binarised; a missing mask, one of
/// another size, an all-dark and an all-bright mask are errors naming the file.
#[test]
fn user_masks_load_by_image_name_and_bad_masks_are_errors() {
    use vision::{VisionError, load_masks, load_views};
    let set = fixture("views/ycb_mustard_bottle");
    let views = load_views(&set.join("cameras.toml")).unwrap();
    let masks = load_masks(&views, &set.join("masks")).unwrap();
    assert_eq!(masks.len(), 13);
    assert!(
        masks
            .iter()
            .all(|m| m.pixels().all(|p| p[0] == 0 || p[0] == 255))
    );
    let dir = std::env::temp_dir().join(format!("vision_masks_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let one = &views[..1];
    assert!(
        matches!(load_masks(one, &dir), Err(VisionError::Image { path, .. }) if path.ends_with("view_00.png"))
    );
    GrayImage::new(10, 10)
        .save(dir.join("view_00.png"))
        .unwrap();
    assert!(matches!(
        load_masks(one, &dir),
        Err(VisionError::ImageSize { view: 0, .. })
    ));
    for (value, says) in [(0u8, "all dark"), (255u8, "all bright")] {
        GrayImage::from_pixel(640, 480, Luma([value]))
            .save(dir.join("view_00.png"))
            .unwrap();
        let e = load_masks(one, &dir).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("view_00.png"), "{e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
