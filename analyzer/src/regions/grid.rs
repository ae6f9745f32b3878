//! Points bucketed by their translation, for the coverage family's range queries at its one
//! radius: samples counted when a region opens, regions located for every sample and node,
//! nodes gathered into a new region. Samples arrive by the hundred thousand on obstacle-based
//! planners, and every one asks which regions hold it: a metric tree paid O(log^2 n) distances
//! per insert and a descent per query, a hash grid pays a hash per insert and a few cells per
//! query. Since d(a, b)^2 >= w_t |t_a - t_b|^2 in the C-space metric, only the cells within
//! r / sqrt(w_t) of the query's translation can hold such points, and exact distances decide
//! among those.

use planscope_problems::cspace::CSpace;
use planscope_problems::nn::NnIndex;
use std::collections::HashMap;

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

/// Sample ids by translation cell.
pub struct Grid {
    cell: f64,
    t: usize,
    cells: HashMap<[i64; 3], Vec<u32>>,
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
        Some(Grid {
            cell: radius / w.sqrt(),
            t,
            cells: HashMap::new(),
        })
    }

    fn index(&self, x: f64) -> i64 {
        (x / self.cell).floor() as i64
    }

    fn key(&self, q: &[f64]) -> [i64; 3] {
        let mut k = [0; 3];
        for (i, slot) in k.iter_mut().enumerate().take(self.t) {
            *slot = self.index(q[i]);
        }
        k
    }

    /// Adds sample `id` at `q`.
    pub fn insert(&mut self, q: &[f64], id: u32) {
        let k = self.key(q);
        self.cells.entry(k).or_default().push(id);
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
            lo[i] = self.index(q[i] - self.cell);
            hi[i] = self.index(q[i] + self.cell);
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let Some(ids) = self.cells.get(&[x, y, z]) else {
                        continue;
                    };
                    for &s in ids {
                        if cs.within(&configs[s as usize], q, radius) {
                            f(s);
                        }
                    }
                }
            }
        }
    }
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
