//! The reticulum's topology (thesis Sec. 3.3): parallels × meridians plus two poles, the
//! spring graph, the latitude law, the triangulation, and the initial positions.

use grasp_core::{Ellipsoid, Point3};

use crate::error::ReconError;

/// The elastic reticulum's topology: `n_p = n_m = n` parallels and meridians plus two poles
/// (thesis Sec. 3.3: `n_p = n_m = √(n_s − 2)`).
///
/// **Indexing.** Point `(i, j)` of parallel `i ∈ 0..n` and meridian `j ∈ 0..n` is
/// `i·n + j`; the south pole (latitude −π/2, the `−` end of the ellipsoid's major axis) is
/// `n²`, the north pole `n² + 1`. Parallel 0 is the one nearest the south pole.
///
/// **Springs.** `(i, j)` is joined to its 4 cross neighbours, in the thesis' order
/// `(i−1, j), (i, j+1), (i+1, j), (i, j−1)`: meridians wrap around (`j ± 1 mod n`) and the
/// outward neighbour of parallel 0 (resp. `n − 1`) is the south (north) pole. Each pole is
/// joined to every point of its nearest parallel (`n` springs). The graph is symmetric.
///
/// **Latitude law.** Latitudes are uniformly spaced in `sin v`:
/// `sin v_i = −1 + 2(i + 1)/(n + 1)`. On a sphere the zone between two parallels then has
/// the same area for every band (Archimedes), and as every parallel carries the same `n`
/// points the areal point density is uniform; uniformly spaced latitudes would instead
/// crowd the points near the poles with a density growing like `1/cos v`. This is how the
/// "parallels spaced to thin the points near the poles" of Sec. 3.3 is realised here.
#[derive(Debug, Clone, PartialEq)]
pub struct Reticulum {
    n: usize,
    requested: usize,
    latitudes: Vec<f64>,
    offsets: Vec<usize>,
    indices: Vec<usize>,
}

impl Reticulum {
    /// Smallest admissible `n_s` (gives `n = 3`, 11 points).
    pub const MIN_POINTS: usize = 10;
    /// Largest admissible `n_s`: 250 000 (the thesis uses 1 500; at this size the
    /// reconstruction holds a few hundred MB and runs for minutes).
    pub const MAX_POINTS: usize = 250_000;

    /// The topology for a requested `n_s`: `n = round(√(n_s − 2))`, so the real count
    /// [`len`](Self::len) is `n² + 2` (1523 for `n_s = 1500`; exact for `n_s = n² + 2`).
    pub fn new(requested: usize) -> Result<Self, ReconError> {
        if !(Self::MIN_POINTS..=Self::MAX_POINTS).contains(&requested) {
            return Err(ReconError::PointCount {
                requested,
                min: Self::MIN_POINTS,
                max: Self::MAX_POINTS,
            });
        }
        let n = ((requested - 2) as f64).sqrt().round() as usize;
        let latitudes = (0..n)
            .map(|i| (-1.0 + 2.0 * (i + 1) as f64 / (n + 1) as f64).asin())
            .collect();
        let total = n * n + 2;
        let (south, north) = (n * n, n * n + 1);
        let mut offsets = Vec::with_capacity(total + 1);
        let mut indices = Vec::with_capacity(6 * n * n);
        offsets.push(0);
        for i in 0..n {
            for j in 0..n {
                let below = if i == 0 { south } else { (i - 1) * n + j };
                let above = if i + 1 == n { north } else { (i + 1) * n + j };
                indices.extend_from_slice(&[
                    below,
                    i * n + (j + 1) % n,
                    above,
                    i * n + (j + n - 1) % n,
                ]);
                offsets.push(indices.len());
            }
        }
        indices.extend(0..n);
        offsets.push(indices.len());
        indices.extend((n - 1) * n..n * n);
        offsets.push(indices.len());
        Ok(Self {
            n,
            requested,
            latitudes,
            offsets,
            indices,
        })
    }

    /// The real number of points, `n² + 2`.
    pub fn len(&self) -> usize {
        self.n * self.n + 2
    }

    /// Always `false` (a reticulum has at least 11 points).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The `n_s` that was asked for.
    pub fn requested_points(&self) -> usize {
        self.requested
    }

    /// Number of parallels `n_p` (= number of meridians `n_m`).
    pub fn n_parallels(&self) -> usize {
        self.n
    }

    /// Number of meridians `n_m` (= `n_p`).
    pub fn n_meridians(&self) -> usize {
        self.n
    }

    /// Index of point `(parallel, meridian)`; the meridian wraps around.
    pub fn index(&self, parallel: usize, meridian: usize) -> usize {
        parallel * self.n + meridian % self.n
    }

    /// Index of the south pole (latitude −π/2).
    pub fn south_pole(&self) -> usize {
        self.n * self.n
    }

    /// Index of the north pole (latitude +π/2).
    pub fn north_pole(&self) -> usize {
        self.n * self.n + 1
    }

    /// The parallels' latitudes `v_i` (rad, ascending), see the latitude law above.
    pub fn latitudes(&self) -> &[f64] {
        &self.latitudes
    }

    /// The spring neighbours of `point`.
    pub fn neighbours(&self, point: usize) -> &[usize] {
        &self.indices[self.offsets[point]..self.offsets[point + 1]]
    }

    /// Neighbour lists as owned vectors (for [`grasp_core::SurfaceGrid`]).
    pub fn neighbour_lists(&self) -> Vec<Vec<usize>> {
        (0..self.len())
            .map(|p| self.neighbours(p).to_vec())
            .collect()
    }

    /// Number of springs (edges): `n²` along the parallels, `n(n − 1)` along the meridians
    /// and `n` per pole, `2n² + n` in all.
    pub fn n_springs(&self) -> usize {
        self.indices.len() / 2
    }

    /// `max over springs (u, v) of deg(u) + deg(v)` = `max(n + 4, 8)`: an upper bound on the
    /// largest eigenvalue of the graph Laplacian, used for the stability bound.
    pub fn laplacian_bound(&self) -> f64 {
        (self.n + 4).max(8) as f64
    }

    /// Calls `f` with every triangle `[a, b, c]` of the closed triangulation: each grid quad
    /// `(i, j), (i, j+1), (i+1, j+1), (i+1, j)` split along its `(i, j)–(i+1, j+1)`
    /// diagonal, and a fan at each pole. Counter-clockwise seen from outside for the
    /// initial ellipsoid (`(b − a) × (c − a)` points outward): `2n²` triangles in all.
    pub fn for_each_triangle(&self, mut f: impl FnMut([usize; 3])) {
        let n = self.n;
        for i in 0..n - 1 {
            for j in 0..n {
                let a = i * n + j;
                let b = i * n + (j + 1) % n;
                let c = (i + 1) * n + (j + 1) % n;
                let d = (i + 1) * n + j;
                f([a, b, c]);
                f([a, c, d]);
            }
        }
        for j in 0..n {
            f([self.south_pole(), (j + 1) % n, j]);
            f([
                (n - 1) * n + j,
                (n - 1) * n + (j + 1) % n,
                self.north_pole(),
            ]);
        }
    }

    /// The triangles of [`for_each_triangle`](Self::for_each_triangle), collected.
    pub fn triangles(&self) -> Vec<[usize; 3]> {
        let mut out = Vec::with_capacity(2 * self.n * self.n);
        self.for_each_triangle(|t| out.push(t));
        out
    }

    /// The initial positions on `ellipsoid` (frame of the ellipsoid, normally world, m):
    /// `(i, j)` at [`Ellipsoid::point_at`]`(2πj/n, v_i)`, the poles at `v = ∓π/2`.
    pub fn initial_positions(&self, ellipsoid: &Ellipsoid) -> Vec<Point3> {
        let n = self.n;
        let mut out = Vec::with_capacity(self.len());
        for &v in &self.latitudes {
            for j in 0..n {
                let u = std::f64::consts::TAU * j as f64 / n as f64;
                out.push(ellipsoid.point_at(u, v));
            }
        }
        out.push(ellipsoid.point_at(0.0, -std::f64::consts::FRAC_PI_2));
        out.push(ellipsoid.point_at(0.0, std::f64::consts::FRAC_PI_2));
        out
    }

    /// Mean spring length (m) for `positions`.
    pub fn mean_spring_length(&self, positions: &[Point3]) -> f64 {
        let mut sum = 0.0;
        for p in 0..self.len() {
            for &q in self.neighbours(p) {
                sum += (positions[q] - positions[p]).norm();
            }
        }
        sum / self.indices.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_symmetry() {
        let r = Reticulum::new(1500).unwrap();
        assert_eq!((r.n_parallels(), r.len()), (39, 1523));
        assert_eq!(r.n_springs(), 2 * 39 * 39 + 39);
        for p in 0..r.len() {
            for &q in r.neighbours(p) {
                assert!(r.neighbours(q).contains(&p), "{p} -> {q} not symmetric");
            }
        }
        assert_eq!(r.triangles().len(), 2 * 39 * 39);
        assert!(Reticulum::new(9).is_err());
        assert_eq!(Reticulum::new(10).unwrap().len(), 11);
    }
}
