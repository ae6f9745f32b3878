//! A family of regions (one construction rule). Counts, class populations and per-coordinate
//! sums are kept incrementally as nodes join, leave and get classified, so a bin costs only
//! what changed; the restricted roadmap's components and diameters are re-walked only for
//! regions whose members or internal edges changed, on the schedule `regions.subgraph_every`.

use super::stats::{subgraph, Scratch};
use planscope_schemas::NodeClass;
use planscope_schemas::PerClass;
use std::collections::BTreeSet;

/// One region.
#[derive(Debug, Clone, Default)]
pub struct Region {
    /// Name within its family.
    pub name: String,
    /// Member nodes.
    pub members: BTreeSet<u32>,
    /// Members per class (create, merge, expand, oversample); unclassified ones in none.
    pub classes: PerClass<u64>,
    /// Per-coordinate sums and sums of squares of the members' configurations.
    sum: Vec<f64>,
    sq: Vec<f64>,
    /// Samples located in it (spatial families).
    pub samples: u64,
    /// Valid ones.
    pub valid: u64,
    /// Nodes that joined it in the current bin.
    pub recent_nodes: Vec<u32>,
    /// Samples located in it in the current bin, and the valid ones.
    pub recent_samples: (u64, u64),
    /// Components, max and sum diameter of the restricted roadmap, and the bin they are from.
    pub subgraph: (u64, f64, f64),
    /// Bin of the last subgraph walk (none: never walked).
    pub subgraph_bin: Option<u64>,
    dirty: bool,
}

impl Region {
    /// Standard deviation of each coordinate over the members.
    pub fn dof_std(&self) -> Vec<f64> {
        let n = self.members.len() as f64;
        if n == 0.0 {
            return vec![];
        }
        self.sum
            .iter()
            .zip(&self.sq)
            .map(|(s, q)| {
                let mean = s / n;
                (q / n - mean * mean).max(0.0).sqrt()
            })
            .collect()
    }

    fn add(&mut self, q: &[f64], sign: f64) {
        if self.sum.len() < q.len() {
            self.sum.resize(q.len(), 0.0);
            self.sq.resize(q.len(), 0.0);
        }
        for (i, v) in q.iter().enumerate() {
            self.sum[i] += sign * v;
            self.sq[i] += sign * v * v;
        }
    }
}

/// Regions of one construction rule.
#[derive(Debug, Clone, Default)]
pub struct Family {
    /// `visibility` / `expansion`, `coverage`, `gap`, `gain`.
    pub name: &'static str,
    /// Its regions, in creation order.
    pub regions: Vec<Region>,
    /// Regions of each node.
    pub of_node: Vec<Vec<u32>>,
}

impl Family {
    /// An empty family.
    pub fn new(name: &'static str) -> Self {
        Family {
            name,
            ..Family::default()
        }
    }

    /// Adds an empty region; returns its index.
    pub fn add_region(&mut self, name: String) -> u32 {
        self.regions.push(Region {
            name,
            dirty: true,
            ..Region::default()
        });
        self.regions.len() as u32 - 1
    }

    fn slot(&mut self, node: u32) -> &mut Vec<u32> {
        let n = node as usize;
        if self.of_node.len() <= n {
            self.of_node.resize(n + 1, Vec::new());
        }
        &mut self.of_node[n]
    }

    /// Puts `node` (at `q`, of class `class` if known) in region `r`.
    pub fn join(&mut self, node: u32, r: u32, q: &[f64], class: Option<NodeClass>) {
        let region = &mut self.regions[r as usize];
        if region.members.insert(node) {
            region.recent_nodes.push(node);
            region.dirty = true;
            region.add(q, 1.0);
            if let Some(c) = class {
                region.classes[c] += 1;
            }
            self.slot(node).push(r);
        }
    }

    /// Puts the nodes `ids` (ascending, none in `r` yet) in the empty region `r`: what a
    /// [`Family::join`] of each would give, but the member set is built in one pass and the
    /// nodes are not recent (a rebuilt family's regions start from their rebuild).
    pub fn fill(
        &mut self,
        r: u32,
        ids: Vec<u32>,
        configs: &[Vec<f64>],
        classes: &[Option<NodeClass>],
    ) {
        debug_assert!(ids.windows(2).all(|w| w[0] < w[1]), "ascending ids");
        for &id in &ids {
            let q = &configs[id as usize];
            let region = &mut self.regions[r as usize];
            region.add(q, 1.0);
            if let Some(c) = classes[id as usize] {
                region.classes[c] += 1;
            }
            self.slot(id).push(r);
        }
        let region = &mut self.regions[r as usize];
        debug_assert!(region.members.is_empty(), "an empty region");
        region.members = ids.into_iter().collect();
        region.dirty = true;
    }

    /// Takes `node` out of region `r`.
    pub fn leave(&mut self, node: u32, r: u32, q: &[f64], class: Option<NodeClass>) {
        let region = &mut self.regions[r as usize];
        if region.members.remove(&node) {
            region.recent_nodes.retain(|&x| x != node);
            region.dirty = true;
            region.add(q, -1.0);
            if let Some(c) = class {
                region.classes[c] -= 1;
            }
            self.slot(node).retain(|&x| x != r);
        }
    }

    /// `node` was classified.
    pub fn classify(&mut self, node: u32, class: NodeClass) {
        if let Some(rs) = self.of_node.get(node as usize) {
            for &r in rs {
                self.regions[r as usize].classes[class] += 1;
            }
        }
    }

    /// Counts a sample in region `r`.
    pub fn sample(&mut self, r: u32, valid: bool) {
        let region = &mut self.regions[r as usize];
        region.samples += 1;
        region.valid += valid as u64;
        region.recent_samples.0 += 1;
        region.recent_samples.1 += valid as u64;
    }

    /// An edge at `node` was added: its regions' restricted roadmaps changed.
    pub fn touch(&mut self, node: u32) {
        if let Some(rs) = self.of_node.get(node as usize) {
            for &r in rs {
                self.regions[r as usize].dirty = true;
            }
        }
    }

    /// Removes every region (before a rebuild).
    pub fn clear(&mut self) {
        self.regions.clear();
        self.of_node.iter_mut().for_each(Vec::clear);
    }

    /// Re-walks the restricted roadmaps of changed regions, over the roadmap last
    /// [`Scratch::pack`]ed.
    pub fn measure(&mut self, scratch: &mut Scratch, bin: u64) {
        for region in &mut self.regions {
            if region.dirty {
                region.subgraph = subgraph(region.members.iter().copied(), scratch);
                region.subgraph_bin = Some(bin);
                region.dirty = false;
            }
        }
    }

    /// Starts a new bin: forgets the "recent" part.
    pub fn new_bin(&mut self) {
        for region in &mut self.regions {
            region.recent_nodes.clear();
            region.recent_samples = (0, 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Filling a rebuilt family's regions in one pass leaves what joining each node and
    /// starting a bin leaves: members, classes, spreads (bit for bit), each node's regions.
    #[test]
    fn a_fill_equals_joins_then_a_new_bin() {
        let configs: Vec<Vec<f64>> = (0..40)
            .map(|i| {
                vec![
                    (i * 7 % 11) as f64 * 0.37,
                    (i % 5) as f64 - 1.5,
                    i as f64 * 1e-3,
                ]
            })
            .collect();
        let classes: Vec<Option<NodeClass>> = (0..40)
            .map(|i| match i % 4 {
                0 => Some(NodeClass::Create),
                1 => Some(NodeClass::Expand),
                2 => Some(NodeClass::Oversample),
                _ => None,
            })
            .collect();
        let region_of = |id: usize| (id * 13 % 3) as u32;
        let (mut joined, mut filled) = (Family::new("gap"), Family::new("gap"));
        for f in [&mut joined, &mut filled] {
            for name in ["a", "b", "c"] {
                f.add_region(name.into());
            }
        }
        for (id, q) in configs.iter().enumerate() {
            joined.join(id as u32, region_of(id), q, classes[id]);
        }
        joined.new_bin();
        for r in 0..3 {
            let ids = (0..40u32)
                .filter(|&id| region_of(id as usize) == r)
                .collect();
            filled.fill(r, ids, &configs, &classes);
        }
        for (a, b) in joined.regions.iter().zip(&filled.regions) {
            assert_eq!(a.members, b.members);
            assert!(!a.members.is_empty());
            assert_eq!(a.classes, b.classes);
            let bits = |r: &Region| r.dof_std().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b));
            assert!(a.recent_nodes.is_empty() && b.recent_nodes.is_empty());
            assert!(b.dirty);
        }
        assert_eq!(joined.of_node, filled.of_node);
    }
}
