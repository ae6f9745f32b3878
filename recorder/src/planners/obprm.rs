//! OBPRM: samples pushed to the boundary of the obstacles.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// Obstacle-based PRM.
#[derive(Debug, Clone)]
pub struct Obprm {
    connect: Connect,
    d: f64,
}

/// Walks from a random `q` along a random direction in steps of `d / 10` until validity flips
/// (at most 20 steps); returns the last valid configuration met.
fn push<R: Recorder>(ctx: &mut Ctx<'_, R>, d: f64) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (id, ok) = ctx.sample(&q, "obprm-seed");
    let dir = ctx.problem.cspace.random_direction(&mut ctx.rng);
    let step = d / 10.0;
    let mut last_valid = ok.then(|| (q.clone(), id));
    for i in 1..=20 {
        let p = ctx.problem.cspace.step_along(&q, &dir, step * i as f64);
        let (pid, pok) = ctx.sample(&p, "obprm-push");
        match (ok, pok) {
            // Invalid seed: the first valid configuration is just outside the obstacle.
            (false, true) => return Some((p, pid)),
            // Valid seed: stop at the obstacle, keeping the last free configuration.
            (true, false) => return last_valid,
            (true, true) => last_valid = Some((p, pid)),
            (false, false) => {}
        }
    }
    None
}

impl Planner for Obprm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "obprm",
        about: "obstacle-based PRM: samples pushed to the obstacle boundary",
        params: &[K, COMPONENTS, ATTEMPTS, D],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(Obprm {
            connect: Connect::from_params(p)?,
            d: p.get("d")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let d = self.d;
        self.connect.run(ctx, |ctx| push(ctx, d))
    }
}
