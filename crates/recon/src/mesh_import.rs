//! Reading a reticulum back from the PLY that [`crate::mesh_export::write_ply`] writes (a
//! `grasp plan` or `grasp reconstruct` folder's `surface.ply`), through the `ply-rs-bw`
//! parser: ASCII or binary, `double` or `float` coordinates, per-vertex `nx ny nz`, and
//! triangle faces. The neighbours of each point are the vertices it shares a triangle edge
//! with, so the [`SurfaceGrid`] has the reticulum's springs back.

use std::path::Path;

use grasp_core::{Point3, SurfaceGrid, Unit, Vector3};
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

use crate::error::ReconError;

/// A triangulated surface with outward unit normals (the file's frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceMesh {
    /// The surface as points, normals and edge neighbours.
    pub grid: SurfaceGrid,
    /// Its triangles (indices into the grid's points).
    pub triangles: Vec<[usize; 3]>,
}

fn scalar(e: &DefaultElement, key: &str) -> Option<f64> {
    match e.get(key)? {
        Property::Double(v) => Some(*v),
        Property::Float(v) => Some(f64::from(*v)),
        Property::Int(v) => Some(f64::from(*v)),
        Property::UInt(v) => Some(f64::from(*v)),
        Property::Short(v) => Some(f64::from(*v)),
        Property::UShort(v) => Some(f64::from(*v)),
        Property::Char(v) => Some(f64::from(*v)),
        Property::UChar(v) => Some(f64::from(*v)),
        _ => None,
    }
}

fn indices(e: &DefaultElement) -> Option<Vec<i64>> {
    let p = e.get("vertex_indices").or_else(|| e.get("vertex_index"))?;
    Some(match p {
        Property::ListInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
        _ => return None,
    })
}

/// Reads a surface PLY with per-vertex normals and triangle faces. Errors name the file
/// and what is missing: no vertices, a vertex without `x y z` or `nx ny nz`, a zero or
/// non-finite normal, a face that is not a triangle or names a vertex that does not exist.
pub fn read_surface_ply(path: &Path) -> Result<SurfaceMesh, ReconError> {
    let bad = |message: String| ReconError::SurfaceFile {
        path: path.to_path_buf(),
        message,
    };
    let mut file = std::fs::File::open(path).map_err(|e| bad(e.to_string()))?;
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut file)
        .map_err(|e| bad(format!("not a PLY file: {e}")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .filter(|v| !v.is_empty())
        .ok_or_else(|| bad("no vertices".into()))?;
    let mut points = Vec::with_capacity(vertices.len());
    let mut normals = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let get = |k: &str| {
            scalar(v, k).ok_or_else(|| {
                bad(format!(
                    "vertex {i} has no numeric `{k}` (a reticulum PLY has x y z nx ny nz)"
                ))
            })
        };
        let p = Point3::new(get("x")?, get("y")?, get("z")?);
        let n = Vector3::new(get("nx")?, get("ny")?, get("nz")?);
        let finite = p.iter().chain(n.iter()).all(|c| c.is_finite());
        let len = n.norm();
        if !finite || len < 1e-12 {
            return Err(bad(format!(
                "vertex {i} has a non-finite coordinate or a zero normal"
            )));
        }
        points.push(p);
        normals.push(Unit::new_unchecked(n / len));
    }
    let mut triangles = Vec::new();
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    for (f, face) in ply.payload.get("face").into_iter().flatten().enumerate() {
        let idx = indices(face).ok_or_else(|| bad(format!("face {f} has no vertex_indices")))?;
        if idx.len() != 3 {
            return Err(bad(format!(
                "face {f} has {} vertices (a reticulum is triangles)",
                idx.len()
            )));
        }
        let mut t = [0usize; 3];
        for (k, &i) in idx.iter().enumerate() {
            t[k] = usize::try_from(i)
                .ok()
                .filter(|&i| i < points.len())
                .ok_or_else(|| bad(format!("face {f} names vertex {i} of {}", points.len())))?;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                if !neighbours[a].contains(&b) {
                    neighbours[a].push(b);
                }
                if !neighbours[b].contains(&a) {
                    neighbours[b].push(a);
                }
            }
        }
        triangles.push(t);
    }
    let grid = SurfaceGrid::new(points, normals, neighbours).map_err(|e| bad(e.to_string()))?;
    Ok(SurfaceMesh { grid, triangles })
}
