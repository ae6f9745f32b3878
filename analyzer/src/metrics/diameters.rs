//! Component diameters, kept per component and recomputed only for the components that changed
//! since the last bin (a new node, a new edge or a merge), so a bin costs traversals of the
//! changed components only.

use crate::config::{DiameterMode, DiameterWeight, Every, GlobalConfig};
use crate::diameter_search::{diameter, proof_budget, sweep_from, Found, Traversal, PROOF_BUDGET};
use crate::fold::{Findings, Fold, Model, StepKind};
use crate::report::Bin;
use crate::roadmap::Roadmap;
use std::collections::BTreeMap;

/// Components at least this big retry a failed proof only when they have doubled.
const BIG_COMPONENT: u32 = 4096;

/// Diameters by component root, with the peripheral node each was found from.
#[derive(Debug)]
pub struct Diameters {
    mode: DiameterMode,
    weight: DiameterWeight,
    cache: BTreeMap<u32, Found>,
    /// Component size at the last proof attempt, per root.
    proof_tried: BTreeMap<u32, u32>,
    t: Traversal,
    /// Component diameters computed so far (a measure of the work done).
    pub recomputed: u64,
    /// Of those, the ones left as lower bounds (the sweep's proof ran out of budget).
    pub unproven: u64,
}

impl Diameters {
    /// Empty, for the given mode and weight.
    pub fn new(mode: DiameterMode, weight: DiameterWeight) -> Self {
        Diameters {
            mode,
            weight,
            cache: BTreeMap::new(),
            proof_tried: BTreeMap::new(),
            t: Traversal::default(),
            recomputed: 0,
            unproven: 0,
        }
    }

    /// Brings the diameters of changed components up to date.
    pub fn update(&mut self, g: &mut Roadmap) {
        let (dirty, absorbed) = g.take_dirty();
        for r in absorbed {
            self.cache.remove(&r);
            self.proof_tried.remove(&r);
        }
        for r in dirty {
            // Components only grow, so last bin's peripheral node is still inside: the sweep
            // can start there and skip its first traversal.
            let size = g.component_size(r);
            let d = match (self.cache.get(&r), self.mode) {
                (Some(f), DiameterMode::Auto) if proof_budget(self.mode, size) == usize::MAX => {
                    sweep_from(g, f.endpoint, self.weight, usize::MAX, &mut self.t)
                }
                (Some(f), DiameterMode::Sweep | DiameterMode::Auto) => {
                    // On a big component, a proof that ran out of budget is retried only once
                    // the component has doubled: dense roadmaps' giant components rarely admit
                    // one, and each failed try costs PROOF_BUDGET traversals of it.
                    let retry = f.exact
                        || size < BIG_COMPONENT
                        || self.proof_tried.get(&r).is_none_or(|&s| size >= 2 * s);
                    let budget = if retry { PROOF_BUDGET } else { 0 };
                    if retry {
                        self.proof_tried.insert(r, size);
                    }
                    sweep_from(g, f.endpoint, self.weight, budget, &mut self.t)
                }
                _ => diameter(g, r, self.mode, self.weight, &mut self.t),
            };
            self.recomputed += 1;
            self.unproven += !d.exact as u64;
            self.cache.insert(r, d);
        }
    }

    /// (max-diameter: the diameter of the largest component, sum-diameter over all components).
    pub fn max_and_sum(&self, g: &mut Roadmap) -> (f64, f64) {
        let max = g
            .largest_root()
            .and_then(|r| self.cache.get(&r))
            .map(|d| d.value)
            .unwrap_or(0.0);
        (max, self.cache.values().map(|d| d.value).sum())
    }

    /// Whether every component's diameter is proven exact (false: some are lower bounds).
    pub fn all_exact(&self) -> bool {
        self.cache.values().all(|d| d.exact)
    }
}

/// The global fold: components, the largest one, edges and the two diameters per bin, the
/// diameters measured every `global.diameter_every` bins and at the end.
#[derive(Debug)]
pub struct Global {
    diameters: Diameters,
    every: Every,
    measured_at: u64,
}

impl Global {
    /// As `cfg` says.
    pub fn new(cfg: &GlobalConfig) -> Self {
        Global {
            diameters: Diameters::new(cfg.diameter, cfg.diameter_weight),
            every: cfg.diameter_every,
            measured_at: 0,
        }
    }
}

impl Fold for Global {
    fn steps(&self) -> &'static [StepKind] {
        &[]
    }

    fn close_bin(&mut self, model: &mut Model, bin: &mut Bin, last: bool) {
        let g = &mut model.roadmap;
        let every = self.every.at(g.len() as u64, 2500);
        if last || bin.bin.is_multiple_of(every) {
            self.diameters.update(g);
            self.measured_at = bin.bin;
        }
        let (max, sum) = self.diameters.max_and_sum(g);
        bin.diameter_bin = self.measured_at;
        bin.components = g.components();
        bin.largest_component = match g.largest_root() {
            Some(r) => g.component_size(r) as u64,
            None => 0,
        };
        bin.edges_added = g.edges();
        bin.max_diameter = max;
        bin.sum_diameter = sum;
        bin.diameter_exact = self.diameters.all_exact();
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        out.diameter_work = (self.diameters.recomputed, self.diameters.unproven);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_changed_components_are_recomputed() {
        let mut g = Roadmap::default();
        let mut d = Diameters::new(DiameterMode::Sweep, DiameterWeight::Hops);
        for _ in 0..6 {
            g.add_node();
        }
        g.add_edge(0, 1, 1.0);
        g.add_edge(1, 2, 1.0);
        g.add_edge(3, 4, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 3); // {0,1,2}, {3,4}, {5}
        assert_eq!(d.max_and_sum(&mut g), (2.0, 3.0));
        g.add_edge(4, 5, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 4);
        assert_eq!(d.max_and_sum(&mut g), (2.0, 4.0));
        g.add_edge(2, 3, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 5);
        assert_eq!(d.max_and_sum(&mut g), (5.0, 5.0));
    }
}
