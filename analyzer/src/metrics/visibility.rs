//! Visibility around growth sites (seed, section V.C): V_g = s_g / a_g, successful over
//! attempted growths of each node. For roadmap planners every local-planner call between two
//! nodes is a growth attempt at both endpoints; for trees only the `/growth` site counts (a
//! growth that reached or advanced towards its target succeeded).

use crate::fold::{Findings, Fold, Model, StepKind};
use crate::report::Bin;

/// Per-node growth counters and the running distribution of V_g.
#[derive(Debug, Default, Clone)]
pub struct Visibility {
    attempts: Vec<u32>,
    successes: Vec<u32>,
    buckets: [u64; 3],
    sites: u64,
}

/// The range of V_g: 0 for [0, 1/3), 1 for [1/3, 2/3), 2 for [2/3, 1].
fn bucket(s: u32, a: u32) -> usize {
    let (s, a) = (s as u64 * 3, a as u64);
    if s < a {
        0
    } else if s < 2 * a {
        1
    } else {
        2
    }
}

impl Visibility {
    /// A new node, not yet a growth site.
    pub fn add_node(&mut self) {
        self.attempts.push(0);
        self.successes.push(0);
    }

    /// One growth attempt at `node` (which exists); true if it is the node's first.
    pub fn attempt(&mut self, node: u32, success: bool) -> bool {
        let n = node as usize;
        let (a, s) = (self.attempts[n], self.successes[n]);
        if a > 0 {
            self.buckets[bucket(s, a)] -= 1;
        } else {
            self.sites += 1;
        }
        self.attempts[n] = a + 1;
        self.successes[n] = s + success as u32;
        self.buckets[bucket(self.successes[n], a + 1)] += 1;
        a == 0
    }

    /// (attempts, successes, V_g) of a node; V_g is `None` if it was never a growth site.
    pub fn of(&self, node: u32) -> (u32, u32, Option<f64>) {
        let (a, s) = (self.attempts[node as usize], self.successes[node as usize]);
        (a, s, (a > 0).then(|| s as f64 / a as f64))
    }

    /// Nodes used as growth sites so far.
    pub fn sites(&self) -> u64 {
        self.sites
    }

    /// The growth sites whose V_g is below 1/3, by id.
    pub fn low(&self) -> Vec<u64> {
        (0..self.attempts.len())
            .filter(|&i| self.attempts[i] > 0 && bucket(self.successes[i], self.attempts[i]) == 0)
            .map(|i| i as u64)
            .collect()
    }

    /// Growth sites with V_g in [0, 1/3), [1/3, 2/3) and [2/3, 1].
    pub fn distribution(&self) -> [u64; 3] {
        self.buckets
    }
}

/// The visibility fold: growth sites and their V_g ranges per bin, a_g, s_g and V_g per node,
/// from the counts the replay keeps in [`Model::visibility`].
#[derive(Debug, Default)]
pub struct GrowthSites;

impl Fold for GrowthSites {
    fn steps(&self) -> &'static [StepKind] {
        &[]
    }

    fn close_bin(&mut self, model: &mut Model, bin: &mut Bin, _: bool) {
        bin.growth_sites = model.visibility.sites();
        bin.visibility = model.visibility.distribution();
    }

    fn finish(&mut self, model: &mut Model, out: &mut Findings) {
        for row in &mut out.nodes {
            let (a, s, v) = model.visibility.of(row.node as u32);
            row.growth_attempts = a;
            row.growth_successes = s;
            row.visibility = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_sites() {
        let mut v = Visibility::default();
        for _ in 0..4 {
            v.add_node();
        }
        // Node 0: 1 of 3 -> exactly 1/3 is in the middle range.
        v.attempt(0, true);
        v.attempt(0, false);
        v.attempt(0, false);
        // Node 1: 2 of 3 -> exactly 2/3 is in the top range.
        v.attempt(1, true);
        v.attempt(1, true);
        v.attempt(1, false);
        // Node 2: 0 of 1.
        v.attempt(2, false);
        assert_eq!(v.distribution(), [1, 1, 1]);
        assert_eq!(v.sites(), 3);
        assert_eq!(v.of(3), (0, 0, None));
        assert_eq!(v.of(1).2, Some(2.0 / 3.0));
    }
}
