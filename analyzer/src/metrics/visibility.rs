//! Visibility around growth sites (seed, section V.C): V_g = s_g / a_g, successful over
//! attempted growths of each node. For roadmap planners every local-planner call between two
//! nodes is a growth attempt at both endpoints; for trees only the `/growth` site counts (a
//! growth that reached or advanced towards its target succeeded).

use crate::fold::{Findings, Fold, Model, StepKind};
use crate::rows::Bin;

pub use crate::growth::Visibility;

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
