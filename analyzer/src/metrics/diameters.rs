//! Component diameters, kept per component and re-measured only for the components that changed
//! since the last bin (a new node, a new edge or a merge): certified intervals kept across bins
//! (`auto`, `exact`; [`crate::diameter_certified`]) or the bounded sweep (`sweep`).

use crate::config::{DiameterMode, DiameterWeight, Every, GlobalConfig};
use crate::diameter_certified::{Certified, SMALL};
use crate::diameter_search::{diameter, sweep_from, Found, Traversal, PROOF_BUDGET};
use crate::fold::{Findings, Fold, Model, StepKind};
use crate::roadmap::Roadmap;
use crate::rows::Bin;
use std::collections::BTreeMap;

/// Components at least this big retry a failed proof only when they have doubled (sweep mode).
const BIG_COMPONENT: u32 = 4096;

/// Diameters by component root, with the peripheral node each was found from.
#[derive(Debug)]
pub struct Diameters {
    weight: DiameterWeight,
    cache: BTreeMap<u32, Found>,
    /// Component size at the last proof attempt, per root (sweep mode).
    proof_tried: BTreeMap<u32, u32>,
    /// Sources kept across bins (`auto` and `exact`).
    certified: Option<Certified>,
    /// Components under this size are measured exactly by the sweep.
    small: u32,
    t: Traversal,
    /// Component diameters computed so far (a measure of the work done).
    pub recomputed: u64,
    /// Of those, the ones not proven exact (an interval, or the sweep's lower bound).
    pub unproven: u64,
    /// The roadmap's [`Roadmap::generation`] the state is of.
    generation: u64,
    tolerance: Option<f64>,
}

impl Diameters {
    /// Empty, for the given mode, weight and relative tolerance of `auto`.
    pub fn new(mode: DiameterMode, weight: DiameterWeight, tolerance: f64) -> Self {
        let certified = match mode {
            DiameterMode::Auto => Some(Certified::new(weight, tolerance)),
            DiameterMode::Exact => Some(Certified::new(weight, 0.0)),
            DiameterMode::Sweep => None,
        };
        Diameters {
            weight,
            cache: BTreeMap::new(),
            proof_tried: BTreeMap::new(),
            certified,
            small: SMALL,
            t: Traversal::default(),
            recomputed: 0,
            unproven: 0,
            generation: 0,
            tolerance: match mode {
                DiameterMode::Auto => Some(tolerance),
                DiameterMode::Exact => Some(0.0),
                DiameterMode::Sweep => None,
            },
        }
    }

    /// Components under `n` nodes are measured exactly by the sweep (default
    /// [`SMALL`]).
    pub fn exact_below(mut self, n: u32) -> Self {
        self.small = n;
        self
    }

    /// Full traversals the certified diameters spent, and their re-centrings.
    pub fn certified_work(&self) -> (u64, u64) {
        self.certified
            .as_ref()
            .map_or((0, 0), |c| (c.traversals, c.recentred))
    }

    /// Brings the diameters of changed components up to date.
    pub fn update(&mut self, g: &mut Roadmap) {
        if g.generation() != self.generation {
            // Edges or nodes were taken out (a lazy planner): nothing kept across bins holds,
            // every component is dirty, and each is measured afresh.
            self.generation = g.generation();
            self.cache.clear();
            self.proof_tried.clear();
            if let (Some(c), Some(tol)) = (&mut self.certified, self.tolerance) {
                let (traversals, recentred) = (c.traversals, c.recentred);
                *c = Certified::new(self.weight, tol);
                c.traversals = traversals;
                c.recentred = recentred;
            }
        }
        let edges = g.take_new_edges();
        let (dirty, absorbed) = g.take_dirty();
        if let Some(c) = &mut self.certified {
            c.merged(g, &absorbed);
            c.edges_added(g, &edges);
        }
        for r in absorbed {
            self.cache.remove(&r);
            self.proof_tried.remove(&r);
        }
        for r in dirty {
            let size = g.component_size(r);
            let cached = self.cache.get(&r).map(|f| f.endpoint);
            let start = cached.unwrap_or(r);
            // Components only grow, so last bin's peripheral node is still inside: a sweep can
            // start there and skip its first traversal.
            let (w, t) = (self.weight, &mut self.t);
            let sweep = |budget: usize, t: &mut Traversal| match cached {
                Some(a1) => sweep_from(g, a1, w, budget, t),
                None => diameter(g, r, budget, w, t),
            };
            let d = match &mut self.certified {
                Some(c) if size >= self.small || c.tracks(r) => {
                    match c.measure(g, r, start, size) {
                        Some(iv) => Found {
                            value: iv.lower,
                            upper: iv.upper,
                            endpoint: iv.endpoint,
                            exact: iv.upper == iv.lower,
                        },
                        // Over the memory budget: the sweep with a bounded proof.
                        None => sweep(PROOF_BUDGET, t),
                    }
                }
                // Small components: the sweep with its proof run to the end (exact).
                Some(_) => sweep(usize::MAX, t),
                None => self.sweep(g, r, size),
            };
            self.recomputed += 1;
            self.unproven += !d.exact as u64;
            self.cache.insert(r, d);
        }
    }

    /// The sweep mode's bounded sweep, from last bin's peripheral node when there is one
    /// (components only grow, so it is still inside).
    fn sweep(&mut self, g: &mut Roadmap, r: u32, size: u32) -> Found {
        let Some(f) = self.cache.get(&r) else {
            return diameter(g, r, PROOF_BUDGET, self.weight, &mut self.t);
        };
        // On a big component, a proof that ran out of budget is retried only once the
        // component has doubled: dense roadmaps' giant components rarely admit one, and each
        // failed try costs PROOF_BUDGET traversals of it.
        let retry = f.exact
            || size < BIG_COMPONENT
            || self.proof_tried.get(&r).is_none_or(|&s| size >= 2 * s);
        let budget = if retry { PROOF_BUDGET } else { 0 };
        if retry {
            self.proof_tried.insert(r, size);
        }
        sweep_from(g, f.endpoint, self.weight, budget, &mut self.t)
    }

    /// (max-diameter: the diameter of the largest component, sum-diameter over all
    /// components), each as (lower, upper).
    pub fn max_and_sum(&self, g: &mut Roadmap) -> ((f64, f64), (f64, f64)) {
        let max = g
            .largest_root()
            .and_then(|r| self.cache.get(&r))
            .map(|d| (d.value, d.upper))
            .unwrap_or((0.0, 0.0));
        let sum = self
            .cache
            .values()
            .fold((0.0, 0.0), |(l, u), d| (l + d.value, u + d.upper));
        (max, sum)
    }

    /// Whether every component's diameter is proven exact (false: some are intervals).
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
            diameters: Diameters::new(cfg.diameter, cfg.diameter_weight, cfg.diameter_tolerance)
                .exact_below(cfg.diameter_exact_below),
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
        // Certified diameters cost little per bin, so `auto` measures every bin.
        let every = match self.every {
            Every::Fixed(k) => k.max(1),
            Every::Auto(_) => 1,
        };
        if last || bin.bin.is_multiple_of(every) {
            self.diameters.update(g);
            self.measured_at = bin.bin;
        }
        let ((max, max_upper), (sum, sum_upper)) = self.diameters.max_and_sum(g);
        bin.diameter_bin = self.measured_at;
        bin.components = g.components();
        bin.largest_component = match g.largest_root() {
            Some(r) => g.component_size(r) as u64,
            None => 0,
        };
        bin.edges_added = g.edges();
        bin.max_diameter = max;
        bin.sum_diameter = sum;
        bin.max_diameter_upper = max_upper;
        bin.sum_diameter_upper = sum_upper;
        bin.diameter_exact = self.diameters.all_exact();
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        out.diameter_work = (self.diameters.recomputed, self.diameters.unproven);
        out.diameter_traversals = self.diameters.certified_work();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_changed_components_are_recomputed() {
        let mut g = Roadmap::default();
        let mut d = Diameters::new(DiameterMode::Sweep, DiameterWeight::Hops, 0.0);
        for _ in 0..6 {
            g.add_node();
        }
        g.add_edge(0, 1, 1.0);
        g.add_edge(1, 2, 1.0);
        g.add_edge(3, 4, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 3); // {0,1,2}, {3,4}, {5}
        assert_eq!(d.max_and_sum(&mut g), ((2.0, 2.0), (3.0, 3.0)));
        g.add_edge(4, 5, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 4);
        assert_eq!(d.max_and_sum(&mut g), ((2.0, 2.0), (4.0, 4.0)));
        g.add_edge(2, 3, 1.0);
        d.update(&mut g);
        assert_eq!(d.recomputed, 5);
        assert_eq!(d.max_and_sum(&mut g), ((5.0, 5.0), (5.0, 5.0)));
    }
}
