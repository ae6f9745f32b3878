//! Component diameters by BFS (hops) or Dijkstra (lengths): the 4-sweep lower bound of
//! Crescenzi et al. (after Corneil, Dragan and Köhler's double sweep), exact on trees and usually
//! on roadmaps, and an exact mode (the eccentricity of every node) for checking it.

use crate::config::DiameterWeight;
use crate::roadmap::Roadmap;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

/// Reusable traversal buffers; epochs avoid clearing them between traversals.
#[derive(Debug, Default)]
pub struct Traversal {
    dist: Vec<f64>,
    pred: Vec<u32>,
    seen: Vec<u32>,
    done: Vec<u32>,
    epoch: u32,
    /// Nodes reached by the last traversal, in the order settled.
    pub order: Vec<u32>,
    queue: VecDeque<u32>,
    heap: BinaryHeap<Item>,
}

#[derive(Debug, PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on distance, then on node id for determinism.
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

impl Traversal {
    fn reset(&mut self, n: usize) {
        if self.seen.len() < n {
            self.dist.resize(n, 0.0);
            self.pred.resize(n, u32::MAX);
            self.seen.resize(n, 0);
            self.done.resize(n, 0);
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.done.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
        self.order.clear();
    }

    /// Distances from `src` over its component; returns the farthest node (smallest id among
    /// ties) and its distance.
    pub fn run(&mut self, g: &Roadmap, src: u32, weight: DiameterWeight) -> (u32, f64) {
        self.reset(g.len());
        let ep = self.epoch;
        self.seen[src as usize] = ep;
        self.dist[src as usize] = 0.0;
        self.pred[src as usize] = u32::MAX;
        let mut far = (src, 0.0);
        match weight {
            DiameterWeight::Hops => {
                self.queue.clear();
                self.queue.push_back(src);
                while let Some(u) = self.queue.pop_front() {
                    self.order.push(u);
                    let du = self.dist[u as usize];
                    if du > far.1 || (du == far.1 && u < far.0) {
                        far = (u, du);
                    }
                    for &v in g.neighbours(u) {
                        if self.seen[v as usize] != ep {
                            self.seen[v as usize] = ep;
                            self.dist[v as usize] = du + 1.0;
                            self.pred[v as usize] = u;
                            self.queue.push_back(v);
                        }
                    }
                }
            }
            DiameterWeight::Length | DiameterWeight::Steps => {
                self.heap.clear();
                self.heap.push(Item(0.0, src));
                while let Some(Item(d, u)) = self.heap.pop() {
                    if self.done[u as usize] == ep {
                        continue;
                    }
                    self.done[u as usize] = ep;
                    self.order.push(u);
                    if d > far.1 || (d == far.1 && u < far.0) {
                        far = (u, d);
                    }
                    for (v, w) in g.edges_of(u) {
                        let nd = d + w;
                        if self.seen[v as usize] != ep || nd < self.dist[v as usize] {
                            self.seen[v as usize] = ep;
                            self.dist[v as usize] = nd;
                            self.pred[v as usize] = u;
                            self.heap.push(Item(nd, v));
                        }
                    }
                }
            }
        }
        far
    }

    /// The node halfway along the last traversal's path to `to`.
    fn midpoint(&self, to: u32) -> u32 {
        let mut path = vec![to];
        let mut x = to;
        while self.pred[x as usize] != u32::MAX {
            x = self.pred[x as usize];
            path.push(x);
        }
        path[path.len() / 2]
    }
}

/// Extra traversals the sweep may spend proving its bound (iFUB) before settling for it.
pub const PROOF_BUDGET: usize = 8;

/// A component's diameter as found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The diameter (a lower bound when `exact` is false).
    pub value: f64,
    /// A proven upper bound (equal to `value` when `exact`).
    pub upper: f64,
    /// A peripheral node, to start the next sweep of this component from.
    pub endpoint: u32,
    /// The value is proven exact.
    pub exact: bool,
}

/// Diameter of the component holding `start` by the sweep: the 4-sweep of Crescenzi et al.
/// gives a lower bound `lb` and a central node `u`; then, as in their iFUB, nodes are taken by
/// decreasing distance d from `u` and their eccentricities raise `lb` until 2 d <= lb, which
/// proves `lb` exact (any two nodes left are within 2 d of each other). At most `budget` such
/// traversals are spent; past that the lower bound is returned with the proof's upper bound
/// max(lb, 2 d), marked not exact.
pub fn diameter(
    g: &Roadmap,
    start: u32,
    budget: usize,
    weight: DiameterWeight,
    t: &mut Traversal,
) -> Found {
    let (a1, _) = t.run(g, start, weight);
    sweep_from(g, a1, weight, budget, t)
}

/// The exhaustive diameter: every node's eccentricity (quadratic; the reference the certified
/// and swept diameters are tested against).
pub fn exhaustive(g: &Roadmap, start: u32, weight: DiameterWeight, t: &mut Traversal) -> f64 {
    t.run(g, start, weight);
    let members = t.order.clone();
    members
        .iter()
        .map(|&u| t.run(g, u, weight).1)
        .fold(0.0, f64::max)
}

/// The sweep from a node `a1` already known to be peripheral (the first BFS of the 4-sweep
/// done): the rest of the 4-sweep, then the iFUB proof.
pub fn sweep_from(
    g: &Roadmap,
    a1: u32,
    weight: DiameterWeight,
    budget: usize,
    t: &mut Traversal,
) -> Found {
    let (b1, e1) = t.run(g, a1, weight);
    let u = t.midpoint(b1);
    t.run(g, u, weight);
    // Fringe of u, farthest first (traversal order is by nondecreasing distance).
    let fringe: Vec<(u32, f64)> = t
        .order
        .iter()
        .rev()
        .map(|&x| (x, t.dist[x as usize]))
        .collect();
    // Nodes by decreasing distance from u: the first is the 4-sweep's a2, the rest the proof.
    let mut best = (e1, b1);
    // Every node's eccentricity taken (the loop ran out of nodes) proves the value too.
    let mut exact = true;
    let mut budget = budget.saturating_add(1);
    let mut upper = best.0;
    for &(x, d) in &fringe {
        if 2.0 * d <= best.0 {
            break;
        }
        if budget == 0 {
            exact = false;
            upper = 2.0 * d;
            break;
        }
        budget -= 1;
        let (y, e) = t.run(g, x, weight);
        if e > best.0 {
            best = (e, y);
        }
    }
    Found {
        value: best.0,
        upper: if exact { best.0 } else { upper.max(best.0) },
        endpoint: best.1,
        exact,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(n: u32, edges: &[(u32, u32, f64)]) -> Roadmap {
        let mut g = Roadmap::default();
        for _ in 0..n {
            g.add_node();
        }
        for &(a, b, w) in edges {
            g.add_edge(a, b, w);
        }
        g
    }

    #[test]
    fn path_cycle_and_weights() {
        let mut t = Traversal::default();
        // Path 0-1-2-3-4 plus a pendant 5 on 2: hop diameter 4.
        let g = graph(
            6,
            &[
                (0, 1, 1.0),
                (1, 2, 1.0),
                (2, 3, 1.0),
                (3, 4, 1.0),
                (2, 5, 10.0),
            ],
        );
        assert_eq!(diameter(&g, 2, 8, DiameterWeight::Hops, &mut t).value, 4.0);
        assert_eq!(exhaustive(&g, 2, DiameterWeight::Hops, &mut t), 4.0);
        // By length the pendant edge dominates: 5-2-1-0 = 12.
        assert_eq!(
            diameter(&g, 3, 8, DiameterWeight::Length, &mut t).value,
            12.0
        );
        assert_eq!(exhaustive(&g, 3, DiameterWeight::Length, &mut t), 12.0);
        // Cycle of 7: diameter 3.
        let e: Vec<_> = (0..7).map(|i| (i, (i + 1) % 7, 1.0)).collect();
        let g = graph(7, &e);
        assert_eq!(exhaustive(&g, 0, DiameterWeight::Hops, &mut t), 3.0);
        assert_eq!(diameter(&g, 0, 8, DiameterWeight::Hops, &mut t).value, 3.0);
        // A singleton.
        let g = graph(1, &[]);
        assert_eq!(diameter(&g, 0, 8, DiameterWeight::Hops, &mut t).value, 0.0);
    }

    #[test]
    fn sweep_never_above_exact_on_random_graphs() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut t = Traversal::default();
        let mut proven = 0;
        for _ in 0..200 {
            let n = rng.random_range(2..40u32);
            let m = rng.random_range(1..(2 * n));
            let e: Vec<_> = (0..m)
                .map(|_| {
                    (
                        rng.random_range(0..n),
                        rng.random_range(0..n),
                        rng.random_range(0.1..2.0),
                    )
                })
                .filter(|(a, b, _)| a != b)
                .collect();
            let g = graph(n, &e);
            for w in [DiameterWeight::Hops, DiameterWeight::Length] {
                let found = diameter(&g, 0, PROOF_BUDGET, w, &mut t);
                let (s, x) = (found.value, exhaustive(&g, 0, w, &mut t));
                assert!(s <= x + 1e-9, "sweep {s} above exact {x}");
                assert!(
                    found.upper >= x - 1e-9,
                    "upper {} below exact {x}",
                    found.upper
                );
                if found.exact {
                    assert!(
                        (s - x).abs() < 1e-9,
                        "sweep {s} claimed exact, exact is {x}"
                    );
                }
                proven += found.exact as u32;
                // Cross-check exact against petgraph's Dijkstra from every node.
                let mut pg = petgraph::graph::UnGraph::<(), f64>::new_undirected();
                let ids: Vec<_> = (0..n).map(|_| pg.add_node(())).collect();
                for &(a, b, wt) in &e {
                    pg.add_edge(
                        ids[a as usize],
                        ids[b as usize],
                        if w == DiameterWeight::Hops { 1.0 } else { wt },
                    );
                }
                let reach = petgraph::algo::dijkstra(&pg, ids[0], None, |e| *e.weight());
                let comp: Vec<_> = reach.keys().copied().collect();
                let ecc = comp
                    .iter()
                    .map(|&s| {
                        petgraph::algo::dijkstra(&pg, s, None, |e| *e.weight())
                            .values()
                            .fold(0.0f64, |a, &b| a.max(b))
                    })
                    .fold(0.0f64, f64::max);
                assert!((ecc - x).abs() < 1e-9, "exact {x} vs petgraph {ecc}");
            }
        }
        assert!(proven > 300, "only {proven} of 400 sweeps proven");
    }
}
