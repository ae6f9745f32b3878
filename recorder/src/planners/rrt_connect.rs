//! RRT-Connect: trees from the start and the goal, taking turns, with connect attempts.

use super::tree::{diagonal, extend, random_target, root, Q};
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::{GrowthOutcome, StopReason};

/// Bidirectional RRT.
#[derive(Debug, Clone)]
pub struct RrtConnect {
    q: f64,
}

impl Planner for RrtConnect {
    const INFO: PlannerInfo = PlannerInfo {
        name: "rrt-connect",
        about: "two RRTs (start, goal), alternating, with connect attempts",
        params: &[Q],
        step_param: Some("q"),
        needs_goal: true,
        grows_trees: true,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(RrtConnect { q: p.get("q")? })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, ctx)
    }
}

/// RRT-Connect: trees from start (0) and goal (1) take turns extending towards a random target;
/// the other tree then connects towards the new node, step after step, until reached or trapped.
fn grow<R: Recorder>(q: f64, ctx: &mut Ctx<'_, R>) -> StopReason {
    let step = q * diagonal(ctx);
    let (start, goal) = (
        ctx.problem.start.clone().unwrap_or_default(),
        ctx.problem.goal.clone().unwrap_or_default(),
    );
    root(ctx, &start, 0);
    root(ctx, &goal, 1);
    let mut a: u32 = 0;
    let mut merged = false;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let target = random_target(ctx);
        if let (GrowthOutcome::Reached | GrowthOutcome::Advanced, Some(n)) =
            extend(ctx, a, &target, step)
        {
            let b = 1 - a;
            let goal_cfg = ctx.nodes[n].clone();
            loop {
                match extend(ctx, b, &goal_cfg, step) {
                    (GrowthOutcome::Advanced, Some(_)) => continue,
                    (GrowthOutcome::Reached, Some(m)) => {
                        // The new node of b sits on n's configuration: join the trees there once.
                        if !merged {
                            merged = ctx.try_edge(m, n, "merge-trees", true);
                        }
                        break;
                    }
                    _ => break,
                }
            }
        }
        a = 1 - a;
    }
}
