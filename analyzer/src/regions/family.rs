//! A family of regions (one construction rule) with memberships kept per node, so that only the
//! regions whose members, classes or internal edges changed are re-measured at a bin's end.

use super::stats::{node_stats, RegionStats, Scratch};
use crate::graph::Roadmap;
use crate::metrics::node_class::NodeClass;
use std::collections::BTreeSet;

/// One region.
#[derive(Debug, Clone, Default)]
pub struct Region {
    /// Name within its family.
    pub name: String,
    /// Member nodes.
    pub members: BTreeSet<u32>,
    /// Samples located in it (spatial families).
    pub samples: u64,
    /// Valid ones.
    pub valid: u64,
    /// Nodes that joined it in the current bin.
    pub recent_nodes: Vec<u32>,
    /// Samples located in it in the current bin, and the valid ones.
    pub recent_samples: (u64, u64),
    /// Statistics as of its last change.
    pub stats: RegionStats,
    dirty: bool,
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

    /// Puts `node` in region `r`.
    pub fn join(&mut self, node: u32, r: u32) {
        let region = &mut self.regions[r as usize];
        if region.members.insert(node) {
            region.recent_nodes.push(node);
            region.dirty = true;
            self.slot(node).push(r);
        }
    }

    /// Takes `node` out of region `r`.
    pub fn leave(&mut self, node: u32, r: u32) {
        let region = &mut self.regions[r as usize];
        if region.members.remove(&node) {
            region.recent_nodes.retain(|&x| x != node);
            region.dirty = true;
            self.slot(node).retain(|&x| x != r);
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

    /// Something about `node` changed (its class, or an edge at it): its regions are re-measured.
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

    /// Re-measures changed regions.
    pub fn measure(
        &mut self,
        g: &Roadmap,
        classes: &[Option<NodeClass>],
        configs: &[Vec<f64>],
        scratch: &mut Scratch,
    ) {
        let mut members = Vec::new();
        for region in &mut self.regions {
            if region.dirty {
                members.clear();
                members.extend(region.members.iter().copied());
                region.stats = node_stats(&members, g, classes, configs, scratch);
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
