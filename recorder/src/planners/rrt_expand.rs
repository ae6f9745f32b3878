//! RRT-Expand: one tree from the start, one step towards each random target.

use super::tree::{diagonal, extend, random_target, root, Q};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;
use rand::RngExt;

/// RRT from the start.
#[derive(Debug, Clone)]
pub struct RrtExpand {
    q: f64,
    goal_bias: f64,
}

impl Planner for RrtExpand {
    const INFO: PlannerInfo = PlannerInfo {
        name: "rrt-expand",
        about: "RRT from the start, one step of q towards each random target",
        params: &[
            Q,
            ParamSpec {
                name: "goal_bias",
                default: 0.0,
                min: 0.0,
                max: 1.0,
                integer: false,
                help: "probability of growing towards the goal (the seed's RRT-Expand has none)",
            },
        ],
        step_param: Some("q"),
        needs_goal: false,
        grows_trees: true,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(RrtExpand {
            q: p.get("q")?,
            goal_bias: p.get("goal_bias")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, self.goal_bias, ctx)
    }
}

/// RRT-Expand: one tree from the start.
fn grow<R: Recorder>(q: f64, goal_bias: f64, ctx: &mut Ctx<'_, R>) -> StopReason {
    let step = q * diagonal(ctx);
    let start = ctx.problem.start.clone().unwrap_or_default();
    root(ctx, &start, 0);
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let target = match ctx.problem.goal.clone() {
            Some(g) if ctx.rng.random::<f64>() < goal_bias => g,
            _ => random_target(ctx),
        };
        extend(ctx, 0, &target, step);
    }
}
