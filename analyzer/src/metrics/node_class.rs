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

/// The classification fold.
pub struct Classifier {
    threshold: f64,
    offline: Option<Offline>,
    window: Option<Window>,
    /// Per node: `v + 1` if the current window's v tried it (flat arrays, not maps: this is the
    /// analyzer's hottest path).
    tried_by: Vec<u32>,
    /// Per node: whether one of those attempts succeeded.
    tried_ok: Vec<bool>,
    /// Per node: the epoch it was last counted as a neighbour in, to skip multi-edges.
    seen: Vec<u32>,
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
            tried_by: Vec::new(),
            tried_ok: Vec::new(),
            seen: Vec::new(),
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
        if self.tried_by.len() < n {
            self.tried_by.resize(n, 0);
            self.tried_ok.resize(n, false);
            self.seen.resize(n, 0);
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
        let o = other as usize;
        if self.tried_by[o] != w.v + 1 {
            self.tried_by[o] = w.v + 1;
            self.tried_ok[o] = false;
        }
        self.tried_ok[o] |= success;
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
        // Local slices: through `self`, every store to `seen` made the loop load the epoch and
        // the other arrays' addresses again.
        let (epoch, seen) = (self.epoch, &mut self.seen[..]);
        let (tried_by, tried_ok) = (&self.tried_by[..], &self.tried_ok[..]);
        for &u in &g.neighbours(vp)[..n] {
            let ui = u as usize;
            if u == w.v || seen[ui] == epoch {
                continue;
            }
            seen[ui] = epoch;
            degree += 1;
            if tried_by[ui] == w.v + 1 {
                counted += 1;
                ok += tried_ok[ui] as u32;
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
