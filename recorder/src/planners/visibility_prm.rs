//! Visibility-PRM: only guards and connectors are kept.

use super::roadmap::ATTEMPTS;
use super::{Ctx, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// Visibility PRM.
#[derive(Debug, Clone)]
pub struct VisibilityPrm {
    attempts: usize,
}

impl Planner for VisibilityPrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "visibility-prm",
        about: "visibility PRM: keep guards (see no node) and connectors (join components)",
        params: &[ATTEMPTS],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(VisibilityPrm {
            attempts: p.int("attempts")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        plan_visibility(self.attempts, ctx)
    }
}

/// Visibility-PRM (Nissoux, Laumond, Siméon): a free sample is kept when it sees no guard (a new
/// guard) or sees guards of two or more components (a connector, linked to one guard of each);
/// otherwise it is dropped. Only guards are tested for visibility.
fn plan_visibility<R: Recorder>(attempts: usize, ctx: &mut Ctx<'_, R>) -> StopReason {
    let mut is_guard: Vec<bool> = Vec::new();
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
                    let comp = ctx.uf.find(g);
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
                continue;
            }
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
