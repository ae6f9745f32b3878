//! Statistics of one region: population, node classes, valid/invalid entropy of its samples,
//! per-DOF spread of its nodes, and the components and diameters of the roadmap restricted to it.

use crate::roadmap::Roadmap;

/// Binary entropy (bits) of valid vs invalid samples; 0 for no samples.
pub fn entropy(valid: u64, total: u64) -> f64 {
    if total == 0 || valid == 0 || valid == total {
        return 0.0;
    }
    let p = valid as f64 / total as f64;
    -(p * p.log2() + (1.0 - p) * (1.0 - p).log2())
}

/// Roadmaps of at least this many nodes are packed in breadth-first order ([`Scratch::pack`]);
/// smaller ones keep their ids, since their arrays stay in cache in any order.
const RELABEL_FROM: usize = 1 << 16;

/// Scratch space reused across regions: membership and BFS state as flat stamped arrays over
/// the whole roadmap, so a region's subgraph is walked in place, never built. Every array is
/// indexed by a node's packed label ([`Scratch::pack`]), not its id.
#[derive(Debug, Default)]
pub struct Scratch {
    /// Region stamp per node (member of the current region).
    member: Vec<u32>,
    /// Component-discovery stamp per node.
    found: Vec<u32>,
    /// Sweep stamp per node.
    swept: Vec<u32>,
    dist: Vec<u32>,
    region: u32,
    sweep: u32,
    queue: Vec<u32>,
    /// The roadmap's neighbour lists packed end to end (`heads[v]..heads[v + 1]`), without
    /// the weights: a walk reads 4 bytes a neighbour from one array instead of 16 from one
    /// allocation per node. Packed once per walk ([`Scratch::pack`]) for every region.
    heads: Vec<u32>,
    nbrs: Vec<u32>,
    /// Each node's packed label.
    label: Vec<u32>,
    /// The node of each label.
    node: Vec<u32>,
    /// [`RELABEL_FROM`] unless a test lowers it.
    relabel_from: Option<usize>,
}

fn bump(counter: &mut u32, arrays: &mut [&mut Vec<u32>]) -> u32 {
    *counter = counter.wrapping_add(1);
    if *counter == 0 {
        for a in arrays.iter_mut() {
            a.iter_mut().for_each(|x| *x = 0);
        }
        *counter = 1;
    }
    *counter
}

impl Scratch {
    /// Packs the roadmap's neighbour lists, before the walks of one bin. A big roadmap's nodes
    /// are labelled in breadth-first order over the whole roadmap, so that the nodes a walk
    /// meets one after the other, and their neighbours, sit close together in every array it
    /// reads (in id order, a neighbour is anywhere in arrays far bigger than the caches).
    pub fn pack(&mut self, g: &Roadmap) {
        // Each edge is listed at both ends (a loop twice at its one).
        let total = 2 * g.edges() as usize;
        let n = g.len();
        if self.nbrs.capacity() < total {
            // The old copy goes before the new one is made, so the two never coexist (a
            // growing Vec would hold both while it moves); the spare quarter covers the walks
            // of the next 20 % of growth.
            self.nbrs = Vec::new();
            self.nbrs.reserve_exact(total + total / 4);
            self.heads = Vec::new();
            self.heads.reserve_exact(n + n / 4 + 1);
        }
        let relabelled = self.relabel(g);
        self.heads.clear();
        self.nbrs.clear();
        self.heads.push(0);
        if !relabelled {
            for list in g.neighbour_lists() {
                self.nbrs.extend_from_slice(list);
                self.heads.push(self.nbrs.len() as u32);
            }
        } else {
            let label = &self.label;
            for &u in &self.node {
                let list = g.neighbours(u);
                self.nbrs.extend(list.iter().map(|&v| label[v as usize]));
                self.heads.push(self.nbrs.len() as u32);
            }
        }
        debug_assert_eq!(self.nbrs.len(), total, "two entries an edge");
    }

    /// Labels the nodes: ids below [`RELABEL_FROM`] nodes, else breadth-first order (from the
    /// smallest id not yet labelled, component after component); whether it is the latter.
    fn relabel(&mut self, g: &Roadmap) -> bool {
        let n = g.len();
        let from = self.relabel_from.unwrap_or(RELABEL_FROM);
        let (label, node) = (&mut self.label, &mut self.node);
        node.clear();
        label.clear();
        if n < from {
            label.extend(0..n as u32);
            node.extend(0..n as u32);
            return false;
        }
        label.resize(n, u32::MAX);
        node.reserve(n);
        for s in 0..n as u32 {
            if label[s as usize] != u32::MAX {
                continue;
            }
            let mut head = node.len();
            label[s as usize] = head as u32;
            node.push(s);
            while let Some(&u) = node.get(head) {
                head += 1;
                for &v in g.neighbours(u) {
                    if label[v as usize] == u32::MAX {
                        label[v as usize] = node.len() as u32;
                        node.push(v);
                    }
                }
            }
        }
        true
    }

    fn start_region(&mut self, n: usize) -> u32 {
        if self.member.len() < n {
            self.member.resize(n, 0);
            self.found.resize(n, 0);
            self.swept.resize(n, 0);
            self.dist.resize(n, 0);
        }
        bump(&mut self.region, &mut [&mut self.member, &mut self.found])
    }

    /// BFS from the label `src` over the region's members; `sweep` false marks `found`
    /// (component discovery), true marks `swept` with a fresh stamp. Returns (the farthest
    /// node's label, its hops, nodes reached).
    fn bfs(&mut self, src: u32, sweep: bool) -> (u32, u32, usize) {
        let region = self.region;
        let mark = if sweep {
            bump(&mut self.sweep, &mut [&mut self.swept])
        } else {
            region
        };
        // The arrays as local slices: the loop keeps their addresses and lengths in registers
        // (through `self`, each was read again after every push onto the queue).
        let Scratch {
            member,
            found,
            swept,
            dist,
            queue,
            heads,
            nbrs,
            node,
            ..
        } = self;
        let (member, dist, heads, nbrs) = (&member[..], &mut dist[..], &heads[..], &nbrs[..]);
        let node = &node[..];
        let seen = if sweep {
            &mut swept[..]
        } else {
            &mut found[..]
        };
        queue.clear();
        queue.push(src);
        seen[src as usize] = mark;
        dist[src as usize] = 0;
        let mut head = 0;
        while let Some(&u) = queue.get(head) {
            head += 1;
            let du = dist[u as usize];
            let (from, to) = (heads[u as usize], heads[u as usize + 1]);
            for &v in &nbrs[from as usize..to as usize] {
                let vi = v as usize;
                if member[vi] == region && seen[vi] != mark {
                    seen[vi] = mark;
                    dist[vi] = du + 1;
                    queue.push(v);
                }
            }
        }
        // The queue holds the nodes by distance: the farthest are its last level, and of
        // those the smallest node id is taken, whatever the labels.
        let hops = dist[queue[queue.len() - 1] as usize];
        let level = queue.iter().rposition(|&v| dist[v as usize] != hops);
        let far = queue[level.map_or(0, |i| i + 1)..]
            .iter()
            .copied()
            .min_by_key(|&v| node[v as usize])
            .unwrap_or(src);
        (far, hops, queue.len())
    }
}

/// Components of the roadmap restricted to `members`, with the diameter (hops) of the largest
/// and the sum over all: components exact, diameters double-sweep lower bounds (exact on
/// trees). The roadmap is the one last [`Scratch::pack`]ed.
pub fn subgraph(
    members: impl Iterator<Item = u32> + Clone,
    scratch: &mut Scratch,
) -> (u64, f64, f64) {
    let region = scratch.start_region(scratch.heads.len().saturating_sub(1));
    for m in members.clone() {
        scratch.member[scratch.label[m as usize] as usize] = region;
    }
    let (mut components, mut sum) = (0u64, 0.0);
    let mut largest = (0usize, 0u32);
    for m in members {
        let m = scratch.label[m as usize];
        if scratch.found[m as usize] == region {
            continue;
        }
        let (a, _, size) = scratch.bfs(m, false);
        components += 1;
        let (_, ecc, _) = scratch.bfs(a, true);
        sum += ecc as f64;
        if size > largest.0 {
            largest = (size, ecc);
        }
    }
    (components, largest.1 as f64, sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entropy_and_subgraph() {
        assert_eq!(entropy(0, 0), 0.0);
        assert_eq!(entropy(5, 10), 1.0);
        assert_eq!(entropy(10, 10), 0.0);
        // Path 0-1-2-3 plus 4 alone; the region {0, 1, 3, 4} cuts the path at 2.
        let mut g = Roadmap::default();
        for _ in 0..5 {
            g.add_node();
        }
        for (a, b) in [(0, 1), (1, 2), (2, 3)] {
            g.add_edge(a, b, 1.0);
        }
        let mut scratch = Scratch::default();
        scratch.pack(&g);
        let (c, max, sum) = subgraph([0u32, 1, 3, 4].into_iter(), &mut scratch);
        assert_eq!((c, max, sum), (3, 1.0, 1.0));
        // The whole path: one component of diameter 3.
        assert_eq!(subgraph(0u32..4, &mut scratch), (1, 3.0, 3.0));
    }

    /// Random roadmaps (several components, cycles, isolated nodes) and regions (members in
    /// any order): walked over breadth-first labels, every region has the components and
    /// double-sweep diameters it has over the ids (ties between farthest nodes go to the
    /// smallest id either way, and the second sweep starts there).
    #[test]
    fn breadth_first_labels_change_no_walk() {
        use rand::seq::SliceRandom;
        use rand::{RngExt, SeedableRng};
        let mut relabelled_somewhere = false;
        for seed in 0..60u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(2..200u32);
            let mut g = Roadmap::default();
            for _ in 0..n {
                g.add_node();
            }
            for _ in 0..rng.random_range(0..3 * n) {
                let a = rng.random_range(0..n);
                // Mostly near neighbours: long paths, so that sweeps have far ends to choose.
                let b = (a + rng.random_range(1..4)).min(n - 1);
                g.add_edge(a, b, 1.0);
            }
            let (mut ids, mut labels) = (Scratch::default(), Scratch::default());
            labels.relabel_from = Some(0);
            ids.pack(&g);
            labels.pack(&g);
            relabelled_somewhere |= labels.label.iter().enumerate().any(|(v, &l)| l != v as u32);
            for _ in 0..20 {
                let mut members: Vec<u32> = (0..n).filter(|_| rng.random_bool(0.6)).collect();
                members.shuffle(&mut rng);
                assert_eq!(
                    subgraph(members.iter().copied(), &mut labels),
                    subgraph(members.iter().copied(), &mut ids),
                    "seed {seed}: {members:?}"
                );
            }
        }
        assert!(relabelled_somewhere, "no roadmap was relabelled");
    }
}
