//! The visual preshape through the real vision path: rendered views of the real meshes and
//! of analytic shapes, segmented, triangulated and preshaped.

use grasp_pipeline::grasp_core::{Ellipsoid, Matrix3, Point3, Rotation3, Vector3};
use grasp_pipeline::triangle_mesh::TriangleMesh;
use grasp_pipeline::{VisualPreshapeParams, visual_preshape};
use repo_fixtures::fixture;

#[test]
fn the_polyhedron_and_the_ellipsoid_contain_the_real_meshes() {
    let bottle = TriangleMesh::load(&fixture("third_party/ycb_006_mustard_bottle.obj")).unwrap();
    let mut koala = TriangleMesh::load(&fixture("third_party/koala_low_resolution.obj")).unwrap();
    koala.fit_size(0.15).unwrap();
    for (name, mesh) in [("bottle", bottle), ("koala", koala)] {
        let (lo, _) = mesh.bounds();
        let r = visual_preshape(&mesh, lo.z, &VisualPreshapeParams::default()).unwrap();
        assert_eq!(r.cameras.len(), 13);
        for v in &mesh.vertices {
            let viol = r.preshape.halfspaces.max_violation(v);
            assert!(viol <= 1e-9, "{name}: vertex {v} is outside P by {viol} m");
        }
        assert_eq!(
            r.preshape.ellipsoid.fraction_inside(&mesh.vertices),
            1.0,
            "{name}"
        );
        assert!(r.preshape.enlargement.factor >= 1.0);
        // The centroid estimate lies inside the object's bounds.
        let (lo, hi) = mesh.bounds();
        let c = r.centroid.point;
        assert!(
            (0..3).all(|k| c[k] > lo[k] && c[k] < hi[k]),
            "{name}: centroid {c}"
        );
    }
}

#[test]
fn a_ten_centimetre_sphere_is_centred_within_two_millimetres() {
    let center = Point3::new(0.03, -0.02, 0.05);
    let mesh = TriangleMesh::uv_sphere(center, 0.05, 48, 96);
    let r = visual_preshape(&mesh, 0.0, &VisualPreshapeParams::default()).unwrap();
    let err = (r.centroid.point - center).norm();
    assert!(err < 2e-3, "centre error {err} m");
    assert!((r.detected_table_point.coords.xy() - center.coords.xy()).norm() < 0.02);
    assert!(r.preshape.ellipsoid.fraction_inside(&mesh.vertices) == 1.0);
}

#[test]
fn an_ellipsoidal_object_gives_aligned_axes() {
    // A lying ellipsoid (semi-axes 6, 3.5, 2.5 cm), turned by 35° about z, resting on the table.
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 35f64.to_radians());
    let semi = Vector3::new(0.06, 0.035, 0.025);
    let center = Point3::new(0.0, 0.0, 0.025);
    let mesh = TriangleMesh::uv_sphere(Point3::origin(), 1.0, 48, 96).transformed(
        &(rot.matrix() * Matrix3::from_diagonal(&semi)),
        &center.coords,
    );
    let truth = Ellipsoid::new(center, *rot.matrix(), semi).unwrap();
    let r = visual_preshape(&mesh, 0.0, &VisualPreshapeParams::default()).unwrap();
    let e = r.preshape.ellipsoid;
    // The horizontal principal axes of the preshape align with the object's.
    let major = e.axes.column(0).into_owned();
    let true_major = truth.axes.column(0).into_owned();
    let angle = major.dot(&true_major).abs().min(1.0).acos().to_degrees();
    assert!(angle < 5.0, "major axis off by {angle:.2}°");
    assert!(e.fraction_inside(&mesh.vertices) == 1.0);
}

/// Photos become an acquisition: the views keep their cameras and images (no ground-truth
/// mask), the table point is where the optical axes meet; too few views, or axes that never
/// meet, are errors that say so.
#[test]
fn photos_become_an_acquisition() {
    use grasp_pipeline::acquisition_from_views;
    use grasp_pipeline::grasp_core::{Camera, Point3};
    use grasp_pipeline::vision::{CameraModel, LoadedView, look_at};
    let target = Point3::new(0.02, -0.01, 0.0);
    let view = |eye: Point3| LoadedView {
        camera: CameraModel::pinhole(
            Camera::new(
                525.0,
                525.0,
                320.0,
                240.0,
                640,
                480,
                look_at(&eye, &target).unwrap(),
            )
            .unwrap(),
        ),
        image: grasp_pipeline::vision::GrayImage::new(640, 480),
        colour: None,
        empty_table: None,
        image_path: "view.png".into(),
    };
    let eyes = [
        Point3::new(0.3, 0.0, 0.3),
        Point3::new(-0.2, 0.25, 0.35),
        Point3::new(0.0, -0.3, 0.25),
        Point3::new(0.02, -0.01, 0.5),
    ];
    let acq = acquisition_from_views(eyes.iter().map(|e| view(*e)).collect()).unwrap();
    assert_eq!(acq.cameras.len(), 4);
    assert!(
        acq.views
            .iter()
            .all(|v| !v.has_mask() && v.image.width() == 640)
    );
    assert!((acq.detected_table_point - target).norm() < 1e-9);
    let two = acquisition_from_views(eyes[..2].iter().map(|e| view(*e)).collect());
    assert!(
        matches!(two, Err(grasp_pipeline::PipelineError::Usage { message }) if message.contains("2 views"))
    );
    // Three cameras side by side looking the same way: their axes never meet.
    let parallel: Vec<LoadedView> = (0..3)
        .map(|i| {
            let eye = Point3::new(0.1 * i as f64, 0.0, 0.5);
            let mut v = view(eye);
            v.camera = v
                .camera
                .with_pose(look_at(&eye, &Point3::new(eye.x, 0.0, 0.0)).unwrap());
            v
        })
        .collect();
    assert!(acquisition_from_views(parallel).is_err());
}
