//! `scene.glb` read back with the `gltf` crate: node names, counts, transforms and the
//! geometry behind the accessors, and the errors of inconsistent inputs.

use grasp_core::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use grasp_planner::TargetVisit;
use grasp_reports::{
    CONTACT_NORMAL_LENGTH, GraspScene, ROOT_NODE, SceneError, SceneFinger, scene_glb,
};
use hand_model::{Hand, HandOptions};

/// An octahedron of radius 4 cm about (0, 0, 0.05): 6 points, 8 outward triangles.
fn octahedron() -> (Vec<Point3>, Vec<Unit<Vector3>>, Vec<[usize; 3]>) {
    let c = Vector3::new(0.0, 0.0, 0.05);
    let dirs = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    let points = dirs.iter().map(|d| Point3::from(c + d * 0.04)).collect();
    let normals = dirs.iter().map(|d| Unit::new_normalize(*d)).collect();
    let triangles = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    (points, normals, triangles)
}

fn visit(p: Point3, n: Vector3) -> TargetVisit {
    TargetVisit {
        snapshot: 0,
        index: 0,
        position: p,
        normal: Unit::new_normalize(n),
    }
}

/// The composed local transform of a node (translation and rotation only).
fn pose_of(node: &gltf::Node<'_>) -> Isometry3 {
    let (t, r, s) = node.transform().decomposed();
    assert_eq!(s, [1.0, 1.0, 1.0]);
    Isometry3::from_parts(
        Translation3::new(t[0] as f64, t[1] as f64, t[2] as f64),
        UnitQuaternion::from_quaternion(grasp_core::Quaternion::new(
            r[3] as f64,
            r[0] as f64,
            r[1] as f64,
            r[2] as f64,
        )),
    )
}

/// The VEC3 positions of a mesh's first primitive, read from the GLB's binary chunk.
fn positions(doc: &gltf::Gltf, mesh: &gltf::Mesh<'_>) -> Vec<[f32; 3]> {
    let blob = doc.blob.as_ref().expect("a BIN chunk");
    let prim = mesh.primitives().next().unwrap();
    let acc = prim.get(&gltf::Semantic::Positions).unwrap();
    let view = acc.view().unwrap();
    let start = view.offset() + acc.offset();
    (0..acc.count())
        .map(|i| {
            let at = |k: usize| {
                let o = start + 12 * i + 4 * k;
                f32::from_le_bytes(blob[o..o + 4].try_into().unwrap())
            };
            [at(0), at(1), at(2)]
        })
        .collect()
}

#[test]
fn the_scene_reads_back_with_its_nodes_and_transforms() {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let q = hand.mid_configuration();
    let (points, normals, triangles) = octahedron();
    let palm_pose = Isometry3::new(
        Vector3::new(0.01, -0.12, 0.09),
        Vector3::new(1.2, -0.3, 0.4),
    );
    let thumb_visits = [
        visit(points[0], Vector3::x()),
        visit(points[2], Vector3::y()),
    ];
    let index_visits = [visit(points[1], -Vector3::x())];
    let path = [
        Point3::new(0.1, 0.0, 0.1),
        Point3::new(0.07, 0.0, 0.06),
        points[0],
    ];
    let fingers = [
        SceneFinger {
            name: "thumb",
            visits: &thumb_visits,
            contact: (points[0], normals[0]),
            path: &path,
        },
        SceneFinger {
            name: "index",
            visits: &index_visits,
            contact: (points[1], normals[1]),
            path: &[],
        },
    ];
    let scene = GraspScene {
        surface_points: &points,
        surface_normals: &normals,
        surface_triangles: &triangles,
        fingers: &fingers,
        delta_f: 0.01,
        hand: &hand,
        q: &q,
        palm_pose,
        motion: None,
    };
    let bytes = scene_glb(&scene).unwrap();
    assert_eq!(&bytes[0..4], b"glTF");
    let doc = gltf::Gltf::from_slice(&bytes).unwrap();

    // One scene, one root: world (z up) turned to glTF's y up.
    let scene0 = doc.default_scene().unwrap();
    let roots: Vec<_> = scene0.nodes().collect();
    assert_eq!(roots.len(), 1);
    assert_eq!(roots[0].name(), Some(ROOT_NODE));
    let turn = pose_of(&roots[0]);
    assert!((turn * Vector3::z() - Vector3::y()).norm() < 1e-6);
    let names: Vec<&str> = roots[0].children().filter_map(|n| n.name()).collect();
    assert_eq!(
        names,
        [
            "surface",
            "floating_points",
            "visits_thumb",
            "path_thumb",
            "contact_thumb",
            "contact_index",
            "hand"
        ]
    );
    let child = |name: &str| {
        roots[0]
            .children()
            .find(|n| n.name() == Some(name))
            .unwrap()
    };

    // The surface: 6 vertices, 8 triangles, normals attached.
    let surface = child("surface").mesh().unwrap();
    let prim = surface.primitives().next().unwrap();
    assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
    assert_eq!(prim.indices().unwrap().count(), 24);
    assert!(prim.get(&gltf::Semantic::Normals).is_some());
    let surface_positions = positions(&doc, &surface);
    assert_eq!(surface_positions.len(), 6);
    assert!((surface_positions[4][2] - 0.09).abs() < 1e-7);

    // Floating points c + δ_f n of both fingers; the thumb's visits as a strip.
    let floating = positions(&doc, &child("floating_points").mesh().unwrap());
    assert_eq!(floating.len(), 3);
    assert!((floating[0][0] - 0.05).abs() < 1e-7);
    assert_eq!(
        child("path_thumb")
            .mesh()
            .unwrap()
            .primitives()
            .next()
            .unwrap()
            .mode(),
        gltf::mesh::Mode::LineStrip
    );

    // A contact node sits at the contact; its mesh is the 2 cm outward normal.
    let contact = child("contact_index");
    let at = pose_of(&contact);
    assert!((at.translation.vector - points[1].coords).norm() < 1e-7);
    let normal = positions(&doc, &contact.mesh().unwrap());
    assert!((normal[1][0] as f64 + CONTACT_NORMAL_LENGTH).abs() < 1e-7);

    // The hand: one node per link; hand · link places the palm link at the palm pose.
    let hand_node = child("hand");
    let links: Vec<_> = hand_node.children().collect();
    assert_eq!(links.len(), hand.links().len());
    let palm_name = format!("link_{}", hand.links()[hand.palm_link()].name);
    let palm = links
        .iter()
        .find(|n| n.name() == Some(palm_name.as_str()))
        .unwrap();
    let placed = pose_of(&hand_node) * pose_of(palm);
    assert!((placed.translation.vector - palm_pose.translation.vector).norm() < 1e-6);
    assert!(placed.rotation.angle_to(&palm_pose.rotation) < 1e-6);
    // Every collision shape is drawn, below its link.
    let shapes: usize = links.iter().map(|l| l.children().count()).sum();
    let expected: usize = hand.links().iter().map(|l| l.collision.len()).sum();
    assert!(expected > 0);
    assert_eq!(shapes, expected);
}

#[test]
fn inconsistent_inputs_are_errors() {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let q = hand.mid_configuration();
    let (points, normals, triangles) = octahedron();
    let base = GraspScene {
        surface_points: &points,
        surface_normals: &normals,
        surface_triangles: &triangles,
        fingers: &[],
        delta_f: 0.01,
        hand: &hand,
        q: &q,
        palm_pose: Isometry3::identity(),
        motion: None,
    };
    let fewer = &normals[..5];
    assert!(matches!(
        scene_glb(&GraspScene {
            surface_normals: fewer,
            ..base
        }),
        Err(SceneError::LengthMismatch {
            expected: 6,
            found: 5,
            ..
        })
    ));
    let bad = [[0, 1, 9]];
    assert!(matches!(
        scene_glb(&GraspScene {
            surface_triangles: &bad,
            ..base
        }),
        Err(SceneError::BadTriangle {
            triangle: 0,
            vertex: 9,
            vertices: 6
        })
    ));
    let mut nan = points.clone();
    nan[3].y = f64::NAN;
    assert!(matches!(
        scene_glb(&GraspScene {
            surface_points: &nan,
            ..base
        }),
        Err(SceneError::NonFinite { .. })
    ));
    let short = &q[..q.len() - 1];
    assert!(matches!(
        scene_glb(&GraspScene { q: short, ..base }),
        Err(SceneError::Hand(_))
    ));
}

/// With a motion, the scene has one `manipulation` animation: translation and rotation
/// channels for the `object` node (the parent of the surface and the contacts) and every link,
/// linear samplers over the motion's times whose last keys are the last sample's poses; a
/// motion of inconsistent length is an error.
#[test]
fn a_motion_is_an_animation_of_the_object_and_the_links() {
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default()).unwrap();
    let q0 = hand.mid_configuration();
    let mut q1 = q0.clone();
    q1[1] += 0.2;
    let (points, normals, triangles) = octahedron();
    let lift = Isometry3::translation(0.0, 0.0, 0.01);
    let motion = grasp_reports::SceneMotion {
        times: vec![0.0, 0.5, 1.0],
        q: vec![q0.clone(), q0.clone(), q1.clone()],
        object: vec![
            Isometry3::identity(),
            Isometry3::translation(0.0, 0.0, 0.005),
            lift,
        ],
    };
    let fingers = [SceneFinger {
        name: "thumb",
        visits: &[],
        contact: (points[0], normals[0]),
        path: &[],
    }];
    let scene = GraspScene {
        surface_points: &points,
        surface_normals: &normals,
        surface_triangles: &triangles,
        fingers: &fingers,
        delta_f: 0.0,
        hand: &hand,
        q: &q0,
        palm_pose: Isometry3::identity(),
        motion: Some(&motion),
    };
    let bytes = scene_glb(&scene).unwrap();
    let doc = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = doc.blob.clone().expect("a BIN chunk");
    let object = doc.nodes().find(|n| n.name() == Some("object")).unwrap();
    let kids: Vec<_> = object
        .children()
        .filter_map(|c| c.name().map(String::from))
        .collect();
    assert_eq!(kids, ["surface", "contact_thumb"]);
    let animations: Vec<_> = doc.animations().collect();
    assert_eq!(animations.len(), 1);
    let a = &animations[0];
    assert_eq!(a.name(), Some("manipulation"));
    assert_eq!(a.channels().count(), 2 * (1 + hand.links().len()));
    let poses = hand.link_poses(&q1).unwrap();
    for ch in a.channels() {
        let reader = ch.reader(|_| Some(blob.as_slice()));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        assert_eq!(times, [0.0, 0.5, 1.0]);
        let node = ch.target().node();
        let name = node.name().unwrap();
        let want = if name == "object" {
            lift
        } else {
            let l = hand
                .links()
                .iter()
                .position(|l| format!("link_{}", l.name) == name)
                .unwrap();
            poses[l]
        };
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(t) => {
                let last = t.last().unwrap();
                let v = want.translation.vector;
                assert!((last[0] as f64 - v.x).abs() < 1e-6 && (last[2] as f64 - v.z).abs() < 1e-6);
            }
            gltf::animation::util::ReadOutputs::Rotations(r) => {
                let last = r.into_f32().last().unwrap();
                let q = want.rotation.quaternion();
                let dot = last[0] as f64 * q.i
                    + last[1] as f64 * q.j
                    + last[2] as f64 * q.k
                    + last[3] as f64 * q.w;
                assert!(dot.abs() > 1.0 - 1e-6, "{name}");
            }
            _ => panic!("unexpected channel"),
        }
    }
    let short = grasp_reports::SceneMotion {
        q: vec![q0.clone()],
        ..motion.clone()
    };
    assert!(matches!(
        scene_glb(&GraspScene {
            motion: Some(&short),
            ..scene
        }),
        Err(SceneError::LengthMismatch { .. })
    ));
}
