//! The visual hull's boundary as a triangle mesh, by marching tetrahedra with bisected
//! vertices: the best surface any silhouette-driven reconstruction can reach, measured
//! rather than blurred, so that reconstruction accuracy is reported against it honestly.
//!
//! A regular grid of corners (spacing `h`, m) over a box is tested against the hull oracle
//! in one batch. Every cube is split into the six tetrahedra around its main diagonal (the
//! Freudenthal split, the same in every cube, so neighbouring cubes share their faces'
//! diagonals and the mesh is watertight). A tetrahedron whose corners are not all on one
//! side of the boundary gives one or two triangles whose vertices lie on its edges that
//! cross the boundary. Each such vertex is then **bisected on the oracle** along its edge
//! to `h / 2²⁴`, so it lies on the hull's boundary (not at the edge's midpoint, which would
//! bias every figure by up to half a cell). What is left is the chord error between
//! vertices: `O(h² κ)` on curved parts, `O(h)` only along the hull's creases.

use std::collections::HashMap;

use grasp_core::{Point3, VisualHull};
use rayon::prelude::*;

use crate::error::ReconError;

/// The hull's boundary surface (`world`, m). Triangles are counter-clockwise seen from
/// outside (their normals point out of the hull).
#[derive(Debug, Clone)]
pub struct HullSurface {
    /// Vertices, each on the hull's boundary to [`bisection_tolerance`](Self::bisection_tolerance).
    pub vertices: Vec<Point3>,
    /// Triangles (indices into `vertices`).
    pub triangles: Vec<[u32; 3]>,
    /// Grid spacing `h` (m).
    pub spacing: f64,
    /// Grid corners tested.
    pub corners: usize,
    /// Length of the bracket left by the bisection of each vertex (m).
    pub bisection_tolerance: f64,
    /// Corners on the box's faces that the oracle says are inside: the box cut the hull
    /// there (the surface is closed along the box's faces instead). 0 when the box
    /// contains the hull.
    pub clipped_corners: usize,
}

/// Most grid corners of a hull surface: 20 million (a flag each, plus a slab of points at
/// a time).
pub const MAX_HULL_CORNERS: usize = 20_000_000;

/// Bisection steps per vertex (the bracket ends `h / 2²⁴` long).
const BISECTION_STEPS: u32 = 24;

/// The six tetrahedra of a cube around its diagonal from corner 0 to corner 7. A corner's
/// bits are its offsets: x = 1, y = 2, z = 4.
const TETRAHEDRA: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// The boundary of `hull` inside the box `[lo, hi]`, on a grid of spacing `spacing` (m)
/// (see the module docs). Corners on the box's faces count as outside, so the mesh is
/// always closed; [`HullSurface::clipped_corners`] says whether that cut the hull.
///
/// Errors: a spacing that is not finite and > 0, a box that is not finite, more than
/// [`MAX_HULL_CORNERS`] corners, or a hull with no inside corner on the grid.
pub fn hull_surface(
    hull: &dyn VisualHull,
    lo: &Point3,
    hi: &Point3,
    spacing: f64,
) -> Result<HullSurface, ReconError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(ReconError::Accuracy {
            message: format!("hull grid spacing {spacing} m must be finite and > 0"),
        });
    }
    if !lo.iter().chain(hi.iter()).all(|v| v.is_finite()) {
        return Err(ReconError::Accuracy {
            message: "the hull surface's box must be finite".into(),
        });
    }
    let (lo, hi) = tight_box(hull, lo, hi, spacing);
    // Counted in f64 first: a tiny spacing must not overflow the product.
    let cells: Vec<f64> = (0..3)
        .map(|k| ((hi[k] - lo[k]) / spacing).ceil().max(1.0) + 1.0)
        .collect();
    let total = cells[0] * cells[1] * cells[2];
    if total.is_nan() || total > MAX_HULL_CORNERS as f64 {
        return Err(ReconError::Accuracy {
            message: format!(
                "{total:.3e} grid corners of {spacing} m is more than {MAX_HULL_CORNERS} \
                 (MAX_HULL_CORNERS): use a coarser --hull-voxel"
            ),
        });
    }
    let dims = [cells[0] as usize, cells[1] as usize, cells[2] as usize];
    let corner = |i: usize, j: usize, k: usize| {
        Point3::new(
            lo.x + i as f64 * spacing,
            lo.y + j as f64 * spacing,
            lo.z + k as f64 * spacing,
        )
    };
    let idx = |i: usize, j: usize, k: usize| (k * dims[1] + j) * dims[0] + i;
    let slab = dims[0] * dims[1];
    let mut inside = vec![false; slab * dims[2]];
    inside
        .par_chunks_mut(slab)
        .enumerate()
        .for_each(|(k, flags)| {
            let points: Vec<Point3> = (0..dims[1])
                .flat_map(|j| (0..dims[0]).map(move |i| (i, j)))
                .map(|(i, j)| corner(i, j, k))
                .collect();
            hull.contains_batch(&points, flags);
        });
    // The box's faces are outside: the surface closes there.
    let mut clipped_corners = 0;
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let on_face = i == 0
                    || j == 0
                    || k == 0
                    || i + 1 == dims[0]
                    || j + 1 == dims[1]
                    || k + 1 == dims[2];
                let f = &mut inside[idx(i, j, k)];
                if on_face && *f {
                    *f = false;
                    clipped_corners += 1;
                }
            }
        }
    }
    if !inside.iter().any(|&b| b) {
        return Err(ReconError::Accuracy {
            message: format!(
                "no grid corner of {spacing} m inside the visual hull: the hull is empty or \
                 thinner than the grid"
            ),
        });
    }

    // Triangles, with one vertex per crossing edge (keyed by its two corners).
    let mut edge_vertex: HashMap<(usize, usize), u32> = HashMap::new();
    let mut edges: Vec<(usize, usize)> = Vec::new(); // (inside corner, outside corner)
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut vertex_of = |a: usize, b: usize, edges: &mut Vec<(usize, usize)>| -> u32 {
        let key = (a.min(b), a.max(b));
        *edge_vertex.entry(key).or_insert_with(|| {
            edges.push(if inside[a] { (a, b) } else { (b, a) });
            (edges.len() - 1) as u32
        })
    };
    let mut pending: Vec<([u32; 3], [usize; 2])> = Vec::new(); // triangle, (in, out) corner
    for k in 0..dims[2] - 1 {
        for j in 0..dims[1] - 1 {
            for i in 0..dims[0] - 1 {
                let c: [usize; 8] =
                    std::array::from_fn(|b| idx(i + (b & 1), j + ((b >> 1) & 1), k + (b >> 2)));
                let n_in = c.iter().filter(|&&g| inside[g]).count();
                if n_in == 0 || n_in == 8 {
                    continue;
                }
                for tet in TETRAHEDRA {
                    let v = tet.map(|b| c[b]);
                    let (ins, outs): (Vec<usize>, Vec<usize>) =
                        v.iter().copied().partition(|&g| inside[g]);
                    match (ins.len(), outs.len()) {
                        (1, 3) => {
                            let t = [0, 1, 2].map(|m| vertex_of(ins[0], outs[m], &mut edges));
                            pending.push((t, [ins[0], outs[0]]));
                        }
                        (3, 1) => {
                            let t = [0, 1, 2].map(|m| vertex_of(ins[m], outs[0], &mut edges));
                            pending.push((t, [ins[0], outs[0]]));
                        }
                        (2, 2) => {
                            // The quad a–c, a–d, b–d, b–c, as two triangles.
                            let ac = vertex_of(ins[0], outs[0], &mut edges);
                            let ad = vertex_of(ins[0], outs[1], &mut edges);
                            let bd = vertex_of(ins[1], outs[1], &mut edges);
                            let bc = vertex_of(ins[1], outs[0], &mut edges);
                            pending.push(([ac, ad, bd], [ins[0], outs[0]]));
                            pending.push(([ac, bd, bc], [ins[0], outs[0]]));
                        }
                        _ => {}
                    }
                }
            }
        }
    }

    // Bisect every vertex on the oracle along its edge, all edges in lock step.
    let point_of = |g: usize| {
        let i = g % dims[0];
        let j = (g / dims[0]) % dims[1];
        corner(i, j, g / slab)
    };
    let mut bracket: Vec<(Point3, Point3)> = edges
        .iter()
        .map(|&(a, b)| (point_of(a), point_of(b)))
        .collect();
    let mut mids = vec![Point3::origin(); bracket.len()];
    let mut mid_inside = vec![false; bracket.len()];
    let mut longest = 0.0_f64;
    for _ in 0..BISECTION_STEPS {
        for (m, (p_in, p_out)) in mids.iter_mut().zip(&bracket) {
            *m = nalgebra_mid(p_in, p_out);
        }
        mids.par_chunks(4096)
            .zip(mid_inside.par_chunks_mut(4096))
            .for_each(|(p, f)| hull.contains_batch(p, f));
        for ((b, m), &f) in bracket.iter_mut().zip(&mids).zip(&mid_inside) {
            if f {
                b.0 = *m;
            } else {
                b.1 = *m;
            }
        }
    }
    let vertices: Vec<Point3> = bracket
        .iter()
        .map(|(p_in, p_out)| {
            longest = longest.max((p_out - p_in).norm());
            nalgebra_mid(p_in, p_out)
        })
        .collect();

    // Orient each triangle outward: along its tetrahedron's inside → outside corner.
    for (mut t, [a, b]) in pending {
        let (p, q, r) = (
            vertices[t[0] as usize],
            vertices[t[1] as usize],
            vertices[t[2] as usize],
        );
        let normal = (q - p).cross(&(r - p));
        if normal.dot(&(point_of(b) - point_of(a))) < 0.0 {
            t.swap(1, 2);
        }
        triangles.push(t);
    }
    Ok(HullSurface {
        vertices,
        triangles,
        spacing,
        corners: inside.len(),
        bisection_tolerance: longest,
        clipped_corners,
    })
}

/// The part of `[lo, hi]` the hull can occupy: the box of the inside corners of a grid
/// [`COARSE`] times coarser, grown by two coarse cells and kept inside `[lo, hi]` (a feature
/// thinner than the coarse grid that reaches more than two coarse cells beyond the rest of
/// the hull is cut, and [`HullSurface::clipped_corners`] says so). `[lo, hi]` as given when
/// the coarse grid would be too large or finds nothing.
fn tight_box(hull: &dyn VisualHull, lo: &Point3, hi: &Point3, spacing: f64) -> (Point3, Point3) {
    let h = spacing * COARSE as f64;
    let n: Vec<f64> = (0..3)
        .map(|k| ((hi[k] - lo[k]) / h).ceil().max(1.0) + 1.0)
        .collect();
    let total = n[0] * n[1] * n[2];
    if total.is_nan() || total > MAX_HULL_CORNERS as f64 {
        return (*lo, *hi);
    }
    let n = [n[0] as usize, n[1] as usize, n[2] as usize];
    let points: Vec<Point3> = (0..n[2])
        .flat_map(|k| (0..n[1]).flat_map(move |j| (0..n[0]).map(move |i| (i, j, k))))
        .map(|(i, j, k)| {
            Point3::new(
                lo.x + i as f64 * h,
                lo.y + j as f64 * h,
                lo.z + k as f64 * h,
            )
        })
        .collect();
    let mut inside = vec![false; points.len()];
    points
        .par_chunks(4096)
        .zip(inside.par_chunks_mut(4096))
        .for_each(|(p, f)| hull.contains_batch(p, f));
    let mut found: Option<(Point3, Point3)> = None;
    for (p, _) in points.iter().zip(&inside).filter(|(_, f)| **f) {
        found = Some(found.map_or((*p, *p), |(a, b)| (a.inf(p), b.sup(p))));
    }
    match found {
        Some((a, b)) => {
            let grow = grasp_core::Vector3::repeat(2.0 * h);
            ((a - grow).sup(lo), (b + grow).inf(hi))
        }
        None => (*lo, *hi),
    }
}

/// How much coarser [`tight_box`]'s grid is than the surface's.
const COARSE: usize = 4;

fn nalgebra_mid(a: &Point3, b: &Point3) -> Point3 {
    Point3::from((a.coords + b.coords) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface_accuracy::point_to_mesh_distances;

    struct Ball(f64);
    impl VisualHull for Ball {
        fn contains(&self, p: &Point3) -> bool {
            p.coords.norm() <= self.0
        }
    }

    /// A cube of half-side `s` about the origin (sharp creases and corners).
    struct Cube(f64);
    impl VisualHull for Cube {
        fn contains(&self, p: &Point3) -> bool {
            p.iter().all(|v| v.abs() <= self.0)
        }
    }

    fn area_and_volume(s: &HullSurface) -> (f64, f64) {
        let mut area = 0.0;
        let mut volume = 0.0;
        for t in &s.triangles {
            let [a, b, c] = t.map(|i| s.vertices[i as usize].coords);
            area += 0.5 * (b - a).cross(&(c - a)).norm();
            volume += a.dot(&b.cross(&c)) / 6.0;
        }
        (area, volume)
    }

    #[test]
    fn a_ball_s_surface_lies_on_it_and_is_closed_and_outward() {
        let r = 0.05;
        let s = hull_surface(
            &Ball(r),
            &Point3::new(-0.06, -0.06, -0.06),
            &Point3::new(0.06, 0.06, 0.06),
            0.002,
        )
        .unwrap();
        assert_eq!(s.clipped_corners, 0);
        assert!(
            s.bisection_tolerance < 0.002 / 1e6,
            "{}",
            s.bisection_tolerance
        );
        for p in &s.vertices {
            assert!((p.coords.norm() - r).abs() < 1e-7, "{}", p.coords.norm());
        }
        // Closed: every edge is in exactly two triangles, once each way.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &s.triangles {
            for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *directed.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "edge {a}-{b} used {n} times one way");
            assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
        // Outward (positive volume) and close to the ball's area and volume: chord error
        // only (the vertices are exact).
        let (area, volume) = area_and_volume(&s);
        let exact_area = 4.0 * std::f64::consts::PI * r * r;
        let exact_volume = exact_area * r / 3.0;
        assert!(
            (area / exact_area - 1.0).abs() < 0.01,
            "{area} vs {exact_area}"
        );
        assert!(
            (volume / exact_volume - 1.0).abs() < 0.01,
            "{volume} vs {exact_volume}"
        );
        assert!(volume < exact_volume, "chords cut inside a convex hull");
    }

    #[test]
    fn a_cube_s_faces_are_found_to_the_bisection_and_its_creases_to_a_cell() {
        let s = hull_surface(
            &Cube(0.03),
            &Point3::new(-0.04, -0.04, -0.04),
            &Point3::new(0.04, 0.04, 0.04),
            0.0023,
        )
        .unwrap();
        // Every vertex lies on the cube's boundary (its largest coordinate is the half-side).
        for p in &s.vertices {
            let m = p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!((m - 0.03).abs() < 1e-7, "{m}");
        }
        // The cube's surface to the mesh: within a cell near creases, much less on average.
        let probes: Vec<Point3> = (0..400)
            .map(|n| {
                let u = -0.03 + 0.06 * ((n * 37) % 400) as f64 / 400.0;
                let v = -0.03 + 0.06 * ((n * 91) % 400) as f64 / 400.0;
                Point3::new(u, v, 0.03)
            })
            .collect();
        let (mean, max) = point_to_mesh_distances(&probes, &s.vertices, &s.triangles).unwrap();
        assert!(mean < 2e-4 && max < 0.0023, "mean {mean}, max {max}");
        let (_, volume) = area_and_volume(&s);
        assert!((volume / 0.06f64.powi(3) - 1.0).abs() < 0.03, "{volume}");
    }

    #[test]
    fn a_box_that_cuts_the_hull_says_so_and_bad_grids_are_refused() {
        let s = hull_surface(
            &Ball(0.05),
            &Point3::new(-0.06, -0.06, 0.0),
            &Point3::new(0.06, 0.06, 0.06),
            0.004,
        )
        .unwrap();
        assert!(s.clipped_corners > 0);
        let (lo, hi) = (Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0));
        for h in [0.0, -1.0, f64::NAN, 1e-5] {
            assert!(hull_surface(&Ball(0.5), &lo, &hi, h).is_err(), "{h}");
        }
        // A hull thinner than the grid has no inside corner.
        assert!(hull_surface(&Ball(1e-4), &lo, &hi, 0.3).is_err());
    }
}
