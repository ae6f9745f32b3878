//! RRT-Connect: trees from the start and the goal, taking turns, with connect attempts.

use super::tree::{diagonal, extend, extend_from, random_target, root, Q};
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
        uses_live: false,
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
/// The last step of a connect that reaches ends on the new node itself (the edge that joins the
/// trees, no new node at the same configuration), so trees that have met do not fill with
/// duplicates.
fn grow<R: Recorder>(q: f64, ctx: &mut Ctx<'_, R>) -> StopReason {
    let step = q * diagonal(ctx);
    let (start, goal) = (
        ctx.problem.start.clone().unwrap_or_default(),
        ctx.problem.goal.clone().unwrap_or_default(),
    );
    root(ctx, &start, 0);
    root(ctx, &goal, 1);
    let mut a: u32 = 0;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let target = random_target(ctx);
        if let (GrowthOutcome::Reached | GrowthOutcome::Advanced, Some(n)) =
            extend(ctx, a, &target, step)
        {
            connect(ctx, 1 - a, n, step);
        }
        a = 1 - a;
    }
}

/// Grows tree `b` towards node `n` of the other tree until it reaches `n` (joining the trees
/// with an edge) or is trapped.
fn connect<R: Recorder>(ctx: &mut Ctx<'_, R>, b: u32, n: usize, step: f64) {
    let goal_cfg = ctx.node(n).to_vec();
    let mut known = None;
    loop {
        let Some((site, d)) = known.take().or_else(|| ctx.nearest_in_tree(&goal_cfg, b)) else {
            return;
        };
        if d > step {
            match extend_from(ctx, site, d, &goal_cfg, step) {
                (GrowthOutcome::Advanced, Some(new)) => {
                    // The new node lies (1 - step / d) of the way along the geodesic from the
                    // nearest node to the goal, so it is nearer than every node of the tree
                    // (all at least d away): the next nearest, without a query, whenever the
                    // rounded distance agrees (else the query decides, as before).
                    let dn = ctx.problem.cspace.distance(ctx.node(new), &goal_cfg);
                    known = (dn < d).then_some((new, dn));
                    // The tests' debug builds check the shortcut against the index's answer.
                    debug_assert!(
                        known.is_none() || known == ctx.nearest_in_tree(&goal_cfg, b),
                        "the connect step's new node is the nearest"
                    );
                    continue;
                }
                _ => return,
            }
        }
        // Once the trees have met, a connect that reaches is still tried and logged, but its
        // edge is not added: the two trees stay trees joined by one edge.
        let apart = !ctx.connected(site, n);
        let joined = ctx.try_edge(site, n, "connect", apart);
        let outcome = if joined {
            GrowthOutcome::Reached
        } else {
            GrowthOutcome::Trapped
        };
        ctx.growth(site, &goal_cfg, outcome, None, step);
        return;
    }
}
