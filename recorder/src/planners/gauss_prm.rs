//! Gauss-PRM: the valid member of a valid/invalid pair at a Gaussian distance.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_problems::cspace::gaussian;
use planscope_schemas::StopReason;

/// Gaussian sampling PRM.
#[derive(Debug, Clone)]
pub struct GaussPrm {
    connect: Connect,
    d: f64,
}

fn pair<R: Recorder>(ctx: &mut Ctx<'_, R>, d: f64) -> Option<Candidate> {
    let a = ctx.problem.sample(&mut ctx.rng);
    let dist = (gaussian(&mut ctx.rng) * d).abs();
    let b = ctx.problem.cspace.random_near(&a, dist, &mut ctx.rng);
    let (ia, va) = ctx.sample(&a, "gauss-pair");
    let (ib, vb) = ctx.sample(&b, "gauss-pair");
    match (va, vb) {
        (true, false) => Some((a, ia)),
        (false, true) => Some((b, ib)),
        _ => None,
    }
}

impl Planner for GaussPrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "gauss-prm",
        about: "Gaussian sampling: valid member of a valid/invalid pair at distance ~ d",
        params: &[K, COMPONENTS, ATTEMPTS, D],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(GaussPrm {
            connect: Connect::from_params(p)?,
            d: p.get("d")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let d = self.d;
        self.connect.run(ctx, |ctx| pair(ctx, d))
    }
}
