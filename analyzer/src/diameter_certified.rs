//! Certified component diameters kept across bins: every bin's diameter comes with a proven
//! interval [lower, upper], refined until upper <= lower x (1 + tolerance), without walking the
//! whole component every bin.
//!
//! A roadmap only grows, so a component keeps a few *sources* whose shortest-path distances are
//! updated edge by edge as [`GrowingPaths`] does, eight sources to a row (`store.rs`): a check
//! per new edge and row, plus the few nodes an edge brings closer. From them:
//! - **lower** = the largest eccentricity among the sources (each a true shortest-path
//!   distance of the current graph);
//! - **upper**, by the argument of iFUB (Crescenzi et al.) with a centre source u: any two nodes
//!   within r of u are within 2r of each other, so with r = T / 2 for the target
//!   T = lower x (1 + tolerance) only the *fringe* {v : d(u, v) > r} needs a bound on its
//!   eccentricity. A fringe node v is *certified* by a source s when d(s, v) + ecc(s) <= T
//!   (the triangle inequality bounds ecc(v) by it), or by all of them at once when
//!   max over x of min over sources c of d(c, v) + d(c, x) <= T ([`pairs_bound`]); one that
//!   neither certifies becomes a source itself (one Dijkstra, then kept up to date). Upper is then
//!   max(2 x the largest centre distance inside r, the certified bounds of the fringe) <= T.
//!
//! Certificates stay valid while ecc(s) does not grow and T does not shrink (distances only
//! shrink), so a bin re-examines only its fringe, each node a comparison (a bound through the
//! sources, also the nodes the component gained since it was made). The centre is the node
//! halfway between the farthest pair the sources know (as the 4-sweep picks it); when the fringe
//! has outgrown it, the component is re-centred (keeping the sources in the new fringe). With
//! tolerance 0 the same procedure proves the diameter exact (`global.diameter = "exact"`).

use crate::config::DiameterWeight;
use crate::diameter_search::Traversal;
use crate::roadmap::Roadmap;
use crate::FastMap;
use planscope_problems::growing_paths::{GrowingPaths, Neighbours};
use std::collections::BTreeSet;
use store::{Row, Store};

mod dial;
mod store;

/// A component's diameter as proven: `lower <= diameter <= upper`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// A proven lower bound: the length of a shortest path between two of its nodes.
    pub lower: f64,
    /// A proven upper bound.
    pub upper: f64,
    /// A peripheral node (an end of the longest shortest path found).
    pub endpoint: u32,
}

/// Sources a component keeps before it settles fringe nodes with one-off traversals instead.
const MAX_SOURCES: usize = 48;

/// Past [`MAX_SOURCES`], a component keeps up to this many while all sources together stay
/// within [`SPARE_SOURCE_BYTES`]: on a dense component whose diameter shrinks as edges arrive,
/// the same fringe nodes fail certification bin after bin, and a kept source costs a check
/// per new edge where a one-off traversal costs a walk of the component every bin.
const MAX_KEPT_SOURCES: usize = 256;

/// The byte budget of sources past [`MAX_SOURCES`] (a small roadmap gets them all; a
/// million-node one, where 48 sources already exceed it, none).
const SPARE_SOURCE_BYTES: usize = SOURCE_BYTES / 4;

/// Bytes of source distances kept over all components; components past it are measured by
/// traversals each time (as the bounded sweep does).
const SOURCE_BYTES: usize = 1 << 30;

/// The roadmap's adjacency as `global.diameter_weight` counts it.
struct Weighted<'a> {
    g: &'a Roadmap,
    hops: bool,
}

impl<'a> Weighted<'a> {
    fn new(g: &'a Roadmap, weight: DiameterWeight) -> Self {
        Weighted {
            g,
            hops: weight == DiameterWeight::Hops,
        }
    }
}

impl Weighted<'_> {
    /// Distances from `source` over the whole graph: buckets where every weight is a small
    /// whole number (hops, steps), else the binary heap; the same distances either way.
    fn search(&self, source: u32) -> Vec<f64> {
        let bound = if self.hops {
            Some(1)
        } else {
            self.g.whole_weights_up_to(dial::MAX_WEIGHT)
        };
        // The buckets walk every distance up to the farthest, at most (nodes - 1) x the
        // largest weight: kept within a few times the heap's work, so that long chains of
        // heavy edges (a log can hold any) cannot make a search walk billions of empty buckets.
        let (n, m) = (self.g.len() as u64, self.g.edges());
        let bound = bound.filter(|&w| n * u64::from(w) <= dial::WALK_PER_ENTRY * (n + 2 * m));
        match bound {
            Some(max_weight) => dial::distances(self, source as usize, max_weight),
            None => GrowingPaths::new(self, source as usize, false).into_distances(),
        }
    }
}

impl Neighbours for Weighted<'_> {
    fn node_count(&self) -> usize {
        self.g.len()
    }
    fn for_each_neighbour(&self, u: usize, mut f: impl FnMut(usize, f64)) {
        if self.hops {
            (self.g.neighbours(u as u32).iter()).for_each(|&v| f(v as usize, 1.0));
        } else {
            (self.g.edges_of(u as u32)).for_each(|(v, w)| f(v as usize, w));
        }
    }
}

/// The farthest node of a source's distances (the smallest id on ties; `origin` itself when it
/// reaches nothing) and its distance.
fn farthest(origin: u32, dist: impl Iterator<Item = f64>) -> (u32, f64) {
    let (mut far, mut ecc) = (origin, 0.0);
    for (v, d) in dist.enumerate() {
        if d.is_finite() && d > ecc {
            (far, ecc) = (v as u32, d);
        }
    }
    (far, ecc)
}

/// One source's eccentricity (the farthest distance reached); its distances are in the
/// component's [`Store`], at the same index.
#[derive(Debug, Clone, Copy)]
struct Source {
    ecc: f64,
    far: u32,
    /// The farthest node came closer: `ecc` is an upper bound until rescanned.
    stale: bool,
}

impl Source {
    /// The eccentricity of the store's source `s` as its distances are now.
    fn scanned(store: &Store, s: usize) -> Source {
        let (far, ecc) = farthest(store.origin(s), store.distances(s));
        Source {
            ecc,
            far,
            stale: false,
        }
    }

    fn note(&mut self, v: usize, old: f64, new: f64) {
        if new > self.ecc || (new == self.ecc && (v as u32) < self.far) {
            (self.far, self.ecc) = (v as u32, new);
        } else if v as u32 == self.far && old == self.ecc {
            self.stale = true;
        }
    }
}

/// Order key of a non-negative distance.
fn key(d: f64) -> u64 {
    d.to_bits()
}

/// How a fringe node's eccentricity is bounded.
#[derive(Debug, Clone, Copy)]
enum Cert {
    /// By one source `s`: ecc(v) <= d + ecc(s), `d` = d(s, v) when certified.
    Source(u32, f64),
    /// By every source at once ([`pairs_bound`]) over the component's nodes up to
    /// `joined[..seen]`: ecc(v) <= `bound` (distances only shrink, so it stays a bound for them).
    Pairs { bound: f64, seen: usize },
}

/// Raises `bound` over the nodes `xs`, each bounded through every source c by min over c of
/// d(c, v) + d(c, x) (`dv`: v's rows, [`Store::rows_of`]; the sources taken only until they
/// give at most `bound`, which cannot raise it). `None` when some node's bound exceeds
/// `target`.
fn through_sources(
    store: &Store,
    dv: &[Row],
    xs: impl Iterator<Item = u32>,
    mut bound: f64,
    target: f64,
) -> Option<f64> {
    for x in xs {
        let best = store.through(dv, x as usize, bound);
        if best > target {
            return None;
        }
        bound = bound.max(best);
    }
    Some(bound)
}

/// Bounds ecc(v) through every source at once (the sources as hubs: d(v, x) <= d(c, v) +
/// d(c, x) for each source c), without a traversal from v: nodes x within `target - d(u, v)`
/// of the centre u are bounded by u alone, the rest one by one. `None` when some node's bound
/// exceeds `target`. Where no single source certifies a near-peripheral node (with step
/// weights, a source must lie within `target - ecc(s)` of it), the pairs usually do: the
/// centre lies on most shortest paths between the far ends, and a source near x on the rest.
fn pairs_bound(c: &Comp, v: u32, target: f64, dv: &mut Vec<Row>) -> Option<f64> {
    c.store.rows_of(v as usize, dv);
    let du = dv[0][0];
    let split = (target - du).max(0.0);
    let inner = c
        .by_center
        .range(..=(key(split), u32::MAX))
        .next_back()
        .map_or(0.0, |&(k, _)| du + f64::from_bits(k));
    let outer = c.by_center.range((key(split) + 1, 0)..).rev();
    let bound = through_sources(&c.store, dv, outer.map(|&(_, x)| x), inner, target)?;
    // du + (target - du) can round past target.
    (bound <= target).then_some(bound)
}

/// Carries a [`Cert::Pairs`] over the nodes joined since it was made: the new bound, or `None`
/// when one of them (or a smaller target) breaks it.
fn pairs_extend(
    c: &Comp,
    v: u32,
    bound: f64,
    seen: usize,
    target: f64,
    dv: &mut Vec<Row>,
) -> Option<f64> {
    if bound > target {
        return None;
    }
    c.store.rows_of(v as usize, dv);
    through_sources(
        &c.store,
        dv,
        c.joined[seen..].iter().copied(),
        bound,
        target,
    )
}

/// The target T of a lower bound: the upper bound that certifies it within `tolerance`.
fn target(lower: f64, tolerance: f64) -> f64 {
    lower * (1.0 + tolerance)
}

/// What a component keeps between bins.
#[derive(Debug)]
struct Comp {
    /// The sources' distances; source 0 is the centre.
    store: Store,
    /// The sources' eccentricities, by their index in `store`.
    sources: Vec<Source>,
    /// Nodes reached from the centre, by distance.
    by_center: BTreeSet<(u64, u32)>,
    /// Fringe certificates.
    cert: FastMap<u32, Cert>,
    /// Nodes the centre reached after the sources were set up, in the order reached (what a
    /// [`Cert::Pairs`] has not yet accounted for).
    joined: Vec<u32>,
    /// Component size and fringe size when the centre was chosen.
    centred_at: (u32, usize),
    /// Fringe size at the last certification.
    last_fringe: usize,
}

/// Certified diameters of every component big enough to keep sources.
#[derive(Debug)]
pub struct Certified {
    weight: DiameterWeight,
    tolerance: f64,
    comps: FastMap<u32, Comp>,
    t: Traversal,
    /// Full traversals spent (source set-ups and one-off eccentricities).
    pub traversals: u64,
    /// Re-centrings.
    pub recentred: u64,
    /// Fringe nodes certified through the sources together rather than a source of their own.
    pub pairs: u64,
}

/// Components smaller than this are measured exactly by traversals each time they change, by
/// default (the configuration's default, [`crate::config::DIAMETER_EXACT_BELOW`]).
pub const SMALL: u32 = crate::config::DIAMETER_EXACT_BELOW;

impl Certified {
    /// Empty, for the given weighting and relative tolerance (0: exact).
    pub fn new(weight: DiameterWeight, tolerance: f64) -> Self {
        Certified {
            weight,
            tolerance,
            comps: FastMap::default(),
            t: Traversal::default(),
            traversals: 0,
            recentred: 0,
            pairs: 0,
        }
    }

    fn source_bytes(&self) -> usize {
        self.comps.values().map(|c| c.store.bytes()).sum()
    }

    /// Follows merges: `absorbed` roots now belong to other roots; the biggest state of a merged
    /// component is kept (its sources simply reach the absorbed side as edges arrive).
    pub fn merged(&mut self, g: &mut Roadmap, absorbed: &[u32]) {
        for &r in absorbed {
            let Some(c) = self.comps.remove(&r) else {
                continue;
            };
            let to = g.find(r);
            let keep = match self.comps.get(&to) {
                Some(other) => c.centred_at.0 > other.centred_at.0,
                None => true,
            };
            if keep {
                self.comps.insert(to, c);
            }
        }
    }

    /// Drops the state of every component whose root `gone` names (a removal touched it).
    pub fn forget(&mut self, gone: impl Fn(u32) -> bool) {
        self.comps.retain(|&root, _| !gone(root));
    }

    /// Brings every kept source up to date with the edges added since the last call (merges
    /// followed first: an edge can bring closer only the nodes of the component it is in now,
    /// so each component is offered its own edges, in the order added).
    pub fn edges_added(&mut self, g: &Roadmap, edges: &[(u32, u32, f64)]) {
        let graph = Weighted::new(g, self.weight);
        let mut by_comp: FastMap<u32, Vec<(usize, usize, f64)>> = FastMap::default();
        for &(a, b, w) in edges {
            let r = g.root_of(a);
            if self.comps.contains_key(&r) {
                let w = if graph.hops { 1.0 } else { w };
                by_comp
                    .entry(r)
                    .or_default()
                    .push((a as usize, b as usize, w));
            }
        }
        for (root, edges) in &by_comp {
            let Comp {
                store,
                sources,
                by_center,
                joined,
                ..
            } = self.comps.get_mut(root).expect("a tracked component");
            store.edges_added(&graph, edges, &mut |s, v, old, new| {
                sources[s].note(v, old, new);
                if s == 0 {
                    if old.is_finite() {
                        by_center.remove(&(key(old), v as u32));
                    } else {
                        joined.push(v as u32);
                    }
                    by_center.insert((key(new), v as u32));
                }
            });
        }
    }

    /// Whether `root`'s component keeps sources (else the caller measures it by traversals).
    pub fn tracks(&self, root: u32) -> bool {
        self.comps.contains_key(&root)
    }

    /// The certified diameter of the component `root` (of `size` nodes), `start` one of its
    /// nodes; sets the component up if it keeps no sources yet. `None` when the memory budget
    /// refuses a new component (the caller measures it by traversals).
    pub fn measure(&mut self, g: &Roadmap, root: u32, start: u32, size: u32) -> Option<Interval> {
        if !self.comps.contains_key(&root) {
            let need = 3 * g.len() * 8;
            if self.source_bytes() + need > SOURCE_BYTES {
                return None;
            }
            let c = self.build(g, start, size);
            self.comps.insert(root, c);
        }
        let found = self.certify(g, root);
        let c = &self.comps[&root];
        let grown = size as f64 >= 1.25 * c.centred_at.0 as f64;
        let crowded = c.last_fringe > 4 * c.centred_at.1 + 64 || c.sources.len() > MAX_SOURCES / 2;
        if grown && crowded {
            self.recentred += 1;
            let old = self.comps.remove(&root).expect("a tracked component");
            let mut c = self.build(g, found.endpoint, size);
            // The old sources' distances are still exact: those in the new fringe would each
            // fail certification and be set up again, so they are kept (the rest are dropped,
            // each costing a check per new edge).
            let r = target(found.lower, self.tolerance) / 2.0;
            for (i, &s) in old.sources.iter().enumerate().skip(1) {
                let node = old.store.origin(i);
                let known = (0..c.store.len()).any(|k| c.store.origin(k) == node);
                if !known && c.store.dist(0, node as usize) > r {
                    c.store.push_distances(node, old.store.distances(i));
                    c.sources.push(s);
                }
            }
            self.comps.insert(root, c);
            return Some(self.certify(g, root));
        }
        Some(found)
    }

    /// Sources from scratch: the farthest node from `start` (a), the farthest from a (b), and
    /// the centre: the node minimising max(d(a, v), d(b, v)).
    fn build(&mut self, g: &Roadmap, start: u32, size: u32) -> Comp {
        self.traversals += 4;
        let graph = Weighted::new(g, self.weight);
        let probe = graph.search(start);
        let (a_node, _) = farthest(start, probe.iter().copied());
        drop(probe);
        let da = graph.search(a_node);
        let (b_node, _) = farthest(a_node, da.iter().copied());
        let db = graph.search(b_node);
        let mut centre = (f64::INFINITY, start);
        for (v, (&x, &y)) in da.iter().zip(&db).enumerate() {
            let m = x.max(y);
            if m < centre.0 {
                centre = (m, v as u32);
            }
        }
        let mut store = Store::default();
        store.push_distances(centre.1, graph.search(centre.1).into_iter());
        let by_center = store
            .distances(0)
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .map(|(v, d)| (key(d), v as u32))
            .collect();
        store.push_distances(a_node, da.iter().copied());
        if b_node != a_node {
            store.push_distances(b_node, db.iter().copied());
        }
        let sources = (0..store.len())
            .map(|s| Source::scanned(&store, s))
            .collect();
        Comp {
            store,
            sources,
            by_center,
            cert: FastMap::default(),
            joined: Vec::new(),
            centred_at: (size, 0),
            last_fringe: 0,
        }
    }

    /// Certifies the component's fringe against its sources, adding sources where none
    /// certifies a fringe node.
    fn certify(&mut self, g: &Roadmap, root: u32) -> Interval {
        let mut spare = SPARE_SOURCE_BYTES.saturating_sub(self.source_bytes());
        let weight = self.weight;
        let tolerance = self.tolerance;
        let Certified {
            comps,
            t,
            traversals,
            pairs,
            ..
        } = self;
        let c = comps.get_mut(&root).expect("a tracked component");
        let graph = Weighted::new(g, weight);
        for (i, s) in c.sources.iter_mut().enumerate() {
            if s.stale {
                *s = Source::scanned(&c.store, i);
            }
        }
        let best = |c: &Comp| {
            c.sources
                .iter()
                .map(|s| (s.ecc, s.far))
                .fold((0.0, root), |a, b| if b.0 > a.0 { b } else { a })
        };
        let (mut lower, mut endpoint) = best(c);
        let target = |lower: f64| target(lower, tolerance);
        let fringe: Vec<u32> = c
            .by_center
            .range((key(target(lower) / 2.0) + 1, 0)..)
            .rev()
            .map(|&(_, v)| v)
            .collect();
        let mut upper_fringe = 0.0f64;
        let mut dv = Vec::new();
        for &v in &fringe {
            let tgt = target(lower);
            let ok = match c.cert.get(&v) {
                Some(&Cert::Source(s, d)) => {
                    let e = c.sources[s as usize].ecc;
                    (d + e <= tgt).then_some(d + e)
                }
                Some(&Cert::Pairs { bound, seen }) => pairs_extend(c, v, bound, seen, tgt, &mut dv)
                    .inspect(|&bound| {
                        let seen = c.joined.len();
                        c.cert.insert(v, Cert::Pairs { bound, seen });
                    }),
                None => None,
            };
            if let Some(bound) = ok {
                upper_fringe = upper_fringe.max(bound);
                continue;
            }
            let cand = c
                .sources
                .iter()
                .enumerate()
                .map(|(i, s)| (c.store.dist(i, v as usize) + s.ecc, i))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
            if cand.0 <= tgt {
                let d = c.store.dist(cand.1, v as usize);
                c.cert.insert(v, Cert::Source(cand.1 as u32, d));
                upper_fringe = upper_fringe.max(cand.0);
                continue;
            }
            if let Some(bound) = pairs_bound(c, v, tgt, &mut dv) {
                *pairs += 1;
                let seen = c.joined.len();
                c.cert.insert(v, Cert::Pairs { bound, seen });
                upper_fringe = upper_fringe.max(bound);
                continue;
            }
            *traversals += 1;
            let need = graph.node_count() * std::mem::size_of::<f64>();
            let keep = c.sources.len() < MAX_SOURCES
                || (c.sources.len() < MAX_KEPT_SOURCES && spare >= need);
            let e = if keep {
                let i = c.store.push_distances(v, graph.search(v).into_iter());
                let s = Source::scanned(&c.store, i);
                spare = spare.saturating_sub(c.store.bytes_per_source());
                let e = s.ecc;
                if e > lower {
                    (lower, endpoint) = (e, s.far);
                }
                c.cert.insert(v, Cert::Source(c.sources.len() as u32, 0.0));
                c.sources.push(s);
                e
            } else {
                // Past the source cap: this bin's exact eccentricity, not kept, and with it a
                // bound for the nodes there are now.
                let (far, e) = t.run(g, v, weight);
                if e > lower {
                    (lower, endpoint) = (e, far);
                }
                let seen = c.joined.len();
                c.cert.insert(v, Cert::Pairs { bound: e, seen });
                e
            };
            upper_fringe = upper_fringe.max(e);
        }
        let r = target(lower) / 2.0;
        let inner = c
            .by_center
            .range(..=(key(r), u32::MAX))
            .next_back()
            .map(|&(k, _)| f64::from_bits(k))
            .unwrap_or(0.0);
        if c.centred_at.1 == 0 {
            c.centred_at.1 = fringe.len();
        }
        c.last_fringe = fringe.len();
        Interval {
            lower,
            upper: lower.max(2.0 * inner).max(upper_fringe),
            endpoint,
        }
    }
}

#[cfg(test)]
mod tests;
