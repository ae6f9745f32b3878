//! Region-adaptive PRM: Basic-PRM until the live analysis says learning has decayed or coverage
//! has stopped growing, then a share of its samples near the nodes the analysis finds hard
//! (visibility V_g below 1/3, the seed's low band of Figs 41/43), and, with `thin`, fewer of its
//! uniform samples where the analysis finds the space easy (a draw whose nearest node has V_g of
//! at least 2/3 is dropped unchecked with that probability): the dissertation's proposal to
//! "spatially adapt planning based on the complexity of the regions" (VIII.C.4), both halves.

use super::roadmap::{Candidate, Connect, ATTEMPTS, COMPONENTS, D, K};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_problems::cspace::gaussian;
use planscope_schemas::sink::LiveView;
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
const THIN: ParamSpec = ParamSpec {
    name: "thin",
    default: 0.0,
    min: 0.0,
    max: 1.0,
    integer: false,
    help: "once adapting, the probability that a uniform draw nearest a high-visibility node is dropped unchecked (0: none; EXPERIMENTS.md's runs are at 0)",
};
/// Draws in a row a thinned sample may drop before one is kept whatever its region, so a
/// roadmap whose every node is easy still samples.
const THIN_TRIES: usize = 8;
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
    thin: f64,
    stall: u64,
}

impl AdaptivePrm {
    /// The live view, once the run has reached the point of adapting.
    fn adapting<R: Recorder>(&self, ctx: &Ctx<'_, R>) -> Option<LiveView> {
        let view = ctx.view()?;
        let decayed = view.stage == Some(Stage::LearningDecay);
        let stalled = self.stall > 0
            && view.coverage_regions.is_some()
            && view.coverage_flat_bins >= self.stall;
        (decayed || stalled).then_some(view)
    }

    /// A node to sample near, if the run has reached the point of adapting and the dice say
    /// this sample is one of the share.
    fn hard_node<R: Recorder>(&self, ctx: &mut Ctx<'_, R>) -> Option<usize> {
        let view = self.adapting(ctx)?;
        if view.low_visibility.is_empty() {
            return None;
        }
        if !ctx.rng.random_bool(self.share) {
            return None;
        }
        let i = ctx.rng.random_range(0..view.low_visibility.len());
        Some(view.low_visibility[i] as usize)
    }

    /// A uniform draw, thinned where the space is easy once adapting.
    fn uniform<R: Recorder>(&self, ctx: &mut Ctx<'_, R>) -> Vec<f64> {
        let easy = match self.adapting(ctx) {
            Some(v) if self.thin > 0.0 && !v.high_visibility.is_empty() => v.high_visibility,
            _ => return ctx.problem.sample(&mut ctx.rng),
        };
        for _ in 1..THIN_TRIES {
            let q = ctx.problem.sample(&mut ctx.rng);
            let near_easy = ctx
                .k_nearest(&q, 1, |_| false)
                .first()
                .is_some_and(|&(n, _)| easy.binary_search(&(n as u64)).is_ok());
            if !(near_easy && ctx.rng.random_bool(self.thin)) {
                return q;
            }
        }
        ctx.problem.sample(&mut ctx.rng)
    }

    fn candidate<R: Recorder>(&self, ctx: &mut Ctx<'_, R>) -> Option<Candidate> {
        let (q, purpose) = match self.hard_node(ctx) {
            Some(n) => {
                let dist = (gaussian(&mut ctx.rng) * self.d).abs();
                let q = ctx.random_near(n, dist);
                (q, HARD_REGION)
            }
            None => (self.uniform(ctx), "node"),
        };
        let (id, ok) = ctx.sample(&q, purpose);
        ok.then_some((q, id))
    }
}

impl Planner for AdaptivePrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "adaptive-prm",
        about: "region-adaptive: Basic-PRM, then a share of samples near low-visibility nodes (and, with thin, fewer uniform ones near high-visibility nodes) once learning decays or coverage stalls (live analysis)",
        params: &[K, COMPONENTS, ATTEMPTS, D, SHARE, THIN, STALL],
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
            thin: p.get("thin")?,
            stall: p.int("stall")? as u64,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        let me = self.clone();
        self.connect.run(ctx, |ctx| me.candidate(ctx))
    }
}
