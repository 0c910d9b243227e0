//! `scene.glb`: a planned grasp as a glTF 2.0 binary scene that Blender, a browser glTF
//! viewer or `trimesh` opens — the reconstructed surface, the floating points the fingertips
//! visited, their planned paths, the contacts with their normals, and the hand at its final
//! configuration (its collision shapes placed by forward kinematics, the palm at the
//! grasp's pose).
//!
//! **Frames and units.** Every position is in metres. The scene's one root node,
//! [`ROOT_NODE`], carries the turn from floatgrasp's `world` (the table frame: z up, the
//! table at z = 0) to glTF's y-up convention (a −90° rotation about x), so every node below
//! it is in `world` coordinates exactly as `grasp.json` writes them. Node names:
//!
//! | node | content |
//! |---|---|
//! | `surface` | the final reticulum as triangles with its outward normals |
//! | `floating_points` | every visited floating point `c + δ_f n` (points) |
//! | `visits_<finger>` | the finger's floating points joined in visiting order (line strip) |
//! | `path_<finger>` | the planned fingertip path of `trajectory.json` (line strip) |
//! | `contact_<finger>` | translation = the contact point; its mesh: the outward normal, 2 cm (lines) |
//! | `hand` | the hand's root link frame in `world` (`palm pose · T_root_palm⁻¹`) |
//! | `link_<name>` | child of `hand`: the link's pose in the root link's frame at the final `q` |
//! | `link_<name>_shape_<k>` | child of its link: the collision shape's `origin`, its boundary mesh |
//! | `object` | with a [`SceneMotion`] only: the parent of `surface` and the `contact_<finger>` nodes, the object's displacement from its grasped pose |
//!
//! **Motion.** With a [`SceneMotion`] (a manipulation, `grasp manipulate --grasp`'s
//! `manipulation.glb`), the file has one animation, `manipulation`: linear samplers over the
//! motion's times (s) driving the `object` node's translation and rotation and every
//! `link_<name>` node's pose (forward kinematics of each sample's configuration); the palm
//! stays where it grasped. Viewers play it (Blender: the timeline; three.js / model-viewer:
//! the animation's name).
//!
//! Geometry is stored as `f32` (glTF's only float type), so positions keep about 7
//! significant digits (0.1 µm at 1 m).

use std::borrow::Cow;
use std::collections::BTreeMap;

use gltf::json;
use gltf::json::validation::{Checked, USize64};
use grasp_core::{Isometry3, Point3, Unit, Vector3};
use grasp_planner::TargetVisit;
use hand_model::{Hand, HandError};

/// The name of the scene's root node (the `world` → y-up turn).
pub const ROOT_NODE: &str = "floatgrasp_world";

/// Length of each contact's normal segment (m).
pub const CONTACT_NORMAL_LENGTH: f64 = 0.02;

/// Errors of [`write_scene_glb`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A hand query failed (a configuration of the wrong length or outside the limits).
    #[error("scene: the hand at its final configuration: {0}")]
    Hand(#[from] HandError),
    /// The scene's inputs disagree.
    #[error("scene: {what}: expected {expected}, found {found}")]
    LengthMismatch {
        /// Which list.
        what: &'static str,
        /// Its expected length.
        expected: usize,
        /// Its length.
        found: usize,
    },
    /// A non-finite coordinate.
    #[error("scene: {what} has a non-finite coordinate")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A triangle names a vertex that does not exist.
    #[error("scene: surface triangle {triangle} names vertex {vertex} of {vertices}")]
    BadTriangle {
        /// The triangle's index.
        triangle: usize,
        /// The vertex it names.
        vertex: usize,
        /// How many vertices there are.
        vertices: usize,
    },
    /// The file could not be written.
    #[error("scene: cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The glTF could not be serialised.
    #[error("scene: writing glTF: {0}")]
    Gltf(String),
}

/// One finger's part of the scene.
#[derive(Debug, Clone, Copy)]
pub struct SceneFinger<'a> {
    /// The finger's name (node names use it).
    pub name: &'a str,
    /// The floating points' origins it visited, in order (`world`, m).
    pub visits: &'a [TargetVisit],
    /// Its contact point and the surface's outward normal there (`world`, m).
    pub contact: (Point3, Unit<Vector3>),
    /// Its planned fingertip path (`world`, m); empty when no trajectory was written.
    pub path: &'a [Point3],
}

/// What [`write_scene_glb`] draws. All positions in `world` (m).
#[derive(Debug, Clone, Copy)]
pub struct GraspScene<'a> {
    /// The final reticulum's points.
    pub surface_points: &'a [Point3],
    /// Their outward unit normals (one per point).
    pub surface_normals: &'a [Unit<Vector3>],
    /// Its triangles (counter-clockwise seen from outside).
    pub surface_triangles: &'a [[usize; 3]],
    /// The grasping fingers.
    pub fingers: &'a [SceneFinger<'a>],
    /// The floating distance δ_f (m): each floating point is `c + δ_f n`.
    pub delta_f: f64,
    /// The hand.
    pub hand: &'a Hand,
    /// Its final full configuration (rad, m).
    pub q: &'a [f64],
    /// The palm link's pose in `world`.
    pub palm_pose: Isometry3,
    /// A motion to animate (a manipulation), or none.
    pub motion: Option<&'a SceneMotion>,
}

/// A manipulation to animate: at each time, the hand's configuration and the object's
/// displacement in `world` from the pose the scene draws it in (`object(t) · object(0)⁻¹`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneMotion {
    /// Sample times (s, increasing).
    pub times: Vec<f64>,
    /// The hand's full configuration at each time.
    pub q: Vec<Vec<f64>>,
    /// The object's displacement at each time (`world`).
    pub object: Vec<Isometry3>,
}

/// Colours (linear RGBA) of the scene's materials.
const GREY: [f32; 4] = [0.62, 0.64, 0.70, 1.0];
const YELLOW: [f32; 4] = [1.0, 0.80, 0.0, 1.0];
const GREEN: [f32; 4] = [0.15, 0.75, 0.25, 1.0];
const RED: [f32; 4] = [0.90, 0.10, 0.10, 1.0];
const HAND: [f32; 4] = [0.35, 0.45, 0.85, 1.0];

/// The scene as GLB bytes (glTF 2.0 binary: one JSON chunk, one BIN chunk).
pub fn scene_glb(scene: &GraspScene<'_>) -> Result<Vec<u8>, SceneError> {
    check(scene)?;
    let mut b = SceneBuilder::default();
    let grey = b.material("surface", GREY, true);
    let yellow = b.material("floating_points", YELLOW, false);
    let green = b.material("paths", GREEN, false);
    let red = b.material("contacts", RED, false);
    let blue = b.material("hand", HAND, false);
    let mesh = b.triangle_mesh(
        "surface",
        scene.surface_points,
        Some(scene.surface_normals),
        &scene
            .surface_triangles
            .iter()
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect::<Vec<_>>(),
        grey,
    );
    // Each node with whether it belongs to the object (moved by a motion), in drawing order.
    let mut children = vec![(true, b.node("surface", Some(mesh), None, Vec::new()))];

    let floating = |v: &TargetVisit| v.position + v.normal.into_inner() * scene.delta_f;
    let all: Vec<Point3> = scene
        .fingers
        .iter()
        .flat_map(|f| f.visits.iter().map(floating))
        .collect();
    if !all.is_empty() {
        let mesh = b.lines("floating_points", &all, json::mesh::Mode::Points, yellow);
        children.push((
            false,
            b.node("floating_points", Some(mesh), None, Vec::new()),
        ));
    }
    for f in scene.fingers {
        let visits: Vec<Point3> = f.visits.iter().map(floating).collect();
        if visits.len() >= 2 {
            let name = format!("visits_{}", f.name);
            let mesh = b.lines(&name, &visits, json::mesh::Mode::LineStrip, green);
            children.push((false, b.node(&name, Some(mesh), None, Vec::new())));
        }
        if f.path.len() >= 2 {
            let name = format!("path_{}", f.name);
            let mesh = b.lines(&name, f.path, json::mesh::Mode::LineStrip, green);
            children.push((false, b.node(&name, Some(mesh), None, Vec::new())));
        }
        let (p, n) = f.contact;
        let name = format!("contact_{}", f.name);
        let normal = [
            Point3::origin(),
            Point3::from(n.into_inner() * CONTACT_NORMAL_LENGTH),
        ];
        let mesh = b.lines(&name, &normal, json::mesh::Mode::Lines, red);
        let at = Isometry3::translation(p.x, p.y, p.z);
        children.push((true, b.node(&name, Some(mesh), Some(&at), Vec::new())));
    }
    let (mut children, object) = if scene.motion.is_some() {
        let (parts, rest): (Vec<_>, Vec<_>) = children.into_iter().partition(|c| c.0);
        let object = b.node(
            "object",
            None,
            None,
            parts.into_iter().map(|c| c.1).collect(),
        );
        let mut rest: Vec<_> = rest.into_iter().map(|c| c.1).collect();
        rest.push(object);
        (rest, Some(object))
    } else {
        (children.into_iter().map(|c| c.1).collect::<Vec<_>>(), None)
    };
    let (hand, links) = hand_node(&mut b, scene, blue)?;
    children.push(hand);
    if let (Some(motion), Some(object)) = (scene.motion, object) {
        animate(&mut b, scene.hand, motion, object, &links)?;
    }

    let turn = Isometry3::rotation(Vector3::x() * -std::f64::consts::FRAC_PI_2);
    let root = b.node(ROOT_NODE, None, Some(&turn), children);
    b.finish(root)
}

/// The `manipulation` animation: the object node's and every link node's pose over time.
fn animate(
    b: &mut SceneBuilder,
    hand: &Hand,
    motion: &SceneMotion,
    object: json::Index<json::Node>,
    links: &[json::Index<json::Node>],
) -> Result<(), SceneError> {
    let times: Vec<f32> = motion.times.iter().map(|&t| t as f32).collect();
    let input = b.floats(&times, json::accessor::Type::Scalar, true, None);
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut track = |b: &mut SceneBuilder, node, poses: &[Isometry3]| {
        let t: Vec<f32> = poses
            .iter()
            .flat_map(|p| f32_point(&Point3::from(p.translation.vector)))
            .collect();
        let r: Vec<f32> = poses
            .iter()
            .flat_map(|p| {
                let q = p.rotation.quaternion();
                [q.i as f32, q.j as f32, q.k as f32, q.w as f32]
            })
            .collect();
        for (values, ty, path) in [
            (
                t,
                json::accessor::Type::Vec3,
                json::animation::Property::Translation,
            ),
            (
                r,
                json::accessor::Type::Vec4,
                json::animation::Property::Rotation,
            ),
        ] {
            let output = b.floats(&values, ty, false, None);
            channels.push(json::animation::Channel {
                sampler: json::Index::new(samplers.len() as u32),
                target: json::animation::Target {
                    node,
                    path: Checked::Valid(path),
                    extensions: None,
                    extras: Default::default(),
                },
                extensions: None,
                extras: Default::default(),
            });
            samplers.push(json::animation::Sampler {
                input,
                interpolation: Checked::Valid(json::animation::Interpolation::Linear),
                output,
                extensions: None,
                extras: Default::default(),
            });
        }
    };
    track(b, object, &motion.object);
    let mut per_link: Vec<Vec<Isometry3>> = vec![Vec::with_capacity(motion.q.len()); links.len()];
    for q in &motion.q {
        for (l, pose) in hand.link_poses(q)?.into_iter().enumerate() {
            per_link[l].push(pose);
        }
    }
    for (node, poses) in links.iter().zip(&per_link) {
        track(b, *node, poses);
    }
    b.root.push(json::Animation {
        name: Some("manipulation".to_string()),
        channels,
        samplers,
        extensions: None,
        extras: Default::default(),
    });
    Ok(())
}

/// The `hand` node: the root link's frame in `world`, each link below it at its pose, each
/// collision shape below its link.
fn hand_node(
    b: &mut SceneBuilder,
    scene: &GraspScene<'_>,
    material: json::Index<json::Material>,
) -> Result<(json::Index<json::Node>, Vec<json::Index<json::Node>>), SceneError> {
    let hand = scene.hand;
    let poses = hand.link_poses(scene.q)?;
    let root = hand.base_in_world(&poses, &scene.palm_pose);
    let mut links = Vec::new();
    for (l, link) in hand.links().iter().enumerate() {
        let mut shapes = Vec::new();
        for (k, shape) in link.collision.iter().enumerate() {
            let Some((vertices, triangles)) = shape.boundary_mesh() else {
                continue;
            };
            let name = format!("link_{}_shape_{k}", link.name);
            let mesh = b.triangle_mesh(&name, &vertices, None, &triangles, material);
            shapes.push(b.node(&name, Some(mesh), Some(&shape.origin), Vec::new()));
        }
        let name = format!("link_{}", link.name);
        links.push(b.node(&name, None, Some(&poses[l]), shapes));
    }
    let hand_node = b.node("hand", None, Some(&root), links.clone());
    Ok((hand_node, links))
}

/// The consistency checks of [`scene_glb`].
fn check(scene: &GraspScene<'_>) -> Result<(), SceneError> {
    let n = scene.surface_points.len();
    if scene.surface_normals.len() != n {
        return Err(SceneError::LengthMismatch {
            what: "surface normals",
            expected: n,
            found: scene.surface_normals.len(),
        });
    }
    for (i, t) in scene.surface_triangles.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v >= n) {
            return Err(SceneError::BadTriangle {
                triangle: i,
                vertex: v,
                vertices: n,
            });
        }
    }
    let finite = |p: &Point3| p.iter().all(|v| v.is_finite());
    if !scene.surface_points.iter().all(finite) {
        return Err(SceneError::NonFinite {
            what: "the surface",
        });
    }
    for f in scene.fingers {
        if !(finite(&f.contact.0)
            && f.path.iter().all(finite)
            && f.visits.iter().all(|v| finite(&v.position)))
        {
            return Err(SceneError::NonFinite {
                what: "a finger's contact, visits or path",
            });
        }
    }
    if !(scene.delta_f.is_finite()
        && scene
            .palm_pose
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite()))
    {
        return Err(SceneError::NonFinite {
            what: "δ_f or the palm pose",
        });
    }
    if let Some(m) = scene.motion {
        for (what, len) in [
            ("motion configurations", m.q.len()),
            ("motion object poses", m.object.len()),
        ] {
            if len != m.times.len() {
                return Err(SceneError::LengthMismatch {
                    what,
                    expected: m.times.len(),
                    found: len,
                });
            }
        }
        let increasing = m.times.windows(2).all(|w| w[1] > w[0]);
        let finite = m.times.iter().all(|t| t.is_finite())
            && m.object.iter().all(|p| {
                p.translation.vector.iter().all(|v| v.is_finite())
                    && p.rotation.coords.iter().all(|v| v.is_finite())
            });
        if !(increasing && finite) {
            return Err(SceneError::NonFinite {
                what: "the motion (times must be finite and increasing)",
            });
        }
    }
    Ok(())
}

/// Accumulates the glTF document and its binary buffer.
#[derive(Default)]
struct SceneBuilder {
    root: json::Root,
    bin: Vec<u8>,
}

impl SceneBuilder {
    fn material(
        &mut self,
        name: &str,
        rgba: [f32; 4],
        double_sided: bool,
    ) -> json::Index<json::Material> {
        self.root.push(json::Material {
            name: Some(name.to_string()),
            double_sided,
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(rgba),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.8),
                ..Default::default()
            },
            ..Default::default()
        })
    }

    /// Appends `bytes` as a buffer view (4-byte aligned) and returns it.
    fn view(
        &mut self,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    /// A `VEC3` float accessor over `points` (with the min/max glTF requires of positions).
    fn vec3(&mut self, points: impl Iterator<Item = [f32; 3]>) -> json::Index<json::Accessor> {
        let values: Vec<f32> = points.flatten().collect();
        self.floats(
            &values,
            json::accessor::Type::Vec3,
            true,
            Some(json::buffer::Target::ArrayBuffer),
        )
    }

    /// A float accessor of `values` (`ty` elements) in a view for `target` (none for
    /// animation data), with its min/max when `bounds` (glTF requires them of positions and
    /// of a sampler's input).
    fn floats(
        &mut self,
        values: &[f32],
        ty: json::accessor::Type,
        bounds: bool,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::Accessor> {
        let width = match ty {
            json::accessor::Type::Vec3 => 3,
            json::accessor::Type::Vec4 => 4,
            _ => 1,
        };
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let count = values.len() / width;
        let (min, max) = if bounds && count > 0 {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for chunk in values.chunks(width) {
                for k in 0..width {
                    lo[k] = lo[k].min(chunk[k]);
                    hi[k] = hi[k].max(chunk[k]);
                }
            }
            (Some(json::Value::from(lo)), Some(json::Value::from(hi)))
        } else {
            (None, None)
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(ty),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A `SCALAR` `u32` index accessor.
    fn indices(&mut self, indices: &[u32]) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(json::buffer::Target::ElementArrayBuffer));
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(indices.len()),
            component_type: Checked::Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::U32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn mesh(
        &mut self,
        name: &str,
        attributes: BTreeMap<Checked<json::mesh::Semantic>, json::Index<json::Accessor>>,
        indices: Option<json::Index<json::Accessor>>,
        mode: json::mesh::Mode,
        material: json::Index<json::Material>,
    ) -> json::Index<json::Mesh> {
        self.root.push(json::Mesh {
            name: Some(name.to_string()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices,
                material: Some(material),
                mode: Checked::Valid(mode),
                targets: None,
            }],
            weights: None,
            extensions: None,
            extras: Default::default(),
        })
    }

    fn triangle_mesh(
        &mut self,
        name: &str,
        points: &[Point3],
        normals: Option<&[Unit<Vector3>]>,
        triangles: &[[u32; 3]],
        material: json::Index<json::Material>,
    ) -> json::Index<json::Mesh> {
        let mut attributes = BTreeMap::new();
        let positions = self.vec3(points.iter().map(f32_point));
        attributes.insert(Checked::Valid(json::mesh::Semantic::Positions), positions);
        if let Some(normals) = normals {
            let normals = self.vec3(
                normals
                    .iter()
                    .map(|n| f32_point(&Point3::from(n.into_inner()))),
            );
            attributes.insert(Checked::Valid(json::mesh::Semantic::Normals), normals);
        }
        let flat: Vec<u32> = triangles.iter().flatten().copied().collect();
        let indices = self.indices(&flat);
        self.mesh(
            name,
            attributes,
            Some(indices),
            json::mesh::Mode::Triangles,
            material,
        )
    }

    fn lines(
        &mut self,
        name: &str,
        points: &[Point3],
        mode: json::mesh::Mode,
        material: json::Index<json::Material>,
    ) -> json::Index<json::Mesh> {
        let positions = self.vec3(points.iter().map(f32_point));
        let attributes =
            BTreeMap::from([(Checked::Valid(json::mesh::Semantic::Positions), positions)]);
        self.mesh(name, attributes, None, mode, material)
    }

    fn node(
        &mut self,
        name: &str,
        mesh: Option<json::Index<json::Mesh>>,
        pose: Option<&Isometry3>,
        children: Vec<json::Index<json::Node>>,
    ) -> json::Index<json::Node> {
        let (translation, rotation) = match pose {
            Some(p) => {
                let t = p.translation.vector;
                let q = p.rotation.quaternion();
                (
                    Some([t.x as f32, t.y as f32, t.z as f32]),
                    Some(json::scene::UnitQuaternion([
                        q.i as f32, q.j as f32, q.k as f32, q.w as f32,
                    ])),
                )
            }
            None => (None, None),
        };
        self.root.push(json::Node {
            name: Some(name.to_string()),
            mesh,
            translation,
            rotation,
            children: (!children.is_empty()).then_some(children),
            ..Default::default()
        })
    }

    /// The document with `root` as its one scene's node, as GLB bytes.
    fn finish(mut self, root: json::Index<json::Node>) -> Result<Vec<u8>, SceneError> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.root.push(json::Buffer {
            byte_length: USize64::from(self.bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let scene = self.root.push(json::Scene {
            name: Some("grasp".to_string()),
            nodes: vec![root],
            extensions: None,
            extras: Default::default(),
        });
        self.root.scene = Some(scene);
        self.root.asset.generator = Some(format!("floatgrasp {}", env!("CARGO_PKG_VERSION")));
        let mut text = self
            .root
            .to_string()
            .map_err(|e| SceneError::Gltf(e.to_string()))?;
        while text.len() % 4 != 0 {
            text.push(' ');
        }
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: 0, // computed by the writer
            },
            json: Cow::Owned(text.into_bytes()),
            bin: Some(Cow::Owned(self.bin)),
        };
        glb.to_vec().map_err(|e| SceneError::Gltf(e.to_string()))
    }
}

fn f32_point(p: &Point3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// Writes [`scene_glb`] to `path`.
pub fn write_scene_glb(scene: &GraspScene<'_>, path: &std::path::Path) -> Result<(), SceneError> {
    let bytes = scene_glb(scene)?;
    std::fs::write(path, bytes).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })
}
