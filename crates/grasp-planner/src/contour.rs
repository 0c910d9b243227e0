//! The contour of a target point on the reticulum (thesis Fig. 3.9): the neighbour points a
//! floating fingertip may move to in one step.

use grasp_core::SurfaceGrid;

/// Fills `out` with the contour of point `index` of `grid`: its reticulum neighbours and
/// their neighbours (the 2-ring, which on the parallels × meridians grid is the 8 points
/// around the target plus the 4 at distance two along the grid lines), excluding `index`
/// itself, in ascending index order (deterministic), without duplicates.
///
/// Allocation-free once `out` has grown to the contour's size. An index out of bounds gives an
/// empty contour.
pub fn contour_of(grid: &SurfaceGrid, index: usize, out: &mut Vec<usize>) {
    out.clear();
    let Some(first) = grid.neighbours.get(index) else {
        return;
    };
    for &j in first {
        out.push(j);
        if let Some(second) = grid.neighbours.get(j) {
            out.extend(second.iter().copied().filter(|&k| k != index));
        }
    }
    out.sort_unstable();
    out.dedup();
}

/// Fills `out` with the `rings`-ring of point `index`: every point at most `rings` reticulum
/// links away, excluding `index`, ascending and without duplicates. `rings = 2` is
/// [`contour_of`]; `rings = 0` (or an index out of bounds) gives an empty set. A wider
/// neighbourhood lets a local search driven by an index escape the shallow optima of the
/// 2-ring (the planner's [`contour_rings`](crate::LocalPlannerParams::contour_rings)).
pub fn rings_of(grid: &SurfaceGrid, index: usize, rings: usize, out: &mut Vec<usize>) {
    out.clear();
    if index >= grid.neighbours.len() || rings == 0 {
        return;
    }
    let mut frontier = vec![index];
    let mut seen = vec![index];
    for _ in 0..rings {
        if frontier.is_empty() {
            break;
        }
        let mut next: Vec<usize> = frontier
            .iter()
            .flat_map(|&i| grid.neighbours[i].iter().copied())
            .filter(|j| seen.binary_search(j).is_err())
            .collect();
        next.sort_unstable();
        next.dedup();
        for &j in &next {
            if let Err(at) = seen.binary_search(&j) {
                seen.insert(at, j);
            }
        }
        out.extend(&next);
        frontier = next;
    }
    out.sort_unstable();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_rings_are_the_contour_and_rings_grow_outward() {
        let g = torus(9);
        for i in [0usize, 40, 80] {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            contour_of(&g, i, &mut a);
            rings_of(&g, i, 2, &mut b);
            assert_eq!(a, b);
            // On the 4-neighbour torus the r-ring holds 2r(r + 1) points (a diamond).
            for r in 1..=3 {
                rings_of(&g, i, r, &mut b);
                assert_eq!(b.len(), 2 * r * (r + 1), "r = {r}");
                assert!(!b.contains(&i));
            }
        }
        let mut c = vec![1];
        rings_of(&g, 10_000, 3, &mut c);
        assert!(c.is_empty());
    }
    use grasp_core::{Point3, Unit, Vector3};

    /// A 5×5 torus grid (indices wrap): every point has 4 cross neighbours.
    fn torus(n: usize) -> SurfaceGrid {
        let idx = |i: usize, j: usize| (i % n) * n + (j % n);
        let mut neighbours = Vec::new();
        let mut points = Vec::new();
        for i in 0..n {
            for j in 0..n {
                points.push(Point3::new(i as f64, j as f64, 0.0));
                neighbours.push(vec![
                    idx(i + 1, j),
                    idx(i + n - 1, j),
                    idx(i, j + 1),
                    idx(i, j + n - 1),
                ]);
            }
        }
        let normals = vec![Unit::new_normalize(Vector3::z()); points.len()];
        SurfaceGrid::new(points, normals, neighbours).unwrap()
    }

    #[test]
    fn two_ring_of_a_grid_point_has_twelve_members() {
        let g = torus(7);
        let mut c = Vec::new();
        contour_of(&g, 3 * 7 + 3, &mut c);
        assert_eq!(c.len(), 12);
        assert!(!c.contains(&(3 * 7 + 3)));
        // The 8-neighbourhood is inside it.
        for (di, dj) in [
            (-1i64, -1i64),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let k = ((3 + di) * 7 + (3 + dj)) as usize;
            assert!(c.contains(&k), "missing {k}");
        }
        contour_of(&g, 10_000, &mut c);
        assert!(c.is_empty());
    }
}
