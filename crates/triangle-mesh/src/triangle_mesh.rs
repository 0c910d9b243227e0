//! Triangle meshes: loading (OBJ, STL) within input limits, the `--fit-size` scaling, and an
//! exact point-in-mesh test.
//!
//! Placement contract (docs/conventions.md, File contracts): the `world` frame **is** the mesh's own frame; the only
//! transformation ever applied is [`TriangleMesh::fit_size`], a uniform scale about the mesh
//! origin, so every output can be compared with the file directly.

use std::path::Path;

use grasp_core::{Point3, Vector3};

use crate::error::MeshError;

/// Largest mesh file read (bytes): 512 MiB.
pub const MAX_MESH_BYTES: u64 = 512 << 20;

/// Most triangles of a mesh: 2 million (the renderer rasterises every triangle in each of
/// the ~13 views; a grasp needs far fewer — decimate bigger scans).
pub const MAX_MESH_TRIANGLES: usize = 2_000_000;

/// The file formats [`TriangleMesh::from_bytes`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// STL, binary or ASCII.
    Stl,
}

impl std::fmt::Display for MeshFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Obj => "OBJ",
            Self::Stl => "STL",
        })
    }
}

/// An indexed triangle mesh in `world` (= the file's frame), metres after scaling.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside for closed meshes.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A mesh; errors on no triangles, an index out of range or a non-finite vertex.
    pub fn new(vertices: Vec<Point3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let err = |message: String| MeshError::Invalid {
            path: "<memory>".into(),
            message,
        };
        if triangles.is_empty() {
            return Err(err("the mesh has no triangles".into()));
        }
        if vertices.iter().any(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(err("non-finite vertex".into()));
        }
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(err(format!(
                "triangle {t:?} indexes past the {} vertices",
                vertices.len()
            )));
        }
        Ok(Self {
            vertices,
            triangles,
        })
    }

    /// Loads an OBJ (via tobj; `.mtl` files are not read) or STL (via stl_io, binary or
    /// ASCII) file, chosen by extension. Errors name the file and what is wrong: a
    /// directory, a file over [`MAX_MESH_BYTES`], an unsupported format (PLY and others: the
    /// fix is to convert), an empty, truncated or garbled file, more than
    /// [`MAX_MESH_TRIANGLES`] triangles.
    pub fn load(path: &Path) -> Result<Self, MeshError> {
        let err = |message: String| MeshError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        if path.is_dir() {
            return Err(err("is a directory, not a mesh file".into()));
        }
        if !path.is_file() {
            return Err(MeshError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such mesh file"),
            });
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let format = match ext.as_deref() {
            Some("obj") => MeshFormat::Obj,
            Some("stl") => MeshFormat::Stl,
            Some(other) => {
                return Err(err(format!(
                    "`.{other}` meshes are not read (OBJ and STL are): convert it to OBJ or STL \
                     first (e.g. with MeshLab, Blender or trimesh)"
                )));
            }
            None => {
                return Err(err(
                    "no file extension: name it `.obj` or `.stl` after its format".into(),
                ));
            }
        };
        let size = std::fs::metadata(path)
            .map_err(|source| MeshError::Io {
                path: path.to_path_buf(),
                source,
            })?
            .len();
        if size > MAX_MESH_BYTES {
            return Err(err(format!(
                "{size} bytes is over the {MAX_MESH_BYTES}-byte limit (MAX_MESH_BYTES): \
                 decimate the mesh"
            )));
        }
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, format).map_err(|e| match e {
            MeshError::Invalid { message, .. } => err(message),
            other => other,
        })
    }

    /// Parses a mesh from the bytes of an OBJ or STL file (the errors of [`load`](Self::load),
    /// with the path `<memory>`).
    pub fn from_bytes(bytes: &[u8], format: MeshFormat) -> Result<Self, MeshError> {
        let err = |message: String| MeshError::Invalid {
            path: "<memory>".into(),
            message,
        };
        if bytes.is_empty() {
            return Err(err(format!(
                "the file is empty (0 bytes): not an {format} mesh"
            )));
        }
        let (vertices, triangles) =
            match format {
                MeshFormat::Obj => {
                    if std::str::from_utf8(bytes).is_err() {
                        return Err(err(
                            "not a text file: an OBJ mesh is text (`v x y z` and `f i j k` lines)"
                                .into(),
                        ));
                    }
                    let opts = tobj::LoadOptions {
                        triangulate: true,
                        single_index: true,
                        ..Default::default()
                    };
                    // Only positions are read: texture and normal indices are dropped
                    // before tobj sees them (its index arithmetic on `vt`/`vn` overflows on
                    // huge indices — found by the `mesh_obj` fuzz target).
                    let text = positions_only(std::str::from_utf8(bytes).unwrap_or_default());
                    let mut reader = std::io::Cursor::new(text.as_bytes());
                    let (models, _materials) = tobj::load_obj_buf(&mut reader, &opts, |_| {
                        Err(tobj::LoadError::OpenFileFailed)
                    })
                    .map_err(|e| err(format!("not a readable OBJ mesh ({e})")))?;
                    let mut vertices = Vec::new();
                    let mut triangles = Vec::new();
                    for m in &models {
                        let base = vertices.len();
                        if base + m.mesh.positions.len() / 3 > u32::MAX as usize {
                            return Err(err("more vertices than a u32 index holds".into()));
                        }
                        vertices.extend(m.mesh.positions.chunks_exact(3).map(|c| {
                            Point3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]))
                        }));
                        let base = base as u32;
                        triangles.extend(
                            m.mesh
                                .indices
                                .chunks_exact(3)
                                .map(|t| [base + t[0], base + t[1], base + t[2]]),
                        );
                        if triangles.len() > MAX_MESH_TRIANGLES {
                            return Err(err(format!(
                                "more than {MAX_MESH_TRIANGLES} triangles (MAX_MESH_TRIANGLES): \
                             decimate the mesh"
                            )));
                        }
                    }
                    if triangles.is_empty() {
                        return Err(err(
                            "no faces: an OBJ mesh needs `f` lines (is this a point cloud, or not \
                         an OBJ file?)"
                                .into(),
                        ));
                    }
                    (vertices, triangles)
                }
                MeshFormat::Stl => {
                    let ascii = bytes.trim_ascii_start().starts_with(b"solid");
                    let binary_len = |n: u64| 84 + 50 * n;
                    let declared = (bytes.len() >= 84)
                        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
                    // A binary STL whose header says exactly its length is binary even if its
                    // 80-byte header starts with "solid" (many exporters write that).
                    let exact_binary =
                        declared.is_some_and(|n| binary_len(u64::from(n)) == bytes.len() as u64);
                    if !ascii || exact_binary {
                        let Some(n) = declared else {
                            return Err(err(format!(
                                "{} bytes is too short for a binary STL (an 84-byte header) and it \
                             is not an ASCII STL (`solid …`)",
                                bytes.len()
                            )));
                        };
                        if n as usize > MAX_MESH_TRIANGLES {
                            return Err(err(format!(
                                "the binary STL header declares {n} triangles, more than \
                             {MAX_MESH_TRIANGLES} (MAX_MESH_TRIANGLES)"
                            )));
                        }
                        if binary_len(u64::from(n)) > bytes.len() as u64 {
                            return Err(err(format!(
                                "truncated binary STL: the header declares {n} triangles ({} \
                             bytes) but the file has {} bytes",
                                binary_len(u64::from(n)),
                                bytes.len()
                            )));
                        }
                        if n == 0 {
                            return Err(err("the binary STL declares 0 triangles".into()));
                        }
                    }
                    let mut reader = std::io::Cursor::new(bytes);
                    let mesh = stl_io::read_stl(&mut reader)
                        .map_err(|e| err(format!("not a readable STL mesh ({e})")))?;
                    if mesh.faces.len() > MAX_MESH_TRIANGLES {
                        return Err(err(format!(
                            "more than {MAX_MESH_TRIANGLES} triangles (MAX_MESH_TRIANGLES): \
                         decimate the mesh"
                        )));
                    }
                    let vertices = mesh
                        .vertices
                        .iter()
                        .map(|v| Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
                        .collect();
                    let triangles = mesh
                        .faces
                        .iter()
                        .map(|f| {
                            [
                                f.vertices[0] as u32,
                                f.vertices[1] as u32,
                                f.vertices[2] as u32,
                            ]
                        })
                        .collect();
                    (vertices, triangles)
                }
            };
        Self::new(vertices, triangles)
    }

    /// Axis-aligned bounds `(min, max)`.
    pub fn bounds(&self) -> (Point3, Point3) {
        let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }

    /// Scales uniformly about the mesh origin so the largest bounding-box side is `size` m.
    /// Returns the factor applied.
    pub fn fit_size(&mut self, size: f64) -> Result<f64, MeshError> {
        if !(size.is_finite() && size > 0.0) {
            return Err(MeshError::InvalidParameter {
                name: "fit size",
                value: size,
                expected: "finite and > 0",
            });
        }
        let (lo, hi) = self.bounds();
        let side = (hi - lo).max();
        if side <= 0.0 {
            return Err(MeshError::Invalid {
                path: "<memory>".into(),
                message: "the mesh has zero extent".into(),
            });
        }
        let s = size / side;
        for v in &mut self.vertices {
            v.coords *= s;
        }
        Ok(s)
    }

    /// The mean of the vertices.
    pub fn vertex_centroid(&self) -> Point3 {
        let sum = self
            .vertices
            .iter()
            .fold(Vector3::zeros(), |a, v| a + v.coords);
        Point3::from(sum / self.vertices.len() as f64)
    }

    /// The generalised winding number of `p` (Jacobson et al. 2013): ≈ 1 inside a closed,
    /// outward-oriented mesh, ≈ 0 outside, and a graceful in-between for meshes with holes.
    /// Exact O(triangles) sum of signed solid angles (van Oosterom–Strackee).
    pub fn winding_number(&self, p: &Point3) -> f64 {
        let mut total = 0.0;
        for t in &self.triangles {
            let a = self.vertices[t[0] as usize] - p;
            let b = self.vertices[t[1] as usize] - p;
            let c = self.vertices[t[2] as usize] - p;
            let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
            let num = a.dot(&b.cross(&c));
            let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
            total += 2.0 * num.atan2(den);
        }
        total / (4.0 * std::f64::consts::PI)
    }

    /// Whether `p` is inside (winding number > 0.5).
    pub fn contains(&self, p: &Point3) -> bool {
        self.winding_number(p) > 0.5
    }

    /// A UV sphere (for tests and examples): `stacks × slices` quads, outward-oriented.
    pub fn uv_sphere(center: Point3, radius: f64, stacks: usize, slices: usize) -> Self {
        let mut vertices = vec![center + Vector3::z() * radius];
        for i in 1..stacks {
            let th = std::f64::consts::PI * i as f64 / stacks as f64;
            for j in 0..slices {
                let ph = std::f64::consts::TAU * j as f64 / slices as f64;
                vertices.push(
                    center
                        + Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * radius,
                );
            }
        }
        vertices.push(center - Vector3::z() * radius);
        let ring = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
        let south = (vertices.len() - 1) as u32;
        let mut triangles = Vec::new();
        for j in 0..slices {
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
            triangles.push([south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        Self {
            vertices,
            triangles,
        }
    }

    /// An axis-aligned box with the given half extents, outward-oriented.
    pub fn cuboid(center: Point3, half: Vector3) -> Self {
        let mut vertices = Vec::with_capacity(8);
        for i in 0..8 {
            let s = Vector3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            vertices.push(center + s.component_mul(&half));
        }
        let triangles = vec![
            [0, 2, 3],
            [0, 3, 1],
            [4, 5, 7],
            [4, 7, 6], // z−, z+
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3], // y−, y+
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5], // x−, x+
        ];
        Self {
            vertices,
            triangles,
        }
    }

    /// The mesh mapped through an affine map `x ↦ m x + t` (used to make ellipsoids from a
    /// sphere in tests); orientation is kept when `det m > 0`.
    pub fn transformed(&self, m: &grasp_core::Matrix3, t: &Vector3) -> Self {
        Self {
            vertices: self
                .vertices
                .iter()
                .map(|v| Point3::from(m * v.coords + t))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }
}

/// The OBJ text with only what the mesh needs: `vt` and `vn` lines dropped and every face
/// corner `v/vt/vn` cut to `v`.
fn positions_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let body = line.trim_start();
        let keyword = body.split_whitespace().next().unwrap_or("");
        match keyword {
            "vt" | "vn" => continue,
            "f" => {
                out.push('f');
                for corner in body.split_whitespace().skip(1) {
                    out.push(' ');
                    out.push_str(corner.split('/').next().unwrap_or(""));
                }
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winding_number_and_fit_size() {
        let s = TriangleMesh::uv_sphere(Point3::new(0.1, 0.0, 0.0), 0.05, 16, 32);
        assert!((s.winding_number(&Point3::new(0.1, 0.0, 0.0)) - 1.0).abs() < 1e-9);
        assert!(s.winding_number(&Point3::new(0.3, 0.0, 0.0)).abs() < 1e-9);
        let mut b = TriangleMesh::cuboid(Point3::origin(), Vector3::new(1.0, 2.0, 0.5));
        assert!(
            b.contains(&Point3::new(0.9, 1.9, 0.4)) && !b.contains(&Point3::new(1.1, 0.0, 0.0))
        );
        let f = b.fit_size(0.2).unwrap();
        assert!((f - 0.05).abs() < 1e-15);
        let (lo, hi) = b.bounds();
        assert!((hi - lo - Vector3::new(0.1, 0.2, 0.05)).norm() < 1e-15);
        assert!(b.fit_size(f64::NAN).is_err());
        assert!(TriangleMesh::new(vec![Point3::origin()], vec![[0, 1, 2]]).is_err());
    }
}
