//! Statistics of one region: population, node classes, valid/invalid entropy of its samples,
//! per-DOF spread of its nodes, and the components and diameters of the roadmap restricted to it.

use crate::config::{DiameterMode, DiameterWeight};
use crate::diameter::{diameter, Traversal};
use crate::graph::Roadmap;
use crate::metrics::node_class::NodeClass;

/// Statistics of a set of nodes (and samples) at the end of a bin.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RegionStats {
    /// Nodes in the region.
    pub nodes: u64,
    /// Of those, per class (create, merge, expand, oversample); unclassified ones are in none.
    pub classes: [u64; 4],
    /// Samples located in the region (spatial regions only).
    pub samples: u64,
    /// Valid ones.
    pub valid: u64,
    /// Standard deviation of each coordinate over the region's nodes.
    pub dof_std: Vec<f64>,
    /// Components of the roadmap restricted to the region.
    pub components: u64,
    /// Diameter (hops) of its largest component, and the sum over its components.
    pub max_diameter: f64,
    /// Sum of the components' diameters.
    pub sum_diameter: f64,
}

/// Binary entropy (bits) of valid vs invalid samples; 0 for no samples.
pub fn entropy(valid: u64, total: u64) -> f64 {
    if total == 0 || valid == 0 || valid == total {
        return 0.0;
    }
    let p = valid as f64 / total as f64;
    -(p * p.log2() + (1.0 - p) * (1.0 - p).log2())
}

/// Scratch space reused across regions: a node -> local index map as flat epoch-stamped
/// arrays (regions are recomputed every bin they change; hash maps were the cost).
#[derive(Debug, Default)]
pub struct Scratch {
    local: Vec<u32>,
    stamp: Vec<u32>,
    epoch: u32,
    t: Traversal,
}

/// Node-side statistics of `members` (sorted node ids).
pub fn node_stats(
    members: &[u32],
    g: &Roadmap,
    classes: &[Option<NodeClass>],
    configs: &[Vec<f64>],
    scratch: &mut Scratch,
) -> RegionStats {
    let mut s = RegionStats {
        nodes: members.len() as u64,
        ..RegionStats::default()
    };
    for &m in members {
        if let Some(c) = classes.get(m as usize).copied().flatten() {
            let i = NodeClass::ALL.iter().position(|&k| k == c).unwrap_or(0);
            s.classes[i] += 1;
        }
    }
    if let Some(first) = members.first().and_then(|&m| configs.get(m as usize)) {
        let d = first.len();
        let (mut sum, mut sq) = (vec![0.0; d], vec![0.0; d]);
        for &m in members {
            for (i, v) in configs[m as usize].iter().enumerate().take(d) {
                sum[i] += v;
                sq[i] += v * v;
            }
        }
        let n = members.len() as f64;
        s.dof_std = (0..d)
            .map(|i| {
                let mean = sum[i] / n;
                (sq[i] / n - mean * mean).max(0.0).sqrt()
            })
            .collect();
    }
    // The induced subgraph, relabelled 0..n.
    if scratch.stamp.len() < g.len() {
        scratch.stamp.resize(g.len(), 0);
        scratch.local.resize(g.len(), 0);
    }
    scratch.epoch = scratch.epoch.wrapping_add(1);
    if scratch.epoch == 0 {
        scratch.stamp.iter_mut().for_each(|x| *x = 0);
        scratch.epoch = 1;
    }
    let ep = scratch.epoch;
    for (i, &m) in members.iter().enumerate() {
        scratch.stamp[m as usize] = ep;
        scratch.local[m as usize] = i as u32;
    }
    let mut sub = Roadmap::default();
    for _ in members {
        sub.add_node();
    }
    for (i, &m) in members.iter().enumerate() {
        for &(k, w) in &g.adj[m as usize] {
            if scratch.stamp[k as usize] == ep {
                let j = scratch.local[k as usize];
                if (i as u32) < j {
                    sub.add_edge(i as u32, j, w);
                }
            }
        }
    }
    s.components = sub.components();
    let (roots, _) = sub.take_dirty();
    let largest = sub.largest_root();
    for r in roots {
        let d = diameter(
            &sub,
            r,
            DiameterMode::Sweep,
            DiameterWeight::Hops,
            &mut scratch.t,
        )
        .value;
        s.sum_diameter += d;
        if Some(r) == largest {
            s.max_diameter = d;
        }
    }
    s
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
        let configs: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, 1.0]).collect();
        let classes = vec![
            Some(NodeClass::Create),
            Some(NodeClass::Expand),
            None,
            None,
            None,
        ];
        let s = node_stats(
            &[0, 1, 3, 4],
            &g,
            &classes,
            &configs,
            &mut Scratch::default(),
        );
        assert_eq!(s.nodes, 4);
        assert_eq!(s.components, 3);
        assert_eq!((s.max_diameter, s.sum_diameter), (1.0, 1.0));
        assert_eq!(s.classes, [1, 0, 1, 0]);
        assert_eq!(s.dof_std[1], 0.0);
        assert!((s.dof_std[0] - 2.5f64.sqrt()).abs() < 1e-12);
    }
}
