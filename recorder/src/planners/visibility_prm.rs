//! Visibility-PRM: only guards and connectors are kept.

use super::params::ParamSpec;
use super::roadmap::ATTEMPTS;
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// Visibility PRM.
#[derive(Debug, Clone)]
pub struct VisibilityPrm {
    attempts: usize,
    max_failures: u64,
}

/// The paper's stop rule: M free samples in a row kept neither as a guard nor as a connector
/// (1/M estimates the share of the free space no guard sees yet).
const MAX_FAILURES: ParamSpec = ParamSpec {
    name: "max_failures",
    default: 1000.0,
    min: 1.0,
    max: 1e9,
    integer: true,
    help: "stop after this many free samples in a row that add no guard or connector (M)",
};

impl Planner for VisibilityPrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "visibility-prm",
        about: "visibility PRM: keep guards (see no node) and connectors (join components)",
        params: &[ATTEMPTS, MAX_FAILURES],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(VisibilityPrm {
            attempts: p.int("attempts")?,
            max_failures: p.int("max_failures")? as u64,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        plan_visibility(self.attempts, self.max_failures, ctx)
    }
}

/// Visibility-PRM (Nissoux, Laumond, Siméon): a free sample is kept when it sees no guard (a new
/// guard) or sees guards of two or more components (a connector, linked to one guard of each);
/// otherwise it is dropped. Only guards are tested for visibility. The run ends, as in the
/// paper, after `max_failures` dropped samples in a row.
fn plan_visibility<R: Recorder>(
    attempts: usize,
    max_failures: u64,
    ctx: &mut Ctx<'_, R>,
) -> StopReason {
    // After another phase's planner (`record --switch-at`), its nodes serve as guards.
    let mut is_guard: Vec<bool> = vec![true; ctx.nodes().len()];
    let mut failures = 0u64;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        for _ in 0..attempts {
            let q = ctx.problem.sample(&mut ctx.rng);
            let (sid, ok) = ctx.sample(&q, "node");
            if !ok {
                continue;
            }
            // Visibility is tested before the candidate is a node, as motions to its
            // configuration; only a kept candidate becomes a node.
            let seen: Vec<usize> = {
                let mut by_comp: Vec<(usize, usize)> = Vec::new();
                let guards = is_guard.iter().filter(|g| **g).count();
                let order = ctx.k_nearest(&q, guards, |i| !is_guard[i]);
                for (g, _) in order {
                    let comp = ctx.component(g);
                    if by_comp.iter().any(|(c, _)| *c == comp) {
                        continue;
                    }
                    let (vis, _) = ctx.try_motion(g, &q, "visibility");
                    if vis {
                        by_comp.push((comp, g));
                    }
                }
                by_comp.into_iter().map(|(_, g)| g).collect()
            };
            if seen.len() == 1 {
                failures += 1;
                if failures >= max_failures {
                    return StopReason::Planner;
                }
                continue;
            }
            failures = 0;
            let v = ctx.add_node(q, Some(sid), None, None);
            is_guard.push(seen.is_empty());
            // A connector's edges are placed through real local-planner calls so that the log
            // holds every edge as an added attempt (the motion was just found free).
            for g in seen {
                ctx.try_edge(g, v, "connector", true);
            }
            break;
        }
    }
}
