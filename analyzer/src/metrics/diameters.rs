//! Component diameters, kept per component and re-measured only for the components that changed
//! since the last bin (a new node, a new edge or a merge): certified intervals kept across bins
//! (`auto`, `exact`; [`crate::diameter_certified`]) or the bounded sweep (`sweep`).

use crate::config::{DiameterMode, DiameterWeight, Every, GlobalConfig};
use crate::diameter_certified::{Certified, SMALL};
use crate::diameter_search::{diameter, sweep_from, Found, Traversal, PROOF_BUDGET};
use crate::fold::{Findings, Fold, Model, StepKind};
use crate::roadmap::Roadmap;
use crate::rows::Bin;
use std::collections::{BTreeMap, HashSet};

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
        let edges = g.take_new_edges();
        let (dirty, absorbed) = g.take_dirty();
        // Edges or nodes were taken out (a lazy planner): what is kept across bins assumes
        // growth, so every component that now holds a node a removal touched starts afresh
        // (its parts are dirty; a kept state merged into one would still see a removed edge
        // among `edges`); the others keep their state.
        let reset: HashSet<u32> = g
            .take_reset()
            .into_iter()
            .map(|v| if g.is_alive(v) { g.find(v) } else { v })
            .collect();
        if let Some(c) = &mut self.certified {
            c.merged(g, &absorbed);
            if !reset.is_empty() {
                c.forget(|root| reset.contains(&root));
            }
            c.edges_added(g, &edges);
        }
        for r in absorbed {
            self.cache.remove(&r);
            self.proof_tried.remove(&r);
        }
        if !reset.is_empty() {
            self.cache.retain(|r, _| !reset.contains(r));
            self.proof_tried.retain(|r, _| !reset.contains(r));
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

    /// A roadmap built from scratch with `g`'s live nodes and edges (same ids; removed nodes
    /// are isolated and then dropped from the comparison by their absent component).
    fn from_scratch(g: &Roadmap) -> Roadmap {
        let mut h = Roadmap::default();
        for _ in 0..g.len() {
            h.add_node();
        }
        for a in 0..g.len() as u32 {
            for (b, w) in g.edges_of(a) {
                if a < b {
                    h.add_edge(a, b, w);
                }
            }
        }
        h
    }

    /// Lazy-planner histories (nodes and edges added, edges and nodes taken out, diameters
    /// measured in between): the kept state of untouched components, the rebuilt one of
    /// touched ones, give what a from-scratch measurement of the graph as it stands gives.
    #[test]
    fn removals_keep_untouched_components_and_match_a_fresh_measurement() {
        let mut seed = 0x853C_49E6_748F_EA9Bu64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for mode in [DiameterMode::Exact, DiameterMode::Sweep, DiameterMode::Auto] {
            for round in 0..100 {
                let mut g = Roadmap::default();
                let mut d = Diameters::new(mode, DiameterWeight::Length, 0.0).exact_below(8);
                let mut removed = 0;
                for step in 0..400 {
                    let n = g.len() as u64;
                    match next() % 10 {
                        0..=2 => {
                            g.add_node();
                        }
                        3..=6 if n > 1 => {
                            let (a, b) = ((next() % n) as u32, (next() % n) as u32);
                            if a != b && g.is_alive(a) && g.is_alive(b) && !g.has_edge(a, b) {
                                g.add_edge(a, b, 1.0 + (next() % 7) as f64);
                            }
                        }
                        7 | 8 if n > 0 => {
                            let a = (next() % n) as u32;
                            if let Some(&b) = g.neighbours(a).first() {
                                removed += u64::from(g.remove_edge(a, b));
                            }
                        }
                        9 if n > 0 => {
                            let v = (next() % n) as u32;
                            if g.is_alive(v) && next() % 3 == 0 {
                                g.remove_node(v);
                                removed += 1;
                            }
                        }
                        _ => {}
                    }
                    if step % 7 != 0 {
                        continue;
                    }
                    d.update(&mut g);
                    let mut h = from_scratch(&g);
                    let dead = (0..g.len() as u32).filter(|&v| !g.is_alive(v)).count() as u64;
                    assert_eq!(g.components(), h.components() - dead, "round {round}");
                    let mut fresh =
                        Diameters::new(mode, DiameterWeight::Length, 0.0).exact_below(8);
                    fresh.update(&mut h);
                    let ours = d.max_and_sum(&mut g);
                    let (fmax, _) = fresh.max_and_sum(&mut h);
                    let lg = g
                        .largest_root()
                        .map(|r| (g.component_size(r), g.component_name(r)));
                    // The fresh graph's removed nodes are isolated singletons; they cannot be its
                    // largest unless every component is a singleton.
                    let lh = h
                        .largest_root()
                        .map(|r| (h.component_size(r), h.component_name(r)));
                    if lh.is_some_and(|(size, _)| size > 1) {
                        assert_eq!(lg, lh, "mode {mode:?} round {round} step {step}");
                        if mode != DiameterMode::Sweep {
                            assert_eq!(ours.0, fmax, "mode {mode:?} round {round} step {step}");
                        }
                    }
                    if mode == DiameterMode::Exact {
                        // Removed nodes add 0 to the fresh sum.
                        assert_eq!(
                            ours.1,
                            fresh.max_and_sum(&mut h).1,
                            "round {round} step {step}"
                        );
                    }
                }
                assert!(removed > 0);
            }
        }
    }
}
