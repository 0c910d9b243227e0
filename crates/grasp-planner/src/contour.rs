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

#[cfg(test)]
mod tests {
    use super::*;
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
