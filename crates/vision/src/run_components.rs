//! Connected components of a binary image by runs (the silhouette's "largest component"
//! and "small holes" steps, thesis Sec. 3.2.2).
//!
//! A row's maximal horizontal stretches of set pixels are its **runs** `[x0, x1)`; runs in
//! adjacent rows are joined by a union–find when they touch — overlapping columns for
//! 4-connectivity, overlapping or diagonally adjacent columns for 8-connectivity. The work is
//! linear in the number of runs (a few per row for a silhouette) instead of in the pixels,
//! and the labelling equals a pixel flood fill (a test checks it against one).

/// One run: row `y`, columns `x0..x1` (exclusive end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Run {
    /// Row.
    pub y: u32,
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
}

impl Run {
    /// Pixels in the run.
    pub fn len(&self) -> usize {
        (self.x1 - self.x0) as usize
    }
}

/// Pixel adjacency.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Adjacency {
    /// Edge neighbours.
    Four,
    /// Edge and corner neighbours.
    Eight,
}

/// The runs of the set bytes (`!= 0`) of a row-major `w × h` mask.
pub(crate) fn runs_of_mask(mask: &[u8], w: usize, h: usize) -> (Vec<Run>, Vec<usize>) {
    let mut runs = Vec::new();
    let mut row_start = Vec::with_capacity(h + 1);
    for (y, row) in mask.chunks_exact(w).take(h).enumerate() {
        row_start.push(runs.len());
        let mut x = 0;
        while x < w {
            // Skip background quickly, then measure the run.
            match row[x..].iter().position(|&p| p != 0) {
                None => break,
                Some(off) => x += off,
            }
            let len = row[x..].iter().position(|&p| p == 0).unwrap_or(w - x);
            runs.push(Run {
                y: y as u32,
                x0: x as u32,
                x1: (x + len) as u32,
            });
            x += len;
        }
    }
    row_start.push(runs.len());
    (runs, row_start)
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = p;
    }
    i
}

/// Labels the components of `runs` (from [`runs_of_mask`]): the label of a
/// run is the index of the first run (raster order) of its component.
pub(crate) fn label_runs(runs: &[Run], row_start: &[usize], adjacency: Adjacency) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..runs.len() as u32).collect();
    // Columns a run reaches in the neighbouring row: [x0 - slack, x1 + slack).
    let slack = match adjacency {
        Adjacency::Four => 0i64,
        Adjacency::Eight => 1i64,
    };
    for y in 1..row_start.len().saturating_sub(1) {
        let (prev, cur) = (
            row_start[y - 1]..row_start[y],
            row_start[y]..row_start[y + 1],
        );
        let (mut i, mut j) = (prev.start, cur.start);
        while i < prev.end && j < cur.end {
            let (a, b) = (runs[i], runs[j]);
            let touch = i64::from(a.x0) < i64::from(b.x1) + slack
                && i64::from(b.x0) < i64::from(a.x1) + slack;
            if touch {
                let (ra, rb) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                if ra != rb {
                    // The smaller index is the root: labels are first runs.
                    let (lo, hi) = (ra.min(rb), ra.max(rb));
                    parent[hi as usize] = lo;
                }
            }
            // Advance the run that ends first.
            if a.x1 < b.x1 {
                i += 1;
            } else {
                j += 1;
            }
        }
    }
    (0..runs.len() as u32)
        .map(|i| find(&mut parent, i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reference labelling: a pixel flood fill (0 = unset, else 1 + component number).
    fn flood_fill(mask: &[u8], w: usize, h: usize, adjacency: Adjacency) -> Vec<u32> {
        let mut out = vec![0u32; w * h];
        let mut next = 0u32;
        for start in 0..w * h {
            if mask[start] == 0 || out[start] != 0 {
                continue;
            }
            next += 1;
            out[start] = next;
            let mut stack = vec![start];
            while let Some(i) = stack.pop() {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                for (dx, dy) in [
                    (-1, 0),
                    (1, 0),
                    (0, -1),
                    (0, 1),
                    (-1, -1),
                    (1, -1),
                    (-1, 1),
                    (1, 1),
                ]
                .into_iter()
                .take(if adjacency == Adjacency::Four { 4 } else { 8 })
                {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if mask[j] != 0 && out[j] == 0 {
                        out[j] = next;
                        stack.push(j);
                    }
                }
            }
        }
        out
    }

    /// Pixel labels from run labels (0 = unset, else 1 + the run label).
    fn pixel_labels(runs: &[Run], labels: &[u32], w: usize, h: usize) -> Vec<u32> {
        let mut out = vec![0u32; w * h];
        for (r, &l) in runs.iter().zip(labels) {
            for x in r.x0..r.x1 {
                out[r.y as usize * w + x as usize] = l + 1;
            }
        }
        out
    }

    /// Two labellings are the same partition.
    fn same_partition(a: &[u32], b: &[u32]) -> bool {
        let mut ab = std::collections::HashMap::new();
        let mut ba = std::collections::HashMap::new();
        a.iter().zip(b).all(|(&x, &y)| {
            (x == 0) == (y == 0) && *ab.entry(x).or_insert(y) == y && *ba.entry(y).or_insert(x) == x
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn matches_a_flood_fill(
            w in 1usize..20, h in 1usize..20, density in 0.0f64..1.0, seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mask: Vec<u8> =
                (0..w * h).map(|_| if rng.random_bool(density) { 255 } else { 0 }).collect();
            let (runs, starts) = runs_of_mask(&mask, w, h);
            // The runs cover exactly the set pixels.
            let covered: usize = runs.iter().map(Run::len).sum();
            prop_assert_eq!(covered, mask.iter().filter(|&&p| p != 0).count());
            prop_assert_eq!(starts.len(), h + 1);
            for adj in [Adjacency::Four, Adjacency::Eight] {
                let labels = label_runs(&runs, &starts, adj);
                // Labels are first runs of their components.
                for (i, &l) in labels.iter().enumerate() {
                    prop_assert!(l as usize <= i && labels[l as usize] == l);
                }
                let ours = pixel_labels(&runs, &labels, w, h);
                let theirs = flood_fill(&mask, w, h, adj);
                prop_assert!(same_partition(&ours, &theirs));
            }
        }
    }

    #[test]
    fn diagonal_touch_joins_only_with_eight_adjacency() {
        // ##..
        // ..##
        let mask = [255, 255, 0, 0, 0, 0, 255, 255];
        let (runs, starts) = runs_of_mask(&mask, 4, 2);
        assert_eq!(runs.len(), 2);
        assert_eq!(label_runs(&runs, &starts, Adjacency::Four), vec![0, 1]);
        assert_eq!(label_runs(&runs, &starts, Adjacency::Eight), vec![0, 0]);
    }
}
