//! A component's source distances, eight sources to a row: row `v` of a block holds d(s, v) for
//! the block's sources side by side (one 64-byte cache line), so a new edge's check compares two
//! rows, and a node that came closer for some of a block's sources relaxes its neighbours for
//! all of those at once ([`Store::edges_added`]). The distances are [`GrowingPaths`]' for each
//! source exactly; only the order in which the changes are reported differs.
//!
//! [`GrowingPaths`]: planscope_problems::growing_paths::GrowingPaths

use super::key;
use planscope_problems::growing_paths::Neighbours;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Sources a row holds: eight distances are one 64-byte cache line.
const LANES: usize = 8;

/// One node's distances from a block's sources (unused lanes infinite).
pub(super) type Row = [f64; LANES];

/// Distances from each of a component's sources, kept exact as edges are added.
#[derive(Debug, Default)]
pub(super) struct Store {
    /// Block `b` holds sources `LANES * b ..`; every block has the same number of rows.
    blocks: Vec<Vec<Row>>,
    origins: Vec<u32>,
    rows: usize,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
    /// Per node, the lanes of the block being updated whose distance went down and whose
    /// neighbours are not yet relaxed for it (all zero between updates).
    pending: Vec<u8>,
}

/// One block's update in progress.
struct Relax<'a, F> {
    block: &'a mut [Row],
    pending: &'a mut [u8],
    heap: &'a mut BinaryHeap<Reverse<(u64, u32)>>,
    /// The block's first source.
    base: usize,
    changed: &'a mut F,
}

impl<F: FnMut(usize, usize, f64, f64)> Relax<'_, F> {
    /// Lowers `v`'s distances in `lanes` to `from + w` and queues `v` to relax its neighbours.
    fn lower(&mut self, v: usize, from: &Row, w: f64, lanes: u8) {
        let mut least = f64::INFINITY;
        for l in (0..LANES).filter(|l| lanes >> l & 1 != 0) {
            let nd = from[l] + w;
            (self.changed)(self.base + l, v, self.block[v][l], nd);
            self.block[v][l] = nd;
            least = least.min(nd);
        }
        self.pending[v] |= lanes;
        self.heap.push(Reverse((key(least), v as u32)));
    }
}

/// The lanes where `from + w` is shorter than `to`.
#[inline]
fn improves(from: &Row, to: &Row, w: f64) -> u8 {
    // Most checks improve nothing: a reduction the compiler can keep in vector registers
    // answers those, and only the rest are taken lane by lane.
    let any = (0..LANES).fold(false, |any, l| any | (from[l] + w < to[l]));
    if !any {
        return 0;
    }
    (0..LANES).fold(0, |lanes, l| lanes | u8::from(from[l] + w < to[l]) << l)
}

impl Store {
    /// Sources held.
    pub(super) fn len(&self) -> usize {
        self.origins.len()
    }

    /// The node source `s` measures from.
    pub(super) fn origin(&self, s: usize) -> u32 {
        self.origins[s]
    }

    /// d(source `s`, `v`); infinite when `v` is not reached.
    #[inline]
    pub(super) fn dist(&self, s: usize, v: usize) -> f64 {
        self.blocks[s / LANES]
            .get(v)
            .map_or(f64::INFINITY, |r| r[s % LANES])
    }

    /// Node `v`'s distances from every source, a row per block (infinite where not reached),
    /// into `out`.
    pub(super) fn rows_of(&self, v: usize, out: &mut Vec<Row>) {
        out.clear();
        out.extend(
            self.blocks
                .iter()
                .map(|b| b.get(v).copied().unwrap_or([f64::INFINITY; LANES])),
        );
    }

    /// min over the sources c of `dv`(c) + d(c, `x`), with `dv` a node's rows
    /// ([`Store::rows_of`]): a bound on the distance between that node and `x` through the
    /// sources. Taken a block at a time, eight sums side by side (kept per lane, compared
    /// without a branch, so the compiler keeps them in vector registers), and ended after the
    /// first block with a sum at `enough` or below (a caller that needs no less): then the
    /// result is at most `enough`, and otherwise it is the exact minimum. Distances are never
    /// NaN, so a comparison picks what `f64::min` would.
    #[inline]
    pub(super) fn through(&self, dv: &[Row], x: usize, enough: f64) -> f64 {
        let mut least = [f64::INFINITY; LANES];
        for (d, block) in dv.iter().zip(&self.blocks) {
            let Some(row) = block.get(x) else {
                // Every block has the same rows: `x` is reached by none.
                break;
            };
            let mut reached = false;
            for l in 0..LANES {
                let sum = d[l] + row[l];
                least[l] = if sum < least[l] { sum } else { least[l] };
                reached |= sum <= enough;
            }
            if reached {
                break;
            }
        }
        least
            .iter()
            .fold(f64::INFINITY, |a, &b| if b < a { b } else { a })
    }

    /// Source `s`'s distances by node id (infinite where not reached).
    pub(super) fn distances(&self, s: usize) -> impl ExactSizeIterator<Item = f64> + '_ {
        let lane = s % LANES;
        self.blocks[s / LANES].iter().map(move |r| r[lane])
    }

    /// Bytes of distances held, as one list a source would hold them (the memory budgets'
    /// measure; a last block's unused lanes are at most seven more lists).
    pub(super) fn bytes(&self) -> usize {
        self.len() * self.bytes_per_source()
    }

    /// Bytes of one source's distances.
    pub(super) fn bytes_per_source(&self) -> usize {
        self.rows * std::mem::size_of::<f64>()
    }

    fn fit(&mut self, n: usize) {
        if self.rows < n {
            for b in &mut self.blocks {
                b.resize(n, [f64::INFINITY; LANES]);
            }
            self.rows = n;
        }
    }

    /// A new source at `node` holding `dist`, its distances over the graph as it is now (one
    /// search over a list of its own, 8 bytes a node where a lane is one in every 64, then
    /// copied into the lane); its index.
    pub(super) fn push_distances(
        &mut self,
        node: u32,
        dist: impl ExactSizeIterator<Item = f64>,
    ) -> usize {
        let s = self.lane();
        self.fit(dist.len().max(node as usize + 1));
        self.origins.push(node);
        let (block, lane) = (&mut self.blocks[s / LANES], s % LANES);
        for (r, d) in block.iter_mut().zip(dist) {
            r[lane] = d;
        }
        s
    }

    /// The next free lane, opening a block when the last is full.
    fn lane(&mut self) -> usize {
        let s = self.len();
        if s.is_multiple_of(LANES) {
            self.blocks.push(vec![[f64::INFINITY; LANES]; self.rows]);
        }
        s
    }

    /// Brings every source up to date with `edges` (which `g` already holds);
    /// `changed(s, v, old, new)` for every distance that went down (`old` infinite for a node
    /// reached for the first time).
    ///
    /// A block's eight sources are relaxed together: an edge's check compares two rows, and a
    /// node whose distance went down for some of them relaxes its neighbours for those at once,
    /// in the order of its smallest improved distance. That order is Dijkstra's for each source
    /// only approximately, so a node may be improved twice where Dijkstra improves it once; the
    /// distances are still the least fixed point every relaxation order reaches (each is the
    /// smallest left-to-right sum over the paths from the source), so they are
    /// `GrowingPaths`' exactly. The changes come in another order than one source at a time
    /// would give; what the caller keeps from them (the largest distance, the set of nodes
    /// reached) does not depend on it.
    pub(super) fn edges_added<G: Neighbours + ?Sized>(
        &mut self,
        g: &G,
        edges: &[(usize, usize, f64)],
        changed: &mut impl FnMut(usize, usize, f64, f64),
    ) {
        self.fit(g.node_count());
        if self.pending.len() < self.rows {
            self.pending.resize(self.rows, 0);
        }
        for (b, block) in self.blocks.iter_mut().enumerate() {
            self.heap.clear();
            let mut r = Relax {
                block,
                pending: &mut self.pending,
                heap: &mut self.heap,
                base: b * LANES,
                changed: &mut *changed,
            };
            for &(a, c, w) in edges {
                for (x, y) in [(a, c), (c, a)] {
                    let from = r.block[x];
                    let lanes = improves(&from, &r.block[y], w);
                    if lanes != 0 {
                        r.lower(y, &from, w, lanes);
                    }
                }
            }
            while let Some(Reverse((_, u))) = r.heap.pop() {
                let u = u as usize;
                let mask = std::mem::take(&mut r.pending[u]);
                if mask == 0 {
                    continue;
                }
                let from = r.block[u];
                g.for_each_neighbour(u, |v, w| {
                    let lanes = improves(&from, &r.block[v], w) & mask;
                    if lanes != 0 {
                        r.lower(v, &from, w, lanes);
                    }
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use planscope_problems::growing_paths::GrowingPaths;
    use rand::{RngExt, SeedableRng};

    /// Random graphs grown in batches of edges (some between old nodes, some to new ones),
    /// with more sources than one block holds: after every batch each source's distances
    /// equal a Dijkstra from scratch, and the changes reported walk each distance down from
    /// what it was to what it is.
    #[test]
    fn every_lane_equals_a_search_from_scratch_after_every_batch() {
        for seed in 0..20u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut adj: Vec<Vec<(usize, f64)>> = vec![Vec::new(); 4];
            let mut store = Store::default();
            let sources = rng.random_range(9..20);
            for _ in 0..40 {
                let mut batch = Vec::new();
                for _ in 0..rng.random_range(1..12) {
                    if rng.random_bool(0.4) {
                        adj.push(Vec::new());
                    }
                    let n = adj.len();
                    let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                    // Integer weights make ties, and ties make the relaxation order matter.
                    let w = f64::from(rng.random_range(0..5u8))
                        + 0.5 * f64::from(u8::from(rng.random_bool(0.2)));
                    adj[a].push((b, w));
                    if a != b {
                        adj[b].push((a, w));
                    }
                    batch.push((a, b, w));
                }
                while store.len() < sources && rng.random_bool(0.5) {
                    let node = rng.random_range(0..adj.len()) as u32;
                    let dist = GrowingPaths::new(adj.as_slice(), node as usize, false);
                    store.push_distances(node, dist.into_distances().into_iter());
                }
                let before: Vec<Vec<f64>> = (0..store.len())
                    .map(|s| (0..adj.len()).map(|v| store.dist(s, v)).collect())
                    .collect();
                let mut seen = before.clone();
                store.edges_added(adj.as_slice(), &batch, &mut |s, v, old, new| {
                    assert_eq!(
                        old.to_bits(),
                        seen[s][v].to_bits(),
                        "seed {seed}: source {s} node {v}"
                    );
                    assert!(new < old, "seed {seed}: a change that does not go down");
                    seen[s][v] = new;
                });
                for (s, seen) in seen.iter().enumerate() {
                    let fresh = GrowingPaths::new(adj.as_slice(), store.origin(s) as usize, false);
                    for (v, reported) in seen.iter().enumerate() {
                        assert_eq!(
                            store.dist(s, v).to_bits(),
                            fresh.dist(v).to_bits(),
                            "seed {seed}: source {s} (node {}) to {v}",
                            store.origin(s)
                        );
                        assert_eq!(reported.to_bits(), fresh.dist(v).to_bits());
                    }
                }
            }
        }
    }

    /// The bound through the sources, a block at a time, against the plain minimum over every
    /// source: equal to it whenever it ends above `enough`, at most `enough` otherwise, for
    /// stores with a partly filled last block, unreached nodes and nodes past every row.
    #[test]
    fn through_is_the_least_sum_or_at_most_enough() {
        let mut checked = [0usize; 2];
        for seed in 0..40u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(1..30);
            let mut store = Store::default();
            for _ in 0..rng.random_range(1..27) {
                let node = rng.random_range(0..n) as u32;
                let dist: Vec<f64> = (0..n)
                    .map(|_| {
                        if rng.random_bool(0.1) {
                            f64::INFINITY
                        } else {
                            f64::from(rng.random_range(0..40u8))
                        }
                    })
                    .collect();
                store.push_distances(node, dist.into_iter());
            }
            let mut dv = Vec::new();
            for _ in 0..50 {
                let v = rng.random_range(0..n);
                let x = rng.random_range(0..n + 2);
                store.rows_of(v, &mut dv);
                let plain = (0..store.len())
                    .map(|s| store.dist(s, v) + store.dist(s, x))
                    .fold(f64::INFINITY, f64::min);
                let enough = f64::from(rng.random_range(0..80u8));
                let got = store.through(&dv, x, enough);
                if plain > enough {
                    assert_eq!(got.to_bits(), plain.to_bits(), "seed {seed}: {v} to {x}");
                    checked[0] += 1;
                } else {
                    assert!(got <= enough, "seed {seed}: {got} > {enough}");
                    assert!(got >= plain, "seed {seed}: {got} < {plain}");
                    checked[1] += 1;
                }
            }
        }
        assert!(checked.iter().all(|&c| c > 100), "{checked:?}");
    }
}
