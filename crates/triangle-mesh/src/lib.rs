//! # triangle-mesh
//!
//! The one home of mesh files in floatgrasp: [`TriangleMesh`] (indexed triangles in the
//! file's own frame, metres), read from OBJ (tobj) or STL (stl_io, binary or ASCII) within
//! the documented input limits ([`MAX_MESH_BYTES`], [`MAX_MESH_TRIANGLES`]; the limits and
//! messages of docs/conventions.md, "Input limits"), with the `--fit-size` scaling and an
//! exact point-in-mesh test; and the procedural objects (the default scene's bottle-like
//! object, the unseen set's shapes). vision renders objects from it; hand-model builds
//! collision hulls from the meshes a URDF names.
//!
//! ```
//! use triangle_mesh::{MeshFormat, TriangleMesh};
//! let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
//! let mut mesh = TriangleMesh::from_bytes(obj.as_bytes(), MeshFormat::Obj)?;
//! assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (4, 4));
//! assert_eq!(mesh.fit_size(0.1)?, 0.1); // the largest side becomes 10 cm
//! assert!(TriangleMesh::from_bytes(b"", MeshFormat::Stl).is_err());
//! # Ok::<(), triangle_mesh::MeshError>(())
//! ```

mod error;
mod procedural_objects;
mod triangle_mesh;

pub use error::MeshError;
pub use procedural_objects::{PROCEDURAL_OBJECT_SIZE, bottle_like_mesh, procedural_shapes};
pub use triangle_mesh::{MAX_MESH_BYTES, MAX_MESH_TRIANGLES, MeshFormat, TriangleMesh};
