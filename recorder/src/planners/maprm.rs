//! MAPRM (approximate): samples retracted towards the medial axis, to locally maximal clearance.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// Approximate medial-axis PRM.
#[derive(Debug, Clone)]
pub struct Maprm {
    connect: Connect,
    d: f64,
    retractions: usize,
}

/// Approximate MAPRM: a free configuration (an invalid one pushed out first, as OBPRM does),
/// then clearance ascent: of a few random steps of `d / 10`, move to the one with the largest
/// clearance while clearance grows.
fn retract<R: Recorder>(ctx: &mut Ctx<'_, R>, d: f64, retractions: usize) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (mut id, ok) = ctx.sample(&q, "maprm-seed");
    let mut cur = q.clone();
    if !ok {
        let dir = ctx.problem.cspace.random_direction(&mut ctx.rng);
        let found = (1..=20).find_map(|i| {
            let p = ctx.problem.cspace.step_along(&q, &dir, d / 10.0 * i as f64);
            let (pid, pok) = ctx.sample(&p, "maprm-push");
            pok.then_some((p, pid))
        });
        (cur, id) = found?;
    }
    let mut clearance = ctx.problem.clearance(&cur);
    for _ in 0..retractions {
        let mut best: Option<(Vec<f64>, f64)> = None;
        for _ in 0..4 {
            let p = ctx.problem.cspace.random_near(&cur, d / 10.0, &mut ctx.rng);
            if !ctx.problem.is_valid(&p) {
                continue;
            }
            let c = ctx.problem.clearance(&p);
            if c > clearance && best.as_ref().is_none_or(|b| c > b.1) {
                best = Some((p, c));
            }
        }
        match best {
            Some((p, c)) => {
                cur = p;
                clearance = c;
            }
            None => break,
        }
    }
    if cur != q || !ok {
        let (rid, rok) = ctx.sample(&cur, "maprm-retract");
        if !rok {
            return None;
        }
        id = rid;
    }
    Some((cur, id))
}

impl Planner for Maprm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "maprm",
        about: "approximate medial-axis PRM: samples retracted to locally maximal clearance",
        params: &[
            K,
            COMPONENTS,
            ATTEMPTS,
            D,
            ParamSpec {
                name: "retractions",
                default: 20.0,
                min: 1.0,
                max: 1e6,
                integer: true,
                help: "clearance-ascent steps per sample",
            },
        ],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(Maprm {
            connect: Connect::from_params(p)?,
            d: p.get("d")?,
            retractions: p.int("retractions")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let (d, retractions) = (self.d, self.retractions);
        self.connect.run(ctx, |ctx| retract(ctx, d, retractions))
    }
}
