//! The embedded default scene of `grasp run`: a bottle-like object built as a surface of
//! revolution, so the main job needs no file.

use grasp_core::Point3;
use vision::{TriangleMesh, VisionError};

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
pub fn bottle_like_mesh(slices: usize, stacks: usize) -> Result<TriangleMesh, VisionError> {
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
