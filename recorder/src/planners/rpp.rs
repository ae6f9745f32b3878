//! RPP: descend the distance-to-goal potential, escape local minima by Brownian motion.

use super::tree::{diagonal, extend_from, root, Q};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::{GrowthOutcome, StopReason};
use rand::RngExt;

/// Randomized path planner.
#[derive(Debug, Clone)]
pub struct Rpp {
    q: f64,
    t: usize,
    walk: usize,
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
        ],
        step_param: Some("q"),
        needs_goal: true,
        grows_trees: true,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(Rpp {
            q: p.get("q")?,
            t: p.int("t")?,
            walk: p.int("walk")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, self.t, self.walk, ctx)
    }
}

/// RPP: from the current node, random steps of q that lower the potential (distance to goal);
/// after `t` failed trials, a Brownian escape of `walk` random valid steps.
fn grow<R: Recorder>(q: f64, t: usize, walk: usize, ctx: &mut Ctx<'_, R>) -> StopReason {
    let step = q * diagonal(ctx);
    let start = ctx.problem.start.clone().unwrap_or_default();
    let goal = ctx.problem.goal.clone().unwrap_or_default();
    let mut cur = root(ctx, &start, 0);
    let mut fails = 0;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let here = ctx.nodes[cur].clone();
        let pot = ctx.problem.distance(&here, &goal);
        if fails < t {
            let d = step.min(pot);
            let target = if ctx.rng.random::<f64>() < 0.1 || d < step {
                ctx.problem
                    .interpolate(&here, &goal, (d / pot.max(f64::MIN_POSITIVE)).min(1.0))
            } else {
                ctx.problem.cspace.random_near(&here, d, &mut ctx.rng)
            };
            if ctx.problem.distance(&target, &goal) >= pot {
                ctx.growth(cur, &target, GrowthOutcome::Trapped, None, d);
                fails += 1;
                continue;
            }
            match extend_from(ctx, cur, d, &target, d) {
                (_, Some(n)) => {
                    cur = n;
                    fails = 0;
                }
                _ => fails += 1,
            }
        } else {
            for _ in 0..walk {
                let here = ctx.nodes[cur].clone();
                let target = ctx.problem.cspace.random_near(&here, step, &mut ctx.rng);
                if let (_, Some(n)) = extend_from(ctx, cur, step, &target, step) {
                    cur = n;
                }
            }
            fails = 0;
        }
    }
}
