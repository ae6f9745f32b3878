//! Lazy PRM (Bohlin and Kavraki, "Path planning using lazy PRM", ICRA 2000): the roadmap's
//! edges are placed without checking their motions; the shortest start-goal path through the
//! roadmap is searched, and only its edges are checked, each invalid one leaving the graph,
//! until a path of checked edges joins start and goal. The roadmap grows by a batch of nodes
//! whenever no path is left to try.
//!
//! One difference from the paper: its nodes are drawn unchecked too; here every sample is
//! checked when drawn (planscope's `Ctx::sample`), so only edges are lazy.

use super::roadmap::K;
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

const BATCH: ParamSpec = ParamSpec {
    name: "batch",
    default: 50.0,
    min: 1.0,
    max: 1e6,
    integer: true,
    help: "nodes added whenever no start-goal path is left to check",
};

/// Lazy PRM.
#[derive(Debug, Clone)]
pub struct LazyPrm {
    k: usize,
    batch: usize,
}

impl Planner for LazyPrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "lazy-prm",
        about: "Lazy PRM: edges placed unchecked, checked only on candidate start-goal paths",
        params: &[K, BATCH],
        step_param: None,
        needs_goal: true,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(LazyPrm {
            k: p.int("k")?,
            batch: p.int("batch")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let ends = [ctx.problem.start.clone(), ctx.problem.goal.clone()];
        let [Some(start), Some(goal)] = ends else {
            return StopReason::Planner;
        };
        let s = self.node(ctx, start, "start");
        let g = self.node(ctx, goal, "goal");
        let mut solved = false;
        loop {
            if let Some(r) = ctx.should_stop() {
                return r;
            }
            if !solved {
                if let Some(path) = shortest(ctx, s, g) {
                    ctx.iteration += 1;
                    solved = check_path(ctx, &path);
                    continue;
                }
            }
            // No path left to try (or one is found): the roadmap grows by a batch.
            for _ in 0..self.batch {
                if let Some(r) = ctx.should_stop() {
                    return r;
                }
                ctx.iteration += 1;
                let q = ctx.problem.sample(&mut ctx.rng);
                if let (id, true) = ctx.sample(&q, "node") {
                    self.place(ctx, q, id);
                }
            }
        }
    }
}

impl LazyPrm {
    /// The start or goal as a node (checked when the problem loaded), connected lazily.
    fn node<R: Recorder>(&self, ctx: &mut Ctx<'_, R>, q: Vec<f64>, purpose: &'static str) -> usize {
        let (sample, _) = ctx.sample(&q, purpose);
        self.place(ctx, q, sample)
    }

    /// Adds `q` (drawn as `sample`) as a node and places unchecked edges to its `k` nearest
    /// nodes.
    fn place<R: Recorder>(&self, ctx: &mut Ctx<'_, R>, q: Vec<f64>, sample: u64) -> usize {
        let v = ctx.add_node(q, Some(sample), None, None);
        let q = ctx.node(v).to_vec();
        for (u, _) in ctx.k_nearest(&q, self.k, |i| i == v) {
            ctx.add_unchecked_edge(v, u, "connect");
        }
        v
    }
}

/// Checks the path's unchecked edges from both ends inwards, as the paper does (an invalid
/// edge is likelier near obstacles, which the ends do not tell apart): `true` when every edge
/// is valid, `false` at the first invalid one.
fn check_path<R: Recorder>(ctx: &mut Ctx<'_, R>, path: &[usize]) -> bool {
    let edges: Vec<(usize, usize)> = path.windows(2).map(|w| (w[0], w[1])).collect();
    let (mut lo, mut hi) = (0usize, edges.len());
    let mut front = true;
    while lo < hi {
        let (a, b) = if front {
            lo += 1;
            edges[lo - 1]
        } else {
            hi -= 1;
            edges[hi]
        };
        front = !front;
        let checked = ctx.neighbours(a).iter().any(|&(x, _)| x == b);
        if !checked && !ctx.check_unchecked_edge(a, b, "path") {
            return false;
        }
        if ctx.should_stop().is_some() {
            return false;
        }
    }
    true
}

/// The shortest path from `s` to `g` over checked and unchecked edges (by length), if any.
fn shortest<R: Recorder>(ctx: &Ctx<'_, R>, s: usize, g: usize) -> Option<Vec<usize>> {
    let n = ctx.nodes().len();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    // Lengths are finite and non-negative, and such floats order as their bits: a min-heap on
    // (length, node) with no float wrapper.
    let mut heap = BinaryHeap::new();
    dist[s] = 0.0;
    heap.push(Reverse((0f64.to_bits(), s)));
    while let Some(Reverse((bits, u))) = heap.pop() {
        let d = f64::from_bits(bits);
        if u == g {
            let mut path = vec![g];
            while let Some(&p) = path.last().map(|&x| &prev[x]) {
                if p == usize::MAX {
                    break;
                }
                path.push(p);
            }
            path.reverse();
            return Some(path);
        }
        if d > dist[u] {
            continue;
        }
        for &(v, w) in ctx.neighbours(u).iter().chain(ctx.unchecked_neighbours(u)) {
            let nd = d + w;
            if nd < dist[v] {
                dist[v] = nd;
                prev[v] = u;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    None
}
