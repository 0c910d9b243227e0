//! Procedural object meshes: the bottle-like object of the default scene (a surface of
//! revolution, so the main job needs no file) and the procedural shapes of the unseen-objects
//! set (a sphere, an egg and a cylinder lying down, a tall box, a flat plate, a torus, two
//! cubes side by side).
//!
//! Frame: each mesh is in its own object frame, metres, z up, resting on the table plane
//! z = 0 (its lowest point); triangles wind outward.

use grasp_core::Point3;

use crate::error::MeshError;
use crate::triangle_mesh::TriangleMesh;

/// Largest bounding-box side (m) of the procedural shapes (their design size).
pub const PROCEDURAL_OBJECT_SIZE: f64 = 0.14;
/// Radius (m) of the bottle-like profile at height `z` (m) above its base: a 3 cm body up to
/// 7 cm, a rounded shoulder to a 1.3 cm neck from 9.5 cm, the mouth at 12 cm.
fn bottle_radius(z: f64) -> f64 {
    let (body, neck) = (0.03, 0.013);
    if z < 0.07 {
        body
    } else if z < 0.095 {
        let t = (z - 0.07) / 0.025;
        let s = t * t * (3.0 - 2.0 * t);
        body + (neck - body) * s
    } else {
        neck
    }
}

/// The bottle-like object standing on a table at z = 0, axis along world z through the
/// origin, 12 cm tall: `slices` around the axis (≥ 8) and `stacks` along it (≥ 4), closed by
/// flat caps, outward winding.
pub fn bottle_like_mesh(slices: usize, stacks: usize) -> Result<TriangleMesh, MeshError> {
    let (slices, stacks) = (slices.max(8), stacks.max(4));
    let height = 0.12;
    let mut vertices = Vec::with_capacity(slices * (stacks + 1) + 2);
    for i in 0..=stacks {
        let z = height * i as f64 / stacks as f64;
        let r = bottle_radius(z);
        for j in 0..slices {
            let a = std::f64::consts::TAU * j as f64 / slices as f64;
            vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let bottom = vertices.len() as u32;
    vertices.push(Point3::new(0.0, 0.0, 0.0));
    let top = vertices.len() as u32;
    vertices.push(Point3::new(0.0, 0.0, height));
    let idx = |i: usize, j: usize| (i * slices + j % slices) as u32;
    let mut triangles = Vec::with_capacity(2 * slices * (stacks + 1));
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for j in 0..slices {
        triangles.push([bottom, idx(0, j + 1), idx(0, j)]);
        triangles.push([top, idx(stacks, j), idx(stacks, j + 1)]);
    }
    TriangleMesh::new(vertices, triangles)
}

/// A closed mesh on a `(u, v)` grid, `u` around (`nu` ≥ 3, periodic) and `v` along
/// (`nv` ≥ 1 rows of quads; periodic when `closed_v`), from `point(u, v)` with `u, v` in
/// `[0, 1)`; open `v` ends are capped with fans. Winding outward for a point function that is
/// counter-clockwise in `u` seen from `+v`'s outside.
fn grid_mesh(
    nu: usize,
    nv: usize,
    closed_v: bool,
    point: impl Fn(f64, f64) -> Point3,
) -> Result<TriangleMesh, MeshError> {
    let rows = if closed_v { nv } else { nv + 1 };
    let mut vertices = Vec::with_capacity(nu * rows + 2);
    for j in 0..rows {
        for i in 0..nu {
            vertices.push(point(i as f64 / nu as f64, j as f64 / nv as f64));
        }
    }
    let id = |i: usize, j: usize| ((j % rows) * nu + i % nu) as u32;
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    if !closed_v {
        let centre = |j: usize| {
            let s = (0..nu).fold(Point3::origin().coords, |acc, i| {
                acc + vertices[j * nu + i].coords
            });
            Point3::from(s / nu as f64)
        };
        let (c0, c1) = (centre(0), centre(nv));
        let k0 = vertices.len() as u32;
        vertices.push(c0);
        vertices.push(c1);
        for i in 0..nu {
            triangles.push([k0, id(i + 1, 0), id(i, 0)]);
            triangles.push([k0 + 1, id(i, nv), id(i + 1, nv)]);
        }
    }
    TriangleMesh::new(vertices, triangles)
}

/// An axis-aligned box with half extents `h` centred at `c`, outward winding.
fn box_mesh(c: Point3, h: [f64; 3]) -> Result<TriangleMesh, MeshError> {
    let v: Vec<Point3> = (0..8)
        .map(|k| {
            let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
            Point3::new(c.x + s(0) * h[0], c.y + s(1) * h[1], c.z + s(2) * h[2])
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut t = Vec::with_capacity(12);
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    TriangleMesh::new(v, t)
}

fn merged(a: TriangleMesh, b: TriangleMesh) -> Result<TriangleMesh, MeshError> {
    let offset = a.vertices.len() as u32;
    let mut vertices = a.vertices;
    vertices.extend(b.vertices);
    let mut triangles = a.triangles;
    triangles.extend(b.triangles.iter().map(|t| t.map(|i| i + offset)));
    TriangleMesh::new(vertices, triangles)
}

/// The procedural shapes of the set (name, mesh at its final size on the table, z = 0 the
/// lowest point): a sphere, an egg lying down, a cylinder lying down, a tall box, a flat
/// plate lying on the table, a torus lying on the table (a hole), two separate cubes side by
/// side, and the bottle-like object of the default scene.
pub fn procedural_shapes() -> Result<Vec<(String, TriangleMesh)>, MeshError> {
    use std::f64::consts::{PI, TAU};
    let r = PROCEDURAL_OBJECT_SIZE / 2.0;
    let mut shapes = vec![
        (
            "sphere".to_string(),
            TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.045), 0.045, 24, 36),
        ),
        (
            "egg lying".into(),
            grid_mesh(36, 24, false, |u, v| {
                let (t, p) = (PI * v, TAU * u);
                let x = -(t.cos()) * r;
                let w = 0.035 * t.sin() * (1.0 + 0.2 * t.cos());
                Point3::new(x, w * p.cos(), 0.035 + w * p.sin())
            })?,
        ),
        (
            "cylinder lying".into(),
            grid_mesh(32, 8, false, |u, v| {
                let p = TAU * u;
                Point3::new(r * (2.0 * v - 1.0), 0.03 * p.cos(), 0.03 + 0.03 * p.sin())
            })?,
        ),
        (
            "tall box".into(),
            box_mesh(Point3::new(0.0, 0.0, r), [0.03, 0.025, r])?,
        ),
        (
            "flat plate".into(),
            box_mesh(Point3::new(0.0, 0.0, 0.006), [r, 0.05, 0.006])?,
        ),
        (
            "torus".into(),
            grid_mesh(48, 24, true, |u, v| {
                let (a, b) = (TAU * u, -TAU * v);
                let (big, small) = (r - 0.015, 0.015);
                let rr = big + small * b.cos();
                Point3::new(rr * a.cos(), rr * a.sin(), small + small * b.sin())
            })?,
        ),
        (
            "two cubes".into(),
            merged(
                box_mesh(Point3::new(-0.045, 0.0, 0.025), [0.025; 3])?,
                box_mesh(Point3::new(0.045, 0.0, 0.025), [0.025; 3])?,
            )?,
        ),
        ("bottle-like".into(), bottle_like_mesh(64, 64)?),
    ];
    for (_, m) in &mut shapes {
        let lo = m.bounds().0.z;
        for v in &mut m.vertices {
            v.z -= lo;
        }
    }
    Ok(shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bottle_is_closed_and_outward() {
        let m = bottle_like_mesh(48, 48).unwrap();
        let (lo, hi) = m.bounds();
        assert!((hi.z - 0.12).abs() < 1e-12 && lo.z.abs() < 1e-12);
        assert!((hi.x - 0.03).abs() < 1e-3);
        assert!(m.contains(&Point3::new(0.0, 0.0, 0.05)));
        assert!(m.contains(&Point3::new(0.0, 0.0, 0.11)));
        assert!(!m.contains(&Point3::new(0.02, 0.0, 0.11)));
        assert!(!m.contains(&Point3::new(0.04, 0.0, 0.05)));
    }
}
