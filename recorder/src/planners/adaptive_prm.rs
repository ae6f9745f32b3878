//! Region-adaptive PRM: Basic-PRM until the live analysis says learning has decayed or coverage
//! has stopped growing, then a share of its samples near the nodes the analysis finds hard
//! (visibility V_g below 1/3, the seed's low band of Figs 41/43): the dissertation's proposal
//! to "spatially adapt planning based on the complexity of the regions" (VIII.C.4).

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_problems::cspace::gaussian;
use planscope_schemas::{Stage, StopReason};
use rand::RngExt;

/// The purpose of the samples drawn near a low-visibility node.
pub const HARD_REGION: &str = "hard-region";

const SHARE: ParamSpec = ParamSpec {
    name: "share",
    default: 0.5,
    min: 0.0,
    max: 1.0,
    integer: false,
    help: "once adapting, the share of samples drawn near low-visibility nodes",
};
const STALL: ParamSpec = ParamSpec {
    name: "stall",
    default: 5.0,
    min: 0.0,
    max: 1e6,
    integer: true,
    help:
        "also adapt after this many bins without a new coverage region (0: only at learning decay)",
};

/// Region-adaptive PRM.
#[derive(Debug, Clone)]
pub struct AdaptivePrm {
    connect: Connect,
    d: f64,
    share: f64,
    stall: u64,
}

impl AdaptivePrm {
    /// A node to sample near, if the run has reached the point of adapting and the dice say
    /// this sample is one of the share.
    fn hard_node<R: Recorder>(&self, ctx: &mut Ctx<'_, R>) -> Option<usize> {
        let view = ctx.view()?;
        let decayed = view.stage == Some(Stage::LearningDecay);
        let stalled = self.stall > 0
            && view.coverage_regions.is_some()
            && view.coverage_flat_bins >= self.stall;
        if !(decayed || stalled) || view.low_visibility.is_empty() {
            return None;
        }
        if !ctx.rng.random_bool(self.share) {
            return None;
        }
        let i = ctx.rng.random_range(0..view.low_visibility.len());
        Some(view.low_visibility[i] as usize)
    }

    fn candidate<R: Recorder>(&self, ctx: &mut Ctx<'_, R>) -> Option<Candidate> {
        let (q, purpose) = match self.hard_node(ctx) {
            Some(n) => {
                let dist = (gaussian(&mut ctx.rng) * self.d).abs();
                let q = ctx.random_near(n, dist);
                (q, HARD_REGION)
            }
            None => (ctx.problem.sample(&mut ctx.rng), "node"),
        };
        let (id, ok) = ctx.sample(&q, purpose);
        ok.then_some((q, id))
    }
}

impl Planner for AdaptivePrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "adaptive-prm",
        about: "region-adaptive: Basic-PRM, then a share of samples near low-visibility nodes once learning decays or coverage stalls (live analysis)",
        params: &[K, COMPONENTS, ATTEMPTS, D, SHARE, STALL],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        uses_live: true,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(AdaptivePrm {
            connect: Connect::from_params(p)?,
            d: p.get("d")?,
            share: p.get("share")?,
            stall: p.int("stall")? as u64,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let me = self.clone();
        self.connect.run(ctx, |ctx| me.candidate(ctx))
    }
}
