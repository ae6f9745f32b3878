//! The roadmap rebuilt during replay: adjacency lists (append-only between removals, so a
//! node's neighbours "before" some moment are a prefix of its list) and a union-find over
//! components that knows each component's size and smallest node id, and which components
//! changed since they were last measured.
//!
//! Lazy planners (contract 2.4) take edges and nodes out again. A removal rebuilds the
//! union-find of the one component it touched (its other components keep their roots) and
//! notes that component's nodes ([`Roadmap::take_reset`]), which tells what keeps state across
//! bins (the diameters) to start over for them alone; a removed node keeps its id and belongs
//! to no component.

/// The replayed roadmap.
#[derive(Debug, Default, Clone)]
pub struct Roadmap {
    /// Neighbours of every node, in the order added ([`Roadmap::neighbours`]), and beside
    /// them the edges' weights (motion lengths): apart, so that the walks that need no
    /// weights (components, hops, node classes) read 4 bytes a neighbour, not 16.
    nbrs: Vec<Vec<u32>>,
    wts: Vec<Vec<f64>>,
    parent: Vec<u32>,
    size: Vec<u32>,
    min_id: Vec<u32>,
    components: u64,
    largest: u32,
    /// Component roots whose members or edges changed since [`Roadmap::take_dirty`]: the set
    /// is the roots `r` with `in_dirty[r]`; `dirty` lists them in the order marked, with the
    /// entries of roots unmarked since (absorbed by a union), which `take_dirty` skips. Per
    /// edge, a flag read instead of an ordered set's search.
    dirty: Vec<u32>,
    in_dirty: Vec<bool>,
    /// Roots absorbed by a union since [`Roadmap::take_dirty`].
    absorbed: Vec<u32>,
    /// Edges added since [`Roadmap::take_new_edges`].
    new_edges: Vec<(u32, u32, f64)>,
    edges: u64,
    /// Whether each node is still in the graph.
    alive: Vec<bool>,
    /// Removals so far.
    generation: u64,
    /// Nodes of the components removals touched since [`Roadmap::take_reset`], each once
    /// (`in_reset`), so the list stays within the node count whatever the removals.
    reset: Vec<u32>,
    in_reset: Vec<bool>,
    /// Visit marks of [`Roadmap::reach`]: a node is seen when its mark is `stamp`.
    marks: Vec<u32>,
    stamp: u32,
    /// The largest edge weight added so far, and whether any was not a whole number: with
    /// whole weights, searches can queue nodes by distance in buckets
    /// ([`Roadmap::whole_weights_up_to`]).
    max_weight: f64,
    fractional: bool,
}

impl Roadmap {
    /// Nodes so far.
    pub fn len(&self) -> usize {
        self.nbrs.len()
    }

    /// No nodes yet.
    pub fn is_empty(&self) -> bool {
        self.nbrs.is_empty()
    }

    /// The neighbours of `v`, in the order their edges were added (one entry per edge: a
    /// multi-edge repeats its neighbour, a loop lists `v` twice).
    pub fn neighbours(&self, v: u32) -> &[u32] {
        &self.nbrs[v as usize]
    }

    /// The weights of `v`'s edges, in the order of [`Roadmap::neighbours`].
    pub fn weights(&self, v: u32) -> &[f64] {
        &self.wts[v as usize]
    }

    /// `v`'s edges as (neighbour, weight), in the order added.
    pub fn edges_of(&self, v: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let v = v as usize;
        self.nbrs[v]
            .iter()
            .copied()
            .zip(self.wts[v].iter().copied())
    }

    /// Every node's neighbour list, indexed by node.
    pub fn neighbour_lists(&self) -> &[Vec<u32>] {
        &self.nbrs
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
        let id = self.nbrs.len() as u32;
        self.nbrs.push(Vec::new());
        self.wts.push(Vec::new());
        self.parent.push(id);
        self.size.push(1);
        self.min_id.push(id);
        self.components += 1;
        self.in_dirty.push(false);
        self.mark_dirty(id);
        self.alive.push(true);
        id
    }

    /// Whether node `v` is still in the graph (not removed).
    pub fn is_alive(&self, v: u32) -> bool {
        self.alive.get(v as usize).copied().unwrap_or(false)
    }

    /// Removals so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Whether an edge joins `a` and `b`.
    pub fn has_edge(&self, a: u32, b: u32) -> bool {
        self.nbrs.get(a as usize).is_some_and(|l| l.contains(&b))
    }

    /// Takes one edge between `a` and `b` out (false: there is none).
    pub fn remove_edge(&mut self, a: u32, b: u32) -> bool {
        let (nbrs, wts) = (&mut self.nbrs, &mut self.wts);
        let mut take = |at: u32, x: u32| match nbrs[at as usize].iter().position(|&y| y == x) {
            Some(i) => {
                nbrs[at as usize].remove(i);
                wts[at as usize].remove(i);
                true
            }
            None => false,
        };
        if !take(a, b) {
            return false;
        }
        if a != b {
            take(b, a);
        }
        self.edges -= 1;
        self.rebuild_around(&[a, b], None);
        true
    }

    /// Takes node `v` out with every edge it has; its id stays, in no component. Returns the
    /// nodes it was joined to.
    pub fn remove_node(&mut self, v: u32) -> Vec<u32> {
        let list = std::mem::take(&mut self.nbrs[v as usize]);
        self.wts[v as usize] = Vec::new();
        for &u in &list {
            if u != v {
                let (nbrs, wts) = (&mut self.nbrs[u as usize], &mut self.wts[u as usize]);
                let mut keep = nbrs.iter().map(|&x| x != v);
                wts.retain(|_| keep.next().unwrap_or(true));
                nbrs.retain(|&x| x != v);
            }
        }
        self.edges -= list.iter().filter(|&&u| u != v).count() as u64
            + list.iter().filter(|&&u| u == v).count() as u64 / 2;
        self.alive[v as usize] = false;
        let mut former: Vec<u32> = list.into_iter().filter(|&u| u != v).collect();
        former.sort_unstable();
        former.dedup();
        self.rebuild_around(&former, Some(v));
        former
    }

    /// The union-find again over the component that held `seeds` (and `removed`, a node just
    /// taken out) before a removal: what the seeds still reach is that component's nodes, since
    /// a removal only splits. The other components keep their roots; the touched one's parts
    /// are dirty and its nodes noted for [`Roadmap::take_reset`].
    fn rebuild_around(&mut self, seeds: &[u32], removed: Option<u32>) {
        let anchor = removed.or(seeds.first().copied());
        let Some(anchor) = anchor else { return };
        let old_root = self.find(anchor);
        let largest_touched = self.components > 0 && self.find(self.largest) == old_root;
        let members = self.reach(seeds);
        self.components -= 1;
        if let Some(v) = removed {
            self.parent[v as usize] = v;
            self.size[v as usize] = 1;
            self.min_id[v as usize] = v;
        }
        for &v in &members {
            self.parent[v as usize] = v;
            self.size[v as usize] = 1;
            self.min_id[v as usize] = v;
        }
        self.components += members.len() as u64;
        for &a in &members {
            for i in 0..self.nbrs[a as usize].len() {
                let b = self.nbrs[a as usize][i];
                if a < b {
                    self.union(a, b);
                }
            }
        }
        if largest_touched {
            self.largest = self.scan_largest();
        }
        for &v in &members {
            let r = self.find(v);
            self.mark_dirty(r);
        }
        if self.in_reset.len() < self.nbrs.len() {
            self.in_reset.resize(self.nbrs.len(), false);
        }
        for v in members.into_iter().chain(removed) {
            if !std::mem::replace(&mut self.in_reset[v as usize], true) {
                self.reset.push(v);
            }
        }
        self.generation += 1;
    }

    /// The nodes reachable from `seeds` (alive ones: a removed node has no edges left).
    fn reach(&mut self, seeds: &[u32]) -> Vec<u32> {
        if self.marks.len() < self.nbrs.len() {
            self.marks.resize(self.nbrs.len(), 0);
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.marks.iter_mut().for_each(|m| *m = 0);
            self.stamp = 1;
        }
        let mut out = Vec::new();
        for &s in seeds {
            if self.alive[s as usize] && self.marks[s as usize] != self.stamp {
                self.marks[s as usize] = self.stamp;
                out.push(s);
            }
        }
        let mut i = 0;
        while i < out.len() {
            let a = out[i] as usize;
            for &b in &self.nbrs[a] {
                if self.marks[b as usize] != self.stamp {
                    self.marks[b as usize] = self.stamp;
                    out.push(b);
                }
            }
            i += 1;
        }
        out
    }

    /// The largest component's root, ties to the smaller smallest id (as [`Roadmap::union`]
    /// keeps it).
    fn scan_largest(&self) -> u32 {
        let mut best: Option<u32> = None;
        for v in 0..self.nbrs.len() as u32 {
            if !self.alive[v as usize] || self.parent[v as usize] != v {
                continue;
            }
            let better = match best {
                None => true,
                Some(b) => {
                    let (sv, sb) = (self.size[v as usize], self.size[b as usize]);
                    sv > sb || (sv == sb && self.min_id[v as usize] < self.min_id[b as usize])
                }
            };
            if better {
                best = Some(v);
            }
        }
        best.unwrap_or(0)
    }

    /// The nodes of every component a removal touched since the last call, each once: state
    /// kept for them across bins no longer holds.
    pub fn take_reset(&mut self) -> Vec<u32> {
        for &v in &self.reset {
            self.in_reset[v as usize] = false;
        }
        std::mem::take(&mut self.reset)
    }

    /// The largest weight added so far, if every weight so far is a whole number in
    /// `0..=limit` (edges taken out since count too: a bound, not the current maximum).
    pub fn whole_weights_up_to(&self, limit: u32) -> Option<u32> {
        (!self.fractional && self.max_weight <= f64::from(limit)).then_some(self.max_weight as u32)
    }

    /// Adds an undirected edge (both ends must exist).
    pub fn add_edge(&mut self, a: u32, b: u32, w: f64) {
        // Also true for NaN and the infinities, whose fraction is NaN.
        if w.fract() != 0.0 || w < 0.0 {
            self.fractional = true;
        }
        self.max_weight = self.max_weight.max(w);
        self.nbrs[a as usize].push(b);
        self.wts[a as usize].push(w);
        self.nbrs[b as usize].push(a);
        self.wts[b as usize].push(w);
        self.edges += 1;
        self.new_edges.push((a, b, w));
        let r = self.union(a, b);
        self.mark_dirty(r);
    }

    /// Puts the root `r` in the dirty set.
    fn mark_dirty(&mut self, r: u32) {
        if !std::mem::replace(&mut self.in_dirty[r as usize], true) {
            self.dirty.push(r);
            // Entries unmarked since stay listed until taken: compacted when they could
            // outnumber the nodes (removals re-rooting the same nodes again and again).
            if self.dirty.len() > 2 * self.in_dirty.len() + 64 {
                let in_dirty = &self.in_dirty;
                let mut once = vec![false; in_dirty.len()];
                self.dirty.retain(|&x| {
                    in_dirty[x as usize] && !std::mem::replace(&mut once[x as usize], true)
                });
            }
        }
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
        self.in_dirty[small as usize] = false;
        self.absorbed.push(small);
        big
    }

    /// The root of `x`'s component, without shortening the path there (for readers that hold
    /// the roadmap shared).
    pub fn root_of(&self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            x = self.parent[x as usize];
        }
        x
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
        if self.components == 0 {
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
        let mut d = Vec::with_capacity(self.dirty.len());
        for r in std::mem::take(&mut self.dirty) {
            // A root listed twice (unmarked, then marked again) is taken once.
            if std::mem::replace(&mut self.in_dirty[r as usize], false) {
                d.push(self.find(r));
            }
        }
        d.sort_unstable();
        d.dedup();
        (d, std::mem::take(&mut self.absorbed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Edges taken out and put back again and again with no `take_dirty` between: the dirty
    /// list stays within a few times the nodes, and what is taken is every current root (each
    /// once, sorted), as after a single change.
    #[test]
    fn dirty_roots_stay_bounded_under_repeated_removals() {
        let mut g = Roadmap::default();
        for _ in 0..40 {
            g.add_node();
        }
        for v in 0..39 {
            g.add_edge(v, v + 1, 1.0);
        }
        let _ = g.take_dirty();
        for round in 0..500u32 {
            let v = round % 39;
            assert!(g.remove_edge(v, v + 1));
            g.add_edge(v, v + 1, 1.0);
            assert!(g.dirty.len() <= 2 * g.len() + 64 + 1, "{}", g.dirty.len());
        }
        let root = g.find(0);
        let (dirty, _) = g.take_dirty();
        assert_eq!(dirty, vec![root]);
        assert!(g.dirty.is_empty() && g.in_dirty.iter().all(|&d| !d));
        // A root marked, absorbed, then a root again is taken once.
        let (a, b) = (g.add_node(), g.add_node());
        g.add_edge(a, b, 1.0);
        assert!(g.remove_edge(a, b));
        let (dirty, _) = g.take_dirty();
        assert_eq!(dirty, vec![a, b]);
    }

    #[test]
    fn removals_leave_the_components_of_what_is_left() {
        let mut g = Roadmap::default();
        for _ in 0..5 {
            g.add_node();
        }
        for (a, b) in [(0, 1), (1, 2), (2, 3), (3, 4)] {
            g.add_edge(a, b, 1.0);
        }
        assert_eq!((g.components(), g.edges()), (1, 4));
        assert!(g.remove_edge(2, 1));
        assert!(!g.remove_edge(2, 1));
        assert_eq!((g.components(), g.edges(), g.generation()), (2, 3, 1));
        assert_eq!(g.component_size(4), 3);
        assert_eq!(g.component_name(4), 2);
        g.remove_node(3);
        assert!(!g.is_alive(3) && g.is_alive(4));
        // {0, 1}, {2}, {4}; node 3 is in none.
        assert_eq!((g.components(), g.edges()), (3, 1));
        let (dirty, _) = g.take_dirty();
        assert_eq!(dirty.len(), 3);
        let l = g.largest_root().unwrap();
        assert_eq!(g.component_name(l), 0);
        assert!(!g.has_edge(2, 3) && g.has_edge(1, 0));
    }

    #[test]
    fn removals_list_each_touched_node_once_and_only_their_component() {
        let mut g = Roadmap::default();
        for _ in 0..6 {
            g.add_node();
        }
        // {0, 1, 2} and {3, 4, 5}: removals in the first leave the second alone.
        for (a, b) in [(0, 1), (1, 2), (0, 2), (3, 4), (4, 5)] {
            g.add_edge(a, b, 1.0);
        }
        let (root, _) = (g.find(3), g.take_dirty());
        assert!(g.remove_edge(0, 1) && g.remove_edge(1, 2));
        let mut reset = g.take_reset();
        reset.sort_unstable();
        assert_eq!(reset, vec![0, 1, 2]);
        assert_eq!(g.find(3), root, "the untouched component keeps its root");
        let (dirty, _) = g.take_dirty();
        assert!(!dirty.contains(&root), "{dirty:?}");
        assert_eq!((g.components(), g.component_size(2)), (3, 2));
        assert!(g.take_reset().is_empty());
        g.remove_node(4);
        let mut reset = g.take_reset();
        reset.sort_unstable();
        assert_eq!(reset, vec![3, 4, 5]);
        assert_eq!(g.components(), 4);
    }

    #[test]
    fn removals_keep_each_weight_beside_its_neighbour() {
        let mut g = Roadmap::default();
        for _ in 0..4 {
            g.add_node();
        }
        for (a, b, w) in [
            (0, 1, 1.5),
            (0, 2, 2.5),
            (1, 2, 3.5),
            (0, 3, 4.5),
            (2, 3, 5.5),
        ] {
            g.add_edge(a, b, w);
        }
        g.add_edge(0, 2, 6.5);
        assert!(g.remove_edge(2, 0), "the first of the two 0-2 edges goes");
        let at = |g: &Roadmap, v: u32| g.edges_of(v).collect::<Vec<_>>();
        assert_eq!(at(&g, 0), vec![(1, 1.5), (3, 4.5), (2, 6.5)]);
        assert_eq!(at(&g, 2), vec![(1, 3.5), (3, 5.5), (0, 6.5)]);
        assert_eq!(g.remove_node(1), vec![0, 2]);
        assert_eq!(at(&g, 0), vec![(3, 4.5), (2, 6.5)]);
        assert_eq!(at(&g, 2), vec![(3, 5.5), (0, 6.5)]);
        assert!(at(&g, 1).is_empty() && g.weights(1).is_empty());
        assert_eq!(g.neighbours(3), &[0, 2]);
        assert_eq!(g.weights(3), &[4.5, 5.5]);
    }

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
