//! RPP: descend a potential (the distance to the goal, or a workspace navigation function),
//! escape local minima by Brownian motion.

use super::tree::{diagonal, extend_from, root, Q};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_problems::wavefront::Wavefront;
use planscope_problems::Problem;
use planscope_schemas::StopReason;
use rand::RngExt;

/// Randomized path planner.
#[derive(Debug, Clone)]
pub struct Rpp {
    q: f64,
    t: usize,
    walk: usize,
    nf1: usize,
}

impl Planner for Rpp {
    const INFO: PlannerInfo = PlannerInfo {
        name: "rpp",
        about: "randomized path planner: descend the distance-to-goal potential, escape by Brownian motion",
        params: &[
            Q,
            ParamSpec {
                name: "t",
                default: 20.0,
                min: 1.0,
                max: 1e6,
                integer: true,
                help: "escape trials before a Brownian escape",
            },
            ParamSpec {
                name: "walk",
                default: 10.0,
                min: 1.0,
                max: 1e6,
                integer: true,
                help: "steps of a Brownian escape",
            },
            ParamSpec {
                name: "nf1",
                default: 0.0,
                min: 0.0,
                max: 1000.0,
                integer: true,
                help: "potential: 0 the distance to the goal; N the workspace NF1 over N cells along the longest bound",
            },
        ],
        step_param: Some("q"),
        needs_goal: true,
        grows_trees: true,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(Rpp {
            q: p.get("q")?,
            t: p.int("t")?,
            walk: p.int("walk")?,
            nf1: p.int("nf1")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, self.t, self.walk, self.nf1, ctx)
    }
}

/// RPP (seed II.B.2): from the current node, random steps of q that lower the potential
/// (distance to goal). A node where `t` trials in a row find no such step is a local minimum;
/// the planner then selects the node of smallest potential, or a randomly picked ancestor of it
/// when that node is a local minimum too, and escapes from there by a Brownian motion of `walk`
/// random valid steps. A trial whose target does not lower the potential is discarded before any
/// local-planner call, so it is not logged as a growth attempt (it is no attempt to grow).
/// What RPP descends: the distance to the goal, or the mean NF1 value of the robot's control
/// points (Barraquand and Latombe's own potential).
enum Potential {
    Distance,
    Nf1(Wavefront),
}

impl Potential {
    fn at(&self, problem: &Problem, q: &[f64], goal: &[f64]) -> f64 {
        match self {
            Potential::Distance => problem.distance(q, goal),
            Potential::Nf1(w) => w.potential(problem, q),
        }
    }
}

fn grow<R: Recorder>(
    q: f64,
    t: usize,
    walk: usize,
    nf1: usize,
    ctx: &mut Ctx<'_, R>,
) -> StopReason {
    let step = q * diagonal(ctx);
    let start = ctx.problem.start.clone().unwrap_or_default();
    let goal = ctx.problem.goal.clone().unwrap_or_default();
    let potential = match nf1 {
        0 => Potential::Distance,
        n => Potential::Nf1(Wavefront::new(ctx.problem, &goal, n)),
    };
    let mut tree = Descent::default();
    let mut cur = root(ctx, &start, 0);
    tree.add(cur, None, potential.at(ctx.problem, &start, &goal));
    let mut fails = 0;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        if fails < t {
            let here = ctx.node(cur).to_vec();
            let pot = tree.potential(cur);
            let to_goal = ctx.problem.distance(&here, &goal);
            let d = step.min(to_goal);
            let target = if ctx.rng.random::<f64>() < 0.1 || d < step {
                ctx.problem
                    .interpolate(&here, &goal, (d / to_goal.max(f64::MIN_POSITIVE)).min(1.0))
            } else {
                ctx.problem.cspace.random_near(&here, d, &mut ctx.rng)
            };
            if potential.at(ctx.problem, &target, &goal) >= pot {
                fails += 1;
                continue;
            }
            match extend_from(ctx, cur, d, &target, d) {
                (_, Some(n)) => {
                    tree.add(n, Some(cur), potential.at(ctx.problem, ctx.node(n), &goal));
                    cur = n;
                    fails = 0;
                }
                _ => fails += 1,
            }
        } else {
            tree.minimum[cur] = true;
            cur = tree.select(&mut ctx.rng);
            for _ in 0..walk {
                if ctx.at_node_cap() {
                    break;
                }
                let here = ctx.node(cur).to_vec();
                let target = ctx.problem.cspace.random_near(&here, step, &mut ctx.rng);
                if let (_, Some(n)) = extend_from(ctx, cur, step, &target, step) {
                    tree.add(n, Some(cur), potential.at(ctx.problem, ctx.node(n), &goal));
                    cur = n;
                }
            }
            fails = 0;
        }
    }
}

/// RPP's tree: each node's potential, parent and whether it is a known local minimum.
#[derive(Debug, Default)]
struct Descent {
    potential: Vec<f64>,
    parent: Vec<Option<usize>>,
    minimum: Vec<bool>,
    best: Option<usize>,
}

impl Descent {
    fn add(&mut self, node: usize, parent: Option<usize>, potential: f64) {
        if self.potential.len() <= node {
            self.potential.resize(node + 1, f64::INFINITY);
            self.parent.resize(node + 1, None);
            self.minimum.resize(node + 1, false);
        }
        self.potential[node] = potential;
        self.parent[node] = parent;
        if self.best.is_none_or(|b| potential < self.potential[b]) {
            self.best = Some(node);
        }
    }

    fn potential(&self, node: usize) -> f64 {
        self.potential[node]
    }

    /// The node of smallest potential, or when it is a local minimum one of its ancestors
    /// (itself excluded unless it is the root), picked uniformly.
    fn select(&self, rng: &mut impl rand::Rng) -> usize {
        let best = self.best.unwrap_or(0);
        if !self.minimum[best] {
            return best;
        }
        let mut ancestors = Vec::new();
        let mut x = self.parent[best];
        while let Some(p) = x {
            ancestors.push(p);
            x = self.parent[p];
        }
        if ancestors.is_empty() {
            return best;
        }
        ancestors[rng.random_range(0..ancestors.len())]
    }
}
