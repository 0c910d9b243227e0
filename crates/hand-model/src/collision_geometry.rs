//! Collision geometry: URDF `<collision>` elements as parry shapes in link frames.
//!
//! Boxes, spheres, cylinders and capsules become the matching parry shapes (URDF cylinders
//! and capsules run along their local z, parry's along y: the conversion rotates them).
//! Meshes (OBJ or STL, read by triangle-mesh, with the URDF `scale`) become the **convex
//! hull** of their vertices:
//! fast, robust distance queries for phalanges and palms. A mesh that cannot be found or
//! parsed is a [`LoadWarning`], never an error: the link keeps its other shapes.

use std::path::{Path, PathBuf};

use crate::parry_bridge::{from_parry_point, parry, to_parry_vector};
use grasp_core::{Point3, Pose, UnitQuaternion, Vector3};
use parry::shape::SharedShape;

use crate::error::HandError;
use crate::mesh_resolver::MeshResolver;

/// What a collision shape was built from.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ShapeSource {
    /// A box with these full side lengths (m).
    Box {
        /// Side lengths along the shape frame's x, y, z.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along the shape frame's z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// A capsule along the shape frame's z (length of the cylindrical part).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// The convex hull of a mesh file's vertices.
    MeshHull {
        /// The resolved file.
        path: PathBuf,
        /// Number of vertices read.
        vertices: usize,
    },
}

/// One collision shape of a link.
///
/// `origin` is `T_link_shape`, the parry shape's frame in the link frame (it already contains
/// the z→y turn for cylinders and capsules).
#[derive(Clone)]
pub struct CollisionShape {
    /// Index of the link that carries the shape.
    pub link: usize,
    /// Shape frame in the link frame.
    pub origin: Pose,
    /// The parry shape.
    pub shape: SharedShape,
    /// What it was built from.
    pub source: ShapeSource,
}

/// Subdivisions of the round shapes' boundary meshes ([`CollisionShape::boundary_mesh`]):
/// around the axis, and from pole to pole.
const ROUND_SUBDIVISIONS: (u32, u32) = (24, 12);

impl CollisionShape {
    /// The shape's boundary as a triangle mesh in the *shape* frame (place it with
    /// `link pose · origin`): vertices (m) and counter-clockwise triangles seen from
    /// outside. Boxes and mesh hulls are exact; spheres, cylinders and capsules are
    /// tessellated with 24 segments around and 12 from pole to pole. `None` for a shape
    /// kind hand-model does not build.
    pub fn boundary_mesh(&self) -> Option<(Vec<Point3>, Vec<[u32; 3]>)> {
        let (around, poles) = ROUND_SUBDIVISIONS;
        let shape = &*self.shape;
        let (vertices, triangles) = if let Some(b) = shape.as_ball() {
            b.to_trimesh(around, poles)
        } else if let Some(c) = shape.as_cuboid() {
            c.to_trimesh()
        } else if let Some(c) = shape.as_cylinder() {
            c.to_trimesh(around)
        } else if let Some(c) = shape.as_capsule() {
            c.to_trimesh(around, poles)
        } else if let Some(c) = shape.as_convex_polyhedron() {
            c.to_trimesh()
        } else {
            return None;
        };
        Some((
            vertices.into_iter().map(from_parry_point).collect(),
            triangles,
        ))
    }
}

impl std::fmt::Debug for CollisionShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionShape")
            .field("link", &self.link)
            .field("origin", &self.origin)
            .field("source", &self.source)
            .finish()
    }
}

/// Something a loader noticed and worked around.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LoadWarning {
    /// A collision mesh could not be found; the link has no shape for it.
    MissingMesh {
        /// The link.
        link: String,
        /// The file name as written in the URDF.
        filename: String,
    },
    /// A collision mesh was found but could not be used.
    BadMesh {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A floating or planar joint off the fingers' chains (the hand's mounting, a sensor
    /// branch) was taken as fixed at its origin.
    FloatingMount {
        /// The joint.
        joint: String,
        /// `floating` or `planar`.
        kind: String,
    },
    /// A `<mimic>` maps its master's range outside the mimic joint's own limits.
    MimicBeyondLimits {
        /// The mimic joint.
        joint: String,
        /// The range the master's limits map to.
        mapped: (f64, f64),
        /// The mimic joint's limits.
        limits: (f64, f64),
    },
    /// A collision primitive with non-positive or non-finite size was skipped.
    DegenerateShape {
        /// The link.
        link: String,
        /// What was wrong.
        message: String,
    },
}

impl std::fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadWarning::MissingMesh { link, filename } => {
                write!(
                    f,
                    "link `{link}`: collision mesh `{filename}` not found; shape skipped"
                )
            }
            LoadWarning::BadMesh {
                link,
                path,
                message,
            } => {
                write!(
                    f,
                    "link `{link}`: collision mesh {} unusable ({message}); shape skipped",
                    path.display()
                )
            }
            LoadWarning::FloatingMount { joint, kind } => write!(
                f,
                "joint `{joint}` is {kind}: off the fingers, taken as fixed at its origin"
            ),
            LoadWarning::MimicBeyondLimits {
                joint,
                mapped,
                limits,
            } => write!(
                f,
                "joint `{joint}` mimic maps its master's range to [{}, {}], outside its own \
                 limits [{}, {}]",
                mapped.0, mapped.1, limits.0, limits.1
            ),
            LoadWarning::DegenerateShape { link, message } => {
                write!(f, "link `{link}`: {message}; shape skipped")
            }
        }
    }
}

/// Rotation that turns parry's y-aligned cylinders/capsules onto URDF's z axis.
fn y_to_z() -> Pose {
    Pose::from_parts(
        Default::default(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    )
}

fn positive(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite() && *v > 0.0)
}

/// Builds the shape for one URDF geometry, or a warning.
pub(crate) fn build_shape(
    link_index: usize,
    link_name: &str,
    origin: Pose,
    geometry: &urdf_rs::Geometry,
    resolver: &MeshResolver,
) -> Result<CollisionShape, LoadWarning> {
    let degenerate = |what: &str| LoadWarning::DegenerateShape {
        link: link_name.to_string(),
        message: format!("{what} has a non-positive or non-finite size"),
    };
    let (shape, source, origin) = match geometry {
        urdf_rs::Geometry::Box { size } => {
            if !positive(&size.0) {
                return Err(degenerate("box"));
            }
            let s = size.0;
            (
                SharedShape::cuboid(s[0] / 2.0, s[1] / 2.0, s[2] / 2.0),
                ShapeSource::Box { size: s },
                origin,
            )
        }
        urdf_rs::Geometry::Sphere { radius } => {
            if !positive(&[*radius]) {
                return Err(degenerate("sphere"));
            }
            (
                SharedShape::ball(*radius),
                ShapeSource::Sphere { radius: *radius },
                origin,
            )
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            if !positive(&[*radius, *length]) {
                return Err(degenerate("cylinder"));
            }
            (
                SharedShape::cylinder(length / 2.0, *radius),
                ShapeSource::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                origin * y_to_z(),
            )
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            if !positive(&[*radius, *length]) {
                return Err(degenerate("capsule"));
            }
            (
                SharedShape::capsule_y(length / 2.0, *radius),
                ShapeSource::Capsule {
                    radius: *radius,
                    length: *length,
                },
                origin * y_to_z(),
            )
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let Some(path) = resolver.resolve(filename) else {
                return Err(LoadWarning::MissingMesh {
                    link: link_name.to_string(),
                    filename: filename.clone(),
                });
            };
            let scale = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
            let bad = |message: String| LoadWarning::BadMesh {
                link: link_name.to_string(),
                path: path.clone(),
                message,
            };
            if !positive(&scale) {
                return Err(bad("non-positive mesh scale".into()));
            }
            let vertices = load_mesh_vertices(&path).map_err(|e| bad(e.to_string()))?;
            let pts: Vec<_> = vertices
                .iter()
                .map(|v| {
                    to_parry_vector(&Vector3::new(
                        v[0] * scale[0],
                        v[1] * scale[1],
                        v[2] * scale[2],
                    ))
                })
                .collect();
            let hull = SharedShape::convex_hull(&pts)
                .ok_or_else(|| bad("the vertices do not span a volume".into()))?;
            (
                hull,
                ShapeSource::MeshHull {
                    path: path.clone(),
                    vertices: pts.len(),
                },
                origin,
            )
        }
    };
    Ok(CollisionShape {
        link: link_index,
        origin,
        shape,
        source,
    })
}

/// Reads the vertex positions of an OBJ or STL file, chosen by extension, through
/// triangle-mesh's loader (its input limits and messages: a directory, a file over
/// `MAX_MESH_BYTES`, an unsupported format, a truncated or garbled file).
pub fn load_mesh_vertices(path: &Path) -> Result<Vec<[f64; 3]>, HandError> {
    let mesh = triangle_mesh::TriangleMesh::load(path).map_err(|source| HandError::MeshLoad {
        path: path.to_path_buf(),
        source,
    })?;
    if mesh.vertices.len() < 4 {
        return Err(HandError::MeshLoad {
            path: path.to_path_buf(),
            source: triangle_mesh::MeshError::Invalid {
                path: path.to_path_buf(),
                message: format!(
                    "only {} vertices: a collision hull needs at least 4",
                    mesh.vertices.len()
                ),
            },
        });
    }
    Ok(mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect())
}
