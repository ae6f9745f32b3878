//! Basic-PRM: configurations drawn uniformly, the valid ones kept as nodes.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, K};
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// Uniform sampling PRM.
#[derive(Debug, Clone)]
pub struct BasicPrm {
    connect: Connect,
}

/// A uniform sample, kept when valid (shared with Visibility-PRM's candidates).
pub(super) fn uniform<R: Recorder>(ctx: &mut Ctx<'_, R>) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (id, ok) = ctx.sample(&q, "node");
    ok.then_some((q, id))
}

impl Planner for BasicPrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "basic-prm",
        about: "uniform sampling PRM",
        params: &[K, COMPONENTS, ATTEMPTS],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(BasicPrm {
            connect: Connect::from_params(p)?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        self.connect.run(ctx, uniform)
    }
}
