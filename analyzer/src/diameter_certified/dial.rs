//! Shortest distances from one node when every edge weight is a whole number up to a small
//! bound (hops, the local planner's steps): Dial's bucket queue, where a node is queued in the
//! bucket of its distance (modulo a power of two past the bound: the queue holds distances
//! d to d + bound at once), so a
//! push and a pop are constant time where the binary heap of [`GrowingPaths`] pays a
//! logarithm each. New sources and the sweeps of a component's set-up run one such search
//! over the whole component.
//!
//! The distances are [`GrowingPaths`]' bit for bit: whole-number sums are exact in f64 below
//! 2^53 (a bound of [`MAX_WEIGHT`] times 2^32 nodes is far below), and every relaxation order
//! reaches the same least fixed point.
//!
//! [`GrowingPaths`]: planscope_problems::growing_paths::GrowingPaths

use planscope_problems::growing_paths::Neighbours;

/// The largest whole weight searched with buckets (one bucket per distance it spans); graphs
/// with larger or fractional weights go to the binary heap.
pub(super) const MAX_WEIGHT: u32 = 4096;

/// Empty buckets a search may walk per node and adjacency entry of the graph before the heap
/// is the cheaper search (the caller's choice: a bucket step is a few instructions, a heap
/// operation a few tens).
pub(super) const WALK_PER_ENTRY: u64 = 16;

/// Distances from `source` over `g`, every weight of which is a whole number in
/// `0..=max_weight` (callers pass at most [`MAX_WEIGHT`]: the buckets are as many); infinite
/// where not reached.
pub(super) fn distances<G: Neighbours + ?Sized>(g: &G, source: usize, max_weight: u32) -> Vec<f64> {
    let n = g.node_count().max(source + 1);
    let mut dist = vec![f64::INFINITY; n];
    // A power of two past the largest weight, so a bucket is a mask, not a division.
    let span = (max_weight as usize + 1).next_power_of_two();
    let mask = span as u64 - 1;
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); span];
    let mut queued = 1usize;
    dist[source] = 0.0;
    buckets[0].push(source as u32);
    let mut spare = Vec::new();
    // Every queued entry has a distance in d..=d + max_weight, within span, so the bucket of d
    // holds exactly the entries of distance d; each turn of the loop settles d or moves past an
    // empty bucket, and d never passes the largest distance (n - 1) x max_weight.
    let mut d = 0u64;
    while queued > 0 {
        let slot = (d & mask) as usize;
        if buckets[slot].is_empty() {
            d += 1;
            continue;
        }
        // Taken out whole: zero-weight edges queue into this same bucket while it is walked.
        std::mem::swap(&mut buckets[slot], &mut spare);
        queued -= spare.len();
        let du = d as f64;
        for &u in &spare {
            let u = u as usize;
            if dist[u] != du {
                // Queued again at a smaller distance since; settled there.
                continue;
            }
            g.for_each_neighbour(u, |v, w| {
                let nd = du + w;
                if nd < dist[v] {
                    dist[v] = nd;
                    buckets[(nd as u64 & mask) as usize].push(v as u32);
                    queued += 1;
                }
            });
        }
        spare.clear();
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;
    use planscope_problems::growing_paths::GrowingPaths;
    use rand::{RngExt, SeedableRng};

    /// Random multigraphs with zero weights, loops, parts the source does not reach and
    /// weights up to the bound: the distances are a binary-heap Dijkstra's bit for bit.
    #[test]
    fn bucket_distances_equal_the_heap_search() {
        for seed in 0..40u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(1..300usize);
            let max_w = [0u32, 1, 2, 7, 60, MAX_WEIGHT][seed as usize % 6];
            let mut adj: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
            for _ in 0..rng.random_range(0..4 * n) {
                // The last tenth of the nodes is left to edges among itself.
                let part = |x: usize| x * 10 >= 9 * n;
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                if part(a) != part(b) {
                    continue;
                }
                let w = f64::from(rng.random_range(0..=max_w));
                adj[a].push((b as u32, w));
                if a != b {
                    adj[b].push((a as u32, w));
                }
            }
            for source in [0, n / 2, n - 1] {
                let want = GrowingPaths::new(adj.as_slice(), source, false);
                let got = distances(adj.as_slice(), source, max_w);
                assert_eq!(got.len(), want.distances().len(), "seed {seed}");
                for (v, d) in got.iter().enumerate() {
                    assert_eq!(
                        d.to_bits(),
                        want.dist(v).to_bits(),
                        "seed {seed} {source}->{v}"
                    );
                }
            }
        }
    }
}
