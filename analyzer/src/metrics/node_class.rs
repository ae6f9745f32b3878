//! Node classification (seed, section V.B): each new node v is classified once all its
//! connection attempts are in, i.e. when the next node arrives or the log ends.
//!
//! - cc-create: the number of components went up (v connected to nothing);
//! - cc-merge: it went down;
//! - otherwise cc-expand if E(v) >= E_t, else cc-oversample.
//!
//! E(v) is the largest E(v, v') over the nodes v' that v connected to, where E(v, v') is the
//! fraction of v''s neighbours (those it had before v arrived) that v cannot connect to. Which
//! neighbours count:
//! - those the planner tried to connect to v (the logged attempts, either direction);
//! - with p > 0, each untried one is tested offline with probability p (or 1 / degree(v')),
//!   with the problem embedded in the log and its local planner, stopping as the seed does once
//!   the connections achieved exceed both E_t x neighbours and E_t x attempts;
//! - untried and untested neighbours do not count at all, and E(v, v') = 0 when none counts
//!   (with p = 0 a tree node, whose only attempt is its parent, is never cc-expand);
//! - a v' with no neighbours at all was a component of its own, which v expands: E(v, v') = 1.

use super::offline::Offline;
use crate::config::Probability;
use crate::fold::{Fold, Model, Step, StepKind};
use crate::roadmap::Roadmap;
use crate::rows::Bin;
use planscope_schemas::PerClass;
use rand::RngExt;

pub use planscope_schemas::NodeClass;

pub use crate::rows::Classified;

#[derive(Debug)]
struct Window {
    v: u32,
    comps_before: u64,
    /// Nodes v was joined to by an added edge.
    joined: Vec<u32>,
}

/// What the classifier knows of one node during the current window (flat, not a map: this
/// is the analyzer's hottest path).
#[derive(Debug, Clone, Copy, Default)]
struct Mark {
    /// `v + 1` if the current window's v tried it.
    tried_by: u32,
    /// The epoch it was last counted as a neighbour in, to skip multi-edges.
    seen: u32,
    /// Whether one of v's attempts at it succeeded.
    tried_ok: bool,
}

/// The classification fold.
pub struct Classifier {
    threshold: f64,
    offline: Option<Offline>,
    window: Option<Window>,
    /// Per node, what the neighbour scans read about it, side by side: one cache line a
    /// neighbour, where three arrays were three (on big roadmaps, three misses).
    marks: Vec<Mark>,
    epoch: u32,
    /// Per node: `v + 1` if it gained an edge during v's window, with its adjacency length
    /// before (its neighbours "before v" are that prefix).
    before_by: Vec<u32>,
    before_len: Vec<u32>,
}

impl Classifier {
    /// A classifier with threshold E_t, and offline tests if `offline` is given.
    pub fn new(threshold: f64, offline: Option<Offline>) -> Self {
        Classifier {
            threshold,
            offline,
            window: None,
            marks: Vec::new(),
            epoch: 0,
            before_by: Vec::new(),
            before_len: Vec::new(),
        }
    }

    /// The offline tester, if any.
    pub fn offline(&self) -> Option<&Offline> {
        self.offline.as_ref()
    }

    /// Call before node `v` is added to `g`; returns the classification of the previous node.
    pub fn node(&mut self, g: &mut Roadmap, v: u32, configs: &[Vec<f64>]) -> Option<Classified> {
        let done = self.close(g, configs);
        let n = v as usize + 1;
        if self.marks.len() < n {
            self.marks.resize(n, Mark::default());
            self.before_by.resize(n, 0);
            self.before_len.resize(n, 0);
        }
        self.window = Some(Window {
            v,
            comps_before: g.components(),
            joined: Vec::new(),
        });
        done
    }

    /// Call for every attempt between two nodes, before an added edge goes into `g`.
    pub fn edge(&mut self, g: &Roadmap, a: u32, b: u32, success: bool, added: bool) {
        let Some(w) = self.window.as_mut() else {
            return;
        };
        for x in [a, b] {
            let xi = x as usize;
            if x != w.v && added && self.before_by[xi] != w.v + 1 {
                self.before_by[xi] = w.v + 1;
                self.before_len[xi] = g.neighbours(x).len() as u32;
            }
        }
        let other = if a == w.v {
            b
        } else if b == w.v {
            a
        } else {
            return;
        };
        if other == w.v {
            return;
        }
        let m = &mut self.marks[other as usize];
        if m.tried_by != w.v + 1 {
            m.tried_by = w.v + 1;
            m.tried_ok = false;
        }
        m.tried_ok |= success;
        if added && !w.joined.contains(&other) {
            w.joined.push(other);
        }
    }

    /// Classifies the last node (call at the end of the log).
    pub fn finish(&mut self, g: &mut Roadmap, configs: &[Vec<f64>]) -> Option<Classified> {
        self.close(g, configs)
    }

    fn close(&mut self, g: &mut Roadmap, configs: &[Vec<f64>]) -> Option<Classified> {
        let w = self.window.take()?;
        let after = g.components();
        let mut tests = 0;
        let mut expansion: f64 = 0.0;
        for &vp in &w.joined {
            let n = if self.before_by[vp as usize] == w.v + 1 {
                self.before_len[vp as usize] as usize
            } else {
                g.neighbours(vp).len()
            };
            let (e, t) = self.expansion(g, &w, vp, n, configs);
            expansion = expansion.max(e);
            tests += t;
        }
        let class = if after > w.comps_before {
            NodeClass::Create
        } else if after < w.comps_before {
            NodeClass::Merge
        } else if expansion >= self.threshold {
            NodeClass::Expand
        } else {
            NodeClass::Oversample
        };
        Some(Classified {
            node: w.v,
            class,
            expansion,
            component: g.component_name(w.v),
            offline_tests: tests,
        })
    }

    /// E(v, v') over the first `n` neighbours of v' (those it had before v), and offline tests run.
    fn expansion(
        &mut self,
        g: &Roadmap,
        w: &Window,
        vp: u32,
        n: usize,
        configs: &[Vec<f64>],
    ) -> (f64, u32) {
        self.epoch = self.epoch.wrapping_add(1);
        let mut degree = 0usize;
        let (mut ok, mut counted) = (0u32, 0u32);
        // Untried neighbours matter only to offline tests (p > 0).
        let collect = self.offline.is_some();
        let mut untried = Vec::new();
        // A local slice: through `self`, every store to a mark made the loop load the epoch
        // and the array's address again.
        let (epoch, marks) = (self.epoch, &mut self.marks[..]);
        for &u in &g.neighbours(vp)[..n] {
            let m = &mut marks[u as usize];
            if u == w.v || m.seen == epoch {
                continue;
            }
            m.seen = epoch;
            degree += 1;
            if m.tried_by == w.v + 1 {
                counted += 1;
                ok += m.tried_ok as u32;
            } else if collect {
                untried.push(u);
            }
        }
        if degree == 0 {
            return (1.0, 0);
        }
        let mut tests = 0;
        if let Some(off) = self.offline.as_mut() {
            let p = match off.p {
                Probability::Fixed(p) => p,
                Probability::Named(_) => 1.0 / degree as f64,
                // Resolved by Config::for_run before any replay that tests offline.
                Probability::Auto(_) => 1.0,
            };
            let et = self.threshold;
            for u in untried {
                // Drawn for every candidate so the random stream does not depend on the cache.
                let pick = off.rng.random::<f64>() < p;
                if ok as f64 > et * degree as f64 && ok as f64 > et * counted as f64 {
                    break;
                }
                if pick {
                    counted += 1;
                    tests += 1;
                    ok += off.connects(w.v, u, configs) as u32;
                }
            }
        }
        if counted == 0 {
            (0.0, tests)
        } else {
            ((counted - ok) as f64 / counted as f64, tests)
        }
    }
}

/// The node-class fold: the classes the replay decided ([`Step::Classified`]), per node (the
/// class columns of `nodes.csv`), per bin (`new_*`) and so far (`pop_*`).
#[derive(Debug, Default)]
pub struct Classes {
    totals: PerClass<u64>,
    new: PerClass<u64>,
}

impl Fold for Classes {
    fn steps(&self) -> &'static [StepKind] {
        &[StepKind::Classified]
    }

    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        let Step::Classified(c) = step else { return };
        self.totals[c.class] += 1;
        // A node is classified before the node after it arrives, so before its bin closes.
        self.new[c.class] += 1;
        let row = &mut model.nodes[c.node as usize];
        row.class = Some(c.class);
        row.expansion = c.expansion;
        row.component = c.component;
        row.offline_tests = c.offline_tests;
    }

    fn close_bin(&mut self, _: &mut Model, bin: &mut Bin, _: bool) {
        bin.classified = self.totals;
        bin.new_nodes = std::mem::take(&mut self.new);
    }
}
