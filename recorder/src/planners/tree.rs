//! Tree planners: each iteration selects a growth site and grows from it; every attempt is a
//! `GrowthAttempt`, every motion an `EdgeAttempt`.
//!
//! Step sizes: `q` is a fraction of the diagonal of the translation bounds, so one value fits
//! problems of any scale (the seed's q = 0.04 on a 600-unit workspace is 24 units).

use super::{Ctx, ParamSpec};
use crate::record::Recorder;
use planscope_schemas::GrowthOutcome;

pub(super) fn diagonal<R: Recorder>(ctx: &Ctx<'_, R>) -> f64 {
    ctx.problem.cspace.translation_diagonal()
}

pub(super) fn root<R: Recorder>(ctx: &mut Ctx<'_, R>, q: &[f64], tree: u32) -> usize {
    let (sid, ok) = ctx.sample(q, "root");
    debug_assert!(ok, "roots are checked when the problem loads");
    ctx.add_node(q.to_vec(), Some(sid), Some(tree), None)
}

/// One RRT extension of `tree` from its node nearest to `target` by at most `step`.
/// Returns the outcome and the new node.
pub(super) fn extend<R: Recorder>(
    ctx: &mut Ctx<'_, R>,
    tree: u32,
    target: &[f64],
    step: f64,
) -> (GrowthOutcome, Option<usize>) {
    let Some((site, d)) = ctx.nearest_in_tree(target, tree) else {
        return (GrowthOutcome::Trapped, None);
    };
    extend_from(ctx, site, d, target, step)
}

pub(super) fn extend_from<R: Recorder>(
    ctx: &mut Ctx<'_, R>,
    site: usize,
    d: f64,
    target: &[f64],
    step: f64,
) -> (GrowthOutcome, Option<usize>) {
    let reach = d <= step;
    let new = if reach {
        target.to_vec()
    } else {
        ctx.problem.interpolate(ctx.node(site), target, step / d)
    };
    let node = ctx.extend_to(site, &new, "extend");
    let outcome = match (node, reach) {
        (Some(_), true) => GrowthOutcome::Reached,
        (Some(_), false) => GrowthOutcome::Advanced,
        (None, _) => GrowthOutcome::Trapped,
    };
    ctx.growth(site, target, outcome, node, step);
    (outcome, node)
}

pub(super) fn random_target<R: Recorder>(ctx: &mut Ctx<'_, R>) -> Vec<f64> {
    let q = ctx.problem.sample(&mut ctx.rng);
    ctx.sample(&q, "rrt-target");
    q
}

/// The expansion step `q` of every tree planner, a fraction of the workspace diagonal.
pub(super) const Q: ParamSpec = ParamSpec {
    name: "q",
    default: 0.05,
    min: 1e-9,
    max: 1.0,
    integer: false,
    help: "expansion step as a fraction of the workspace diagonal",
};
