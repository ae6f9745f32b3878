//! Samples bucketed by their translation, for the coverage family's sample counts. A region
//! opening asks how many samples lie within r of its centre, and samples arrive by the hundred
//! thousand on obstacle-based planners: a metric tree paid O(log^2 n) distances per insert,
//! a hash grid pays none. Since d(a, b)^2 >= w_t |t_a - t_b|^2 in the C-space metric, only the
//! cells within r / sqrt(w_t) of the centre's translation can hold such samples, and exact
//! distances decide among those.

use planscope_problems::cspace::CSpace;
use std::collections::HashMap;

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
        let mut lo = [0i64; 3];
        let mut hi = [0i64; 3];
        for i in 0..self.t {
            lo[i] = self.index(q[i] - self.cell);
            hi[i] = self.index(q[i] + self.cell);
        }
        let (mut n, mut ok) = (0, 0);
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let Some(ids) = self.cells.get(&[x, y, z]) else {
                        continue;
                    };
                    for &s in ids {
                        if cs.within(&configs[s as usize], q, radius) {
                            n += 1;
                            ok += valid[s as usize] as u64;
                        }
                    }
                }
            }
        }
        (n, ok)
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
}
