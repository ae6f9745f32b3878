//! Points bucketed by their translation, for the coverage family's range queries at its one
//! radius: samples counted when a region opens, regions located for every sample and node,
//! nodes gathered into a new region. Samples arrive by the hundred thousand on obstacle-based
//! planners, and every one asks which regions hold it: a metric tree paid O(log^2 n) distances
//! per insert and a descent per query, a grid pays an index per insert and a few cells per
//! query (an array over the translation bounds; a hash map only where those bounds would need
//! more than [`DENSE_CELLS`] cells). Since d(a, b)^2 >= w_t |t_a - t_b|^2 in the C-space
//! metric, only the cells within r / sqrt(w_t) of the query's translation can hold such
//! points, and exact distances decide among those.

use crate::FastMap;
use planscope_problems::cspace::CSpace;
use planscope_problems::nn::NnIndex;

/// Range queries at the coverage radius: the translation grid where the metric bounds
/// translation, else the metric tree. Both answer with the same ids, ascending.
pub enum RangeIndex {
    /// Buckets by translation cell.
    Grid(Grid),
    /// The recorder's VP-tree index.
    Tree(NnIndex),
}

impl RangeIndex {
    /// An index for queries of `radius` in `cs`.
    pub fn new(cs: &CSpace, radius: f64) -> RangeIndex {
        match Grid::new(cs, radius) {
            Some(g) => RangeIndex::Grid(g),
            None => RangeIndex::Tree(NnIndex::new()),
        }
    }

    /// Adds point `id` (`configs[id]`).
    pub fn insert(&mut self, cs: &CSpace, configs: &[Vec<f64>], id: usize) {
        match self {
            RangeIndex::Grid(g) => g.insert(&configs[id], id as u32),
            RangeIndex::Tree(t) => t.insert(cs, configs, id),
        }
    }

    /// Points within `radius` (inclusive; the index's own radius) of `q`, ascending.
    pub fn within(&self, cs: &CSpace, configs: &[Vec<f64>], q: &[f64], radius: f64) -> Vec<usize> {
        match self {
            RangeIndex::Grid(g) => {
                let mut out = Vec::new();
                g.each_within(cs, configs, q, radius, |s| out.push(s as usize));
                out.sort_unstable();
                out
            }
            RangeIndex::Tree(t) => t.within(cs, configs, q, radius),
        }
    }

    /// Points within `radius` of `q`, and how many of them are `valid`.
    pub fn count_within(
        &self,
        cs: &CSpace,
        configs: &[Vec<f64>],
        valid: &[bool],
        q: &[f64],
        radius: f64,
    ) -> (u64, u64) {
        match self {
            RangeIndex::Grid(g) => g.count_within(cs, configs, valid, q, radius),
            RangeIndex::Tree(t) => {
                let inside = t.within(cs, configs, q, radius);
                let ok = inside.iter().filter(|&&s| valid[s]).count();
                (inside.len() as u64, ok as u64)
            }
        }
    }
}

/// Most cells a grid lays out as an array (4 bytes each); a finer grid over wider bounds hashes
/// its cells instead.
const DENSE_CELLS: i64 = 1 << 20;

/// Sample ids by translation cell.
pub struct Grid {
    cell: f64,
    t: usize,
    cells: Cells,
}

/// The cells: an array over the translation bounds (a list per cell, linked through the
/// points: a lookup is an index, where a hashed cell is a hash and a probe, 27 a query), or a
/// hash map where the bounds would need too many.
enum Cells {
    Dense {
        /// Lowest translation bound on each axis.
        origin: [f64; 3],
        /// Cells along each axis (1 past the translation's own).
        dims: [i64; 3],
        /// Per cell: its last point's entry (`u32::MAX`: none).
        head: Vec<u32>,
        /// Per entry: the point's id and the cell's previous entry.
        entries: Vec<(u32, u32)>,
    },
    Sparse(FastMap<[i64; 3], Vec<u32>>),
}

impl Grid {
    /// A grid for range queries of radius `radius` in `cs`; none when the metric does not bound
    /// translation (no translation coordinates, or a zero translation weight).
    pub fn new(cs: &CSpace, radius: f64) -> Option<Grid> {
        let t = cs.translation.len();
        let w = cs.metric.translation_weight;
        if t == 0 || t > 3 || w <= 0.0 || !(radius.is_finite() && radius > 0.0) {
            return None;
        }
        let cell = radius / w.sqrt();
        let mut origin = [0.0; 3];
        let mut dims = [1i64; 3];
        let mut total = 1i64;
        for (i, [lo, hi]) in cs.translation.iter().enumerate() {
            let n = ((hi - lo) / cell).floor() + 1.0;
            // Also false for NaN: such bounds hash their cells.
            if !(n >= 1.0 && n <= DENSE_CELLS as f64) {
                total = i64::MAX;
                break;
            }
            origin[i] = *lo;
            dims[i] = n as i64;
            total = total.saturating_mul(dims[i]);
        }
        let cells = if total <= DENSE_CELLS {
            Cells::Dense {
                origin,
                dims,
                head: vec![u32::MAX; total as usize],
                entries: Vec::new(),
            }
        } else {
            Cells::Sparse(FastMap::default())
        };
        Some(Grid { cell, t, cells })
    }

    /// The cell index of `x` on axis `i`: relative to the bounds and clamped into them when
    /// dense (points outside the bounds share the edge cells; clamping keeps every cell a
    /// query's range covers covered).
    fn index(&self, i: usize, x: f64) -> i64 {
        match &self.cells {
            Cells::Dense { origin, dims, .. } => {
                (((x - origin[i]) / self.cell).floor() as i64).clamp(0, dims[i] - 1)
            }
            Cells::Sparse(_) => (x / self.cell).floor() as i64,
        }
    }

    fn key(&self, q: &[f64]) -> [i64; 3] {
        let mut k = [0; 3];
        for (i, slot) in k.iter_mut().enumerate().take(self.t) {
            *slot = self.index(i, q[i]);
        }
        k
    }

    /// Adds sample `id` at `q`.
    pub fn insert(&mut self, q: &[f64], id: u32) {
        let k = self.key(q);
        match &mut self.cells {
            Cells::Dense {
                dims,
                head,
                entries,
                ..
            } => {
                let c = dense_slot(dims, k);
                entries.push((id, head[c]));
                head[c] = entries.len() as u32 - 1;
            }
            Cells::Sparse(map) => map.entry(k).or_default().push(id),
        }
    }

    /// Samples within `radius` (inclusive; the grid's own radius) of `q`, and how many of them
    /// are valid.
    pub fn count_within(
        &self,
        cs: &CSpace,
        configs: &[Vec<f64>],
        valid: &[bool],
        q: &[f64],
        radius: f64,
    ) -> (u64, u64) {
        let (mut n, mut ok) = (0, 0);
        self.each_within(cs, configs, q, radius, |s| {
            n += 1;
            ok += valid[s as usize] as u64;
        });
        (n, ok)
    }

    /// Calls `f` with each point within `radius` of `q` (cell by cell, not in id order).
    fn each_within(
        &self,
        cs: &CSpace,
        configs: &[Vec<f64>],
        q: &[f64],
        radius: f64,
        mut f: impl FnMut(u32),
    ) {
        let mut lo = [0i64; 3];
        let mut hi = [0i64; 3];
        for i in 0..self.t {
            lo[i] = self.index(i, q[i] - self.cell);
            hi[i] = self.index(i, q[i] + self.cell);
        }
        let mut visit = |s: u32| {
            if cs.within(&configs[s as usize], q, radius) {
                f(s);
            }
        };
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    self.each_in_cell([x, y, z], &mut visit);
                }
            }
        }
    }

    /// Calls `f` with each point of cell `k` (in range: from [`Grid::index`]).
    fn each_in_cell(&self, k: [i64; 3], f: &mut impl FnMut(u32)) {
        match &self.cells {
            Cells::Dense {
                dims,
                head,
                entries,
                ..
            } => {
                let mut e = head[dense_slot(dims, k)];
                while let Some(&(s, prev)) = entries.get(e as usize) {
                    f(s);
                    e = prev;
                }
            }
            Cells::Sparse(map) => map.get(&k).into_iter().flatten().for_each(|&s| f(s)),
        }
    }
}

/// The array slot of cell `k` of a dense grid of `dims` cells (row-major).
fn dense_slot(dims: &[i64; 3], k: [i64; 3]) -> usize {
    ((k[0] * dims[1] + k[1]) * dims[2] + k[2]) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use planscope_problems::Problem;
    use rand::SeedableRng;

    #[test]
    fn counts_equal_brute_force() {
        for name in ["rigid-walls", "planar-box", "rigid-windows"] {
            let p = Problem::open(name).unwrap();
            let cs = &p.cspace;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let configs: Vec<Vec<f64>> = (0..3000).map(|_| cs.sample(&mut rng)).collect();
            let valid: Vec<bool> = (0..configs.len()).map(|i| i % 3 != 0).collect();
            for r in [0.3, 1.0, 2.5] {
                let mut g = Grid::new(cs, r).unwrap();
                for (i, q) in configs.iter().enumerate() {
                    g.insert(q, i as u32);
                }
                for q in configs.iter().take(60) {
                    let want = configs
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| cs.distance(c, q) <= r)
                        .fold((0, 0), |(n, k), (i, _)| (n + 1, k + valid[i] as u64));
                    assert_eq!(
                        g.count_within(cs, &configs, &valid, q, r),
                        want,
                        "{name} r={r}"
                    );
                    assert!(want.0 >= 1);
                }
            }
        }
    }

    /// Dense cells (points outside the bounds included, in the clamped edge cells) and hashed
    /// ones (bounds too wide for an array) find what a scan finds.
    #[test]
    fn dense_clamped_and_hashed_cells_equal_a_scan() {
        let p = Problem::open("rigid-maze").unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let configs: Vec<Vec<f64>> = (0..3000).map(|_| p.cspace.sample(&mut rng)).collect();
        let r = 0.05 * p.cspace.translation_diagonal();
        let mut narrow = p.cspace.clone();
        for b in &mut narrow.translation {
            let mid = 0.5 * (b[0] + b[1]);
            *b = [mid - 0.2 * (b[1] - b[0]), mid + 0.2 * (b[1] - b[0])];
        }
        let mut wide = p.cspace.clone();
        for b in &mut wide.translation {
            *b = [-1e12, 1e12];
        }
        for (cs, dense) in [(&p.cspace, true), (&narrow, true), (&wide, false)] {
            let mut g = Grid::new(cs, r).unwrap();
            assert_eq!(matches!(g.cells, Cells::Dense { .. }), dense);
            for (i, q) in configs.iter().enumerate() {
                g.insert(q, i as u32);
            }
            let mut outside = 0;
            for q in configs.iter().step_by(20) {
                let mut got = Vec::new();
                g.each_within(cs, &configs, q, r, |s| got.push(s as usize));
                got.sort_unstable();
                let want: Vec<usize> = (0..configs.len())
                    .filter(|&i| cs.within(&configs[i], q, r))
                    .collect();
                assert_eq!(got, want);
                outside += cs
                    .translation
                    .iter()
                    .zip(q)
                    .any(|(b, x)| *x < b[0] || *x > b[1]) as usize;
            }
            // The narrowed bounds leave most queries outside them.
            assert!(outside > 50 || cs.translation == p.cspace.translation || !dense);
        }
    }

    #[test]
    fn grid_ranges_equal_the_metric_trees() {
        for name in ["rigid-maze", "planar-box", "serial-hook-5"] {
            let p = Problem::open(name).unwrap();
            let cs = &p.cspace;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
            let configs: Vec<Vec<f64>> = (0..2000).map(|_| cs.sample(&mut rng)).collect();
            let diag = cs.translation_diagonal();
            for r in [0.02 * diag, 0.06 * diag, 0.2 * diag] {
                let mut grid = RangeIndex::new(cs, r);
                assert!(matches!(grid, RangeIndex::Grid(_)), "{name}");
                let mut tree = RangeIndex::Tree(NnIndex::new());
                for i in 0..configs.len() {
                    grid.insert(cs, &configs, i);
                    tree.insert(cs, &configs, i);
                }
                let mut hits = 0;
                for q in configs.iter().step_by(25) {
                    let want = tree.within(cs, &configs, q, r);
                    assert_eq!(grid.within(cs, &configs, q, r), want, "{name} r={r}");
                    hits += want.len();
                }
                // Each query finds itself; the widest radius must find others too.
                assert!(hits > 80 || r < 0.1 * diag, "{name} r={r}: {hits}");
            }
        }
    }
}
