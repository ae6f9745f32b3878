//! The roadmap rebuilt during replay: adjacency lists (append-only, so a node's neighbours
//! "before" some moment are a prefix of its list) and a union-find over components that knows
//! each component's size and smallest node id, and which components changed since they were
//! last measured.

use std::collections::BTreeSet;

/// The replayed roadmap.
#[derive(Debug, Default, Clone)]
pub struct Roadmap {
    /// Neighbours of every node with the edge weight (motion length), in the order added.
    pub adj: Vec<Vec<(u32, f64)>>,
    parent: Vec<u32>,
    size: Vec<u32>,
    min_id: Vec<u32>,
    components: u64,
    largest: u32,
    /// Component roots whose members or edges changed since [`Roadmap::take_dirty`].
    dirty: BTreeSet<u32>,
    /// Roots absorbed by a union since [`Roadmap::take_dirty`].
    absorbed: Vec<u32>,
    /// Edges added since [`Roadmap::take_new_edges`].
    new_edges: Vec<(u32, u32, f64)>,
    edges: u64,
}

impl Roadmap {
    /// Nodes so far.
    pub fn len(&self) -> usize {
        self.adj.len()
    }

    /// No nodes yet.
    pub fn is_empty(&self) -> bool {
        self.adj.is_empty()
    }

    /// Connected components.
    pub fn components(&self) -> u64 {
        self.components
    }

    /// Edges in the graph.
    pub fn edges(&self) -> u64 {
        self.edges
    }

    /// Adds a node with the next id.
    pub fn add_node(&mut self) -> u32 {
        let id = self.adj.len() as u32;
        self.adj.push(Vec::new());
        self.parent.push(id);
        self.size.push(1);
        self.min_id.push(id);
        self.components += 1;
        self.dirty.insert(id);
        id
    }

    /// Adds an undirected edge (both ends must exist).
    pub fn add_edge(&mut self, a: u32, b: u32, w: f64) {
        self.adj[a as usize].push((b, w));
        self.adj[b as usize].push((a, w));
        self.edges += 1;
        self.new_edges.push((a, b, w));
        let r = self.union(a, b);
        self.dirty.insert(r);
    }

    /// The root of `x`'s component.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) -> u32 {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return ra;
        }
        let largest = self.find(self.largest);
        let (ls, lm) = (self.size[largest as usize], self.min_id[largest as usize]);
        let (big, small) = if self.size[ra as usize] >= self.size[rb as usize] {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[small as usize] = big;
        self.size[big as usize] += self.size[small as usize];
        self.min_id[big as usize] = self.min_id[big as usize].min(self.min_id[small as usize]);
        self.components -= 1;
        let (ns, nm) = (self.size[big as usize], self.min_id[big as usize]);
        // Ties go to the component with the smaller smallest id, so the choice does not depend
        // on union order.
        if largest == small || ns > ls || (ns == ls && nm < lm) {
            self.largest = big;
        }
        self.dirty.remove(&small);
        self.absorbed.push(small);
        big
    }

    /// Nodes in the component of `x`.
    pub fn component_size(&mut self, x: u32) -> u32 {
        let r = self.find(x);
        self.size[r as usize]
    }

    /// Smallest node id in the component of `x` (a stable component name).
    pub fn component_name(&mut self, x: u32) -> u32 {
        let r = self.find(x);
        self.min_id[r as usize]
    }

    /// Root of the largest component (none when the roadmap is empty).
    pub fn largest_root(&mut self) -> Option<u32> {
        if self.adj.is_empty() {
            return None;
        }
        let l = self.largest;
        Some(self.find(l))
    }

    /// The edges added since the last call, in the order added.
    pub fn take_new_edges(&mut self) -> Vec<(u32, u32, f64)> {
        std::mem::take(&mut self.new_edges)
    }

    /// The roots changed since the last call (sorted, current), and the roots that stopped being
    /// roots.
    pub fn take_dirty(&mut self) -> (Vec<u32>, Vec<u32>) {
        let d: BTreeSet<u32> = std::mem::take(&mut self.dirty)
            .into_iter()
            .map(|r| self.find(r))
            .collect();
        (d.into_iter().collect(), std::mem::take(&mut self.absorbed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_sizes_and_names() {
        let mut g = Roadmap::default();
        for _ in 0..5 {
            g.add_node();
        }
        assert_eq!(g.components(), 5);
        g.add_edge(3, 4, 1.0);
        g.add_edge(1, 2, 1.0);
        g.add_edge(2, 3, 1.0);
        assert_eq!(g.components(), 2);
        assert_eq!(g.component_size(4), 4);
        assert_eq!(g.component_name(4), 1);
        let l = g.largest_root().unwrap();
        assert_eq!(g.component_name(l), 1);
        let (dirty, absorbed) = g.take_dirty();
        assert_eq!(dirty.len(), 2);
        assert_eq!(absorbed.len(), 3);
        assert_eq!(g.take_dirty().0.len(), 0);
    }
}
