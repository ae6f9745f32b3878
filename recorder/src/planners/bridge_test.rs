//! Bridge test: the valid midpoint of an invalid pair at a Gaussian distance.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_problems::cspace::gaussian;
use planscope_schemas::StopReason;

/// Bridge-test PRM.
#[derive(Debug, Clone)]
pub struct BridgeTest {
    connect: Connect,
    d: f64,
}

fn bridge<R: Recorder>(ctx: &mut Ctx<'_, R>, d: f64) -> Option<Candidate> {
    let a = ctx.problem.sample(&mut ctx.rng);
    if ctx.sample(&a, "bridge-end").1 {
        return None;
    }
    let dist = (gaussian(&mut ctx.rng) * d).abs();
    let b = ctx.problem.cspace.random_near(&a, dist, &mut ctx.rng);
    if ctx.sample(&b, "bridge-end").1 {
        return None;
    }
    let m = ctx.problem.interpolate(&a, &b, 0.5);
    let (id, ok) = ctx.sample(&m, "bridge-mid");
    ok.then_some((m, id))
}

impl Planner for BridgeTest {
    const INFO: PlannerInfo = PlannerInfo {
        name: "bridge-test",
        about: "bridge test: valid midpoint of an invalid pair at distance ~ d",
        params: &[K, COMPONENTS, ATTEMPTS, D],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(BridgeTest {
            connect: Connect::from_params(p)?,
            d: p.get("d")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let d = self.d;
        self.connect.run(ctx, |ctx| bridge(ctx, d))
    }
}
