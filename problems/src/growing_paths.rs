//! Shortest paths from one node of a graph that only grows (nodes and edges are added, never
//! removed), kept up to date edge by edge.
//!
//! Adding an edge can only shorten distances, so an insertion touches only the nodes whose
//! distance it shortens: a Dijkstra restarted from the edge's far end and stopped where nothing
//! improves (Ramalingam and Reps' decremental update, the easy half of dynamic shortest paths).
//! On roadmaps few insertions shorten anything, so keeping a source's distances costs a check
//! an edge, where searching again costs the whole component. Witness queries (recorder) and
//! certified diameters (analyzer) both keep sources this way.
//!
//! Distances are exactly a full Dijkstra's: both reach the least fixed point of
//! `d(v) = min over u of d(u) + w(u, v)`, evaluated with the same left-to-right sums from the
//! source, whatever order the edges came in.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Read access to a weighted undirected graph's adjacency lists.
pub trait Neighbours {
    /// Nodes in the graph.
    fn node_count(&self) -> usize;
    /// Calls `f(v, w)` for each edge `(u, v)` of weight `w`.
    fn for_each_neighbour(&self, u: usize, f: impl FnMut(usize, f64));
}

impl Neighbours for [Vec<(u32, f64)>] {
    fn node_count(&self) -> usize {
        self.len()
    }
    fn for_each_neighbour(&self, u: usize, mut f: impl FnMut(usize, f64)) {
        for &(v, w) in &self[u] {
            f(v as usize, w);
        }
    }
}

impl Neighbours for [Vec<(usize, f64)>] {
    fn node_count(&self) -> usize {
        self.len()
    }
    fn for_each_neighbour(&self, u: usize, mut f: impl FnMut(usize, f64)) {
        for &(v, w) in &self[u] {
            f(v, w);
        }
    }
}

/// No predecessor (the source, or a node not reached).
const NONE: u32 = u32::MAX;

/// Distances (and, if asked, a shortest-path tree) from one source, kept exact as edges are
/// added. Edge weights must be finite and non-negative (the analyzer refuses others at replay,
/// the recorder's are motion lengths).
#[derive(Debug, Clone)]
pub struct GrowingPaths {
    source: usize,
    dist: Vec<f64>,
    /// Predecessors, when the paths themselves are wanted (empty otherwise).
    pred: Vec<u32>,
    keep_paths: bool,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
}

/// Heap key of a non-negative distance: the bits of a non-negative f64 order as the values.
fn key(d: f64) -> u64 {
    d.to_bits()
}

impl GrowingPaths {
    /// Distances from `source` over `g` as it is now (one Dijkstra); with `keep_paths`, the
    /// predecessors too, for [`GrowingPaths::path_to`].
    pub fn new<G: Neighbours + ?Sized>(g: &G, source: usize, keep_paths: bool) -> Self {
        let mut p = GrowingPaths {
            source,
            dist: Vec::new(),
            pred: Vec::new(),
            keep_paths,
            heap: BinaryHeap::new(),
        };
        p.fit(g.node_count().max(source + 1));
        p.dist[source] = 0.0;
        p.settle(g, source, &mut |_, _, _| {});
        p
    }

    /// The source node.
    pub fn source(&self) -> usize {
        self.source
    }

    /// Distance to `v` (infinite when `v` is not reached).
    pub fn dist(&self, v: usize) -> f64 {
        self.dist.get(v).copied().unwrap_or(f64::INFINITY)
    }

    /// Distances by node id (infinite where not reached; the slice may be shorter than the
    /// graph: nodes past its end are not reached).
    pub fn distances(&self) -> &[f64] {
        &self.dist
    }

    /// The distances by node id, as [`GrowingPaths::distances`], kept without the rest.
    pub fn into_distances(self) -> Vec<f64> {
        self.dist
    }

    /// Bytes held per node (for memory budgets).
    pub fn bytes_per_node(&self) -> usize {
        8 + if self.keep_paths { 4 } else { 0 }
    }

    /// The path from the source to `v` (both included), if `v` is reached and paths are kept.
    pub fn path_to(&self, v: usize) -> Option<Vec<usize>> {
        if !self.keep_paths || !self.dist(v).is_finite() {
            return None;
        }
        let mut path = vec![v];
        let mut x = v;
        while self.pred[x] != NONE {
            x = self.pred[x] as usize;
            path.push(x);
            // A predecessor chain is a tree path: it cannot be longer than the graph.
            if path.len() > self.dist.len() {
                return None;
            }
        }
        path.reverse();
        Some(path)
    }

    fn fit(&mut self, n: usize) {
        if self.dist.len() < n {
            self.dist.resize(n, f64::INFINITY);
            if self.keep_paths {
                self.pred.resize(n, NONE);
            }
        }
    }

    /// Updates the distances for the edge `(a, b)` of weight `w`, which `g` already holds.
    /// `changed(v, old, new)` is called for every node whose distance went down (`old` is
    /// infinite for a node reached for the first time).
    pub fn edge_added<G: Neighbours + ?Sized>(
        &mut self,
        g: &G,
        a: usize,
        b: usize,
        w: f64,
        changed: &mut impl FnMut(usize, f64, f64),
    ) {
        self.fit(a.max(b) + 1);
        for (x, y) in [(a, b), (b, a)] {
            let nd = self.dist[x] + w;
            if nd < self.dist[y] {
                changed(y, self.dist[y], nd);
                self.dist[y] = nd;
                if self.keep_paths {
                    self.pred[y] = x as u32;
                }
                self.settle(g, y, changed);
            }
        }
    }

    /// Updates the distances for every edge of `edges` (each `(a, b, w)`, all already in `g`)
    /// at once: the ends an edge brings closer seed one Dijkstra, so a node is settled once
    /// for the batch where [`GrowingPaths::edge_added`] edge by edge settles a new node again
    /// for each of its edges. The distances are the same; `changed` may see fewer
    /// intermediate values (each call still has `new < old`, and the last one for a node
    /// gives its final distance).
    pub fn edges_added<G: Neighbours + ?Sized>(
        &mut self,
        g: &G,
        edges: &[(usize, usize, f64)],
        changed: &mut impl FnMut(usize, f64, f64),
    ) {
        self.fit(g.node_count());
        self.heap.clear();
        for &(a, b, w) in edges {
            for (x, y) in [(a, b), (b, a)] {
                let nd = self.dist[x] + w;
                if nd < self.dist[y] {
                    changed(y, self.dist[y], nd);
                    self.dist[y] = nd;
                    if self.keep_paths {
                        self.pred[y] = x as u32;
                    }
                    self.heap.push(Reverse((key(nd), y as u32)));
                }
            }
        }
        self.run(g, changed);
    }

    /// Dijkstra from `start`, whose distance was just set, relaxing only improvements.
    fn settle<G: Neighbours + ?Sized>(
        &mut self,
        g: &G,
        start: usize,
        changed: &mut impl FnMut(usize, f64, f64),
    ) {
        self.fit(g.node_count());
        self.heap.clear();
        self.heap
            .push(Reverse((key(self.dist[start]), start as u32)));
        self.run(g, changed);
    }

    /// Dijkstra from the nodes in the heap, relaxing only improvements.
    fn run<G: Neighbours + ?Sized>(&mut self, g: &G, changed: &mut impl FnMut(usize, f64, f64)) {
        while let Some(Reverse((k, u))) = self.heap.pop() {
            let u = u as usize;
            let du = self.dist[u];
            if k != key(du) {
                continue;
            }
            let (dist, pred, heap) = (&mut self.dist, &mut self.pred, &mut self.heap);
            let keep = self.keep_paths;
            g.for_each_neighbour(u, |v, w| {
                let nd = du + w;
                if nd < dist[v] {
                    changed(v, dist[v], nd);
                    dist[v] = nd;
                    if keep {
                        pred[v] = u as u32;
                    }
                    heap.push(Reverse((key(nd), v as u32)));
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Plain Dijkstra from scratch, the reference.
    fn dijkstra(adj: &[Vec<(u32, f64)>], s: usize) -> Vec<f64> {
        let mut d = vec![f64::INFINITY; adj.len()];
        let mut done = vec![false; adj.len()];
        d[s] = 0.0;
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((key(0.0), s)));
        while let Some(Reverse((_, u))) = heap.pop() {
            if done[u] {
                continue;
            }
            done[u] = true;
            for &(v, w) in &adj[u] {
                if d[u] + w < d[v as usize] {
                    d[v as usize] = d[u] + w;
                    heap.push(Reverse((key(d[v as usize]), v as usize)));
                }
            }
        }
        d
    }

    /// One step of a random growing graph: a node (always while there are fewer than two),
    /// else an edge of weight `w` between two distinct nodes, which is returned.
    fn grow(
        rng: &mut rand_chacha::ChaCha8Rng,
        adj: &mut Vec<Vec<(u32, f64)>>,
        w: f64,
    ) -> Option<(usize, usize)> {
        if adj.len() < 2 || rng.random_bool(0.3) {
            adj.push(Vec::new());
            return None;
        }
        let (a, b) = (
            rng.random_range(0..adj.len()),
            rng.random_range(0..adj.len()),
        );
        if a == b {
            return None;
        }
        adj[a].push((b as u32, w));
        adj[b].push((a as u32, w));
        Some((a, b))
    }

    #[test]
    fn equals_a_full_search_after_every_insertion() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut changes = 0usize;
        for _ in 0..40 {
            let mut adj: Vec<Vec<(u32, f64)>> = vec![Vec::new()];
            let mut paths = GrowingPaths::new(adj.as_slice(), 0, true);
            for _ in 0..rng.random_range(5..120) {
                let w = rng.random_range(0.0..3.0);
                if let Some((a, b)) = grow(&mut rng, &mut adj, w) {
                    paths.edge_added(adj.as_slice(), a, b, w, &mut |_, old, new| {
                        assert!(new < old);
                        changes += 1;
                    });
                }
                let full = dijkstra(&adj, 0);
                for (v, &d) in full.iter().enumerate() {
                    assert_eq!(paths.dist(v).to_bits(), d.to_bits(), "node {v}");
                    if let Some(p) = paths.path_to(v) {
                        let len = p.windows(2).fold(0.0, |acc, e| {
                            acc + adj[e[0]]
                                .iter()
                                .filter(|x| x.0 as usize == e[1])
                                .map(|x| x.1)
                                .fold(f64::INFINITY, f64::min)
                        });
                        assert!((len - d).abs() <= 1e-9 * (1.0 + d), "path {p:?}");
                    } else {
                        assert!(d.is_infinite());
                    }
                }
            }
        }
        assert!(changes > 200, "only {changes} distance changes");
    }

    /// Edges added in batches (a bin's worth, as the diameters take them) give the distances,
    /// to the bit, that a full search gives after each batch.
    #[test]
    fn batches_of_edges_equal_a_full_search() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut seeded = 0usize;
        for _ in 0..60 {
            let mut adj: Vec<Vec<(u32, f64)>> = vec![Vec::new()];
            let mut paths = GrowingPaths::new(adj.as_slice(), 0, true);
            for _ in 0..rng.random_range(3..30) {
                let mut batch = Vec::new();
                for _ in 0..rng.random_range(1..20) {
                    // Some equal weights, so that ties between paths occur.
                    let w = f64::from(rng.random_range(1..4u8)) * 0.1;
                    if let Some((a, b)) = grow(&mut rng, &mut adj, w) {
                        batch.push((a, b, w));
                    }
                }
                let mut last = vec![None; adj.len()];
                paths.edges_added(adj.as_slice(), &batch, &mut |v, old, new| {
                    assert!(new < old);
                    last[v] = Some(new);
                    seeded += 1;
                });
                let full = dijkstra(&adj, 0);
                for (v, &d) in full.iter().enumerate() {
                    assert_eq!(paths.dist(v).to_bits(), d.to_bits(), "node {v}");
                    if let Some(l) = last[v] {
                        assert_eq!(l.to_bits(), d.to_bits(), "the last change of {v}");
                    }
                }
            }
        }
        assert!(seeded > 200, "only {seeded} distance changes");
    }
}
