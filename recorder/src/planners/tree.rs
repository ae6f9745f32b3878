//! Tree planners: each iteration selects a growth site and grows from it; every attempt is a
//! `GrowthAttempt`, every motion an `EdgeAttempt`.
//!
//! Step sizes: `q` is a fraction of the diagonal of the translation bounds, so one value fits
//! problems of any scale (the seed's q = 0.04 on a 600-unit workspace is 24 units).

use super::{Ctx, Params};
use crate::record::Recorder;
use planscope_schemas::{GrowthOutcome, StopReason};
use rand::RngExt;

fn diagonal<R: Recorder>(ctx: &Ctx<R>) -> f64 {
    ctx.problem
        .cspace
        .translation
        .iter()
        .map(|[lo, hi]| (hi - lo).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn root<R: Recorder>(ctx: &mut Ctx<R>, q: &[f64], tree: u32) -> usize {
    let (sid, ok) = ctx.sample(q, "root");
    debug_assert!(ok, "roots are checked when the problem loads");
    ctx.add_node(q.to_vec(), Some(sid), Some(tree), None)
}

/// One RRT extension of `tree` from its node nearest to `target` by at most `step`.
/// Returns the outcome and the new node.
fn extend<R: Recorder>(
    ctx: &mut Ctx<R>,
    tree: u32,
    target: &[f64],
    step: f64,
) -> (GrowthOutcome, Option<usize>) {
    let tree_of = ctx.tree_of.clone();
    let Some((site, d)) = ctx
        .k_nearest(target, 1, |i| tree_of[i] != Some(tree))
        .into_iter()
        .next()
    else {
        return (GrowthOutcome::Trapped, None);
    };
    extend_from(ctx, site, d, target, step)
}

fn extend_from<R: Recorder>(
    ctx: &mut Ctx<R>,
    site: usize,
    d: f64,
    target: &[f64],
    step: f64,
) -> (GrowthOutcome, Option<usize>) {
    let reach = d <= step;
    let new = if reach {
        target.to_vec()
    } else {
        ctx.problem.interpolate(&ctx.nodes[site], target, step / d)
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

fn random_target<R: Recorder>(ctx: &mut Ctx<R>) -> Vec<f64> {
    let q = ctx.problem.sample(&mut ctx.rng);
    ctx.sample(&q, "rrt-target");
    q
}

/// RRT-Expand: one tree from the start.
pub(super) fn rrt_expand<R: Recorder>(p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let step = p.get("q") * diagonal(ctx);
    let start = ctx.problem.start.clone().unwrap_or_default();
    root(ctx, &start, 0);
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let target = match ctx.problem.goal.clone() {
            Some(g) if ctx.rng.random::<f64>() < p.get("goal_bias") => g,
            _ => random_target(ctx),
        };
        extend(ctx, 0, &target, step);
    }
}

/// RRT-Connect: trees from start (0) and goal (1) take turns extending towards a random target;
/// the other tree then connects towards the new node, step after step, until reached or trapped.
pub(super) fn rrt_connect<R: Recorder>(p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let step = p.get("q") * diagonal(ctx);
    let (start, goal) = (
        ctx.problem.start.clone().unwrap_or_default(),
        ctx.problem.goal.clone().unwrap_or_default(),
    );
    root(ctx, &start, 0);
    root(ctx, &goal, 1);
    let mut a: u32 = 0;
    let mut merged = false;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let target = random_target(ctx);
        if let (GrowthOutcome::Reached | GrowthOutcome::Advanced, Some(n)) =
            extend(ctx, a, &target, step)
        {
            let b = 1 - a;
            let goal_cfg = ctx.nodes[n].clone();
            loop {
                match extend(ctx, b, &goal_cfg, step) {
                    (GrowthOutcome::Advanced, Some(_)) => continue,
                    (GrowthOutcome::Reached, Some(m)) => {
                        // The new node of b sits on n's configuration: join the trees there once.
                        if !merged {
                            merged = ctx.try_edge(m, n, "merge-trees", true);
                        }
                        break;
                    }
                    _ => break,
                }
            }
        }
        a = 1 - a;
    }
}

/// EST: pick a growth site with probability proportional to 1 / (1 + neighbours within radius
/// q among its `k` nearest), then try a random configuration within q of it.
pub(super) fn est<R: Recorder>(p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let radius = p.get("q") * diagonal(ctx);
    let k = p.int("k");
    let start = ctx.problem.start.clone().unwrap_or_default();
    root(ctx, &start, 0);
    let mut weight: Vec<f64> = vec![1.0];
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let total: f64 = weight.iter().sum();
        let mut pick = ctx.rng.random::<f64>() * total;
        let mut site = weight.len() - 1;
        for (i, w) in weight.iter().enumerate() {
            if pick < *w {
                site = i;
                break;
            }
            pick -= w;
        }
        let dist = radius * ctx.rng.random::<f64>();
        let target = ctx
            .problem
            .cspace
            .random_near(&ctx.nodes[site].clone(), dist, &mut ctx.rng);
        let d = ctx.problem.distance(&ctx.nodes[site], &target);
        if let (_, Some(n)) = extend_from(ctx, site, d, &target, d.max(f64::MIN_POSITIVE)) {
            let q = ctx.nodes[n].clone();
            let near = ctx.k_nearest(&q, k + 1, |i| i == n);
            let dense = near.iter().filter(|(_, d)| *d <= radius).count();
            weight.push(1.0 / (1.0 + dense as f64));
            // Sites near the new node became denser.
            for (i, d) in near {
                if d <= radius {
                    weight[i] = 1.0 / (1.0 / weight[i] + 1.0);
                }
            }
        }
    }
}

/// RPP: from the current node, random steps of q that lower the potential (distance to goal);
/// after `t` failed trials, a Brownian escape of `walk` random valid steps.
pub(super) fn rpp<R: Recorder>(p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let step = p.get("q") * diagonal(ctx);
    let (t, walk) = (p.int("t"), p.int("walk"));
    let start = ctx.problem.start.clone().unwrap_or_default();
    let goal = ctx.problem.goal.clone().unwrap_or_default();
    let mut cur = root(ctx, &start, 0);
    let mut fails = 0;
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let here = ctx.nodes[cur].clone();
        let pot = ctx.problem.distance(&here, &goal);
        if fails < t {
            let d = step.min(pot);
            let target = if ctx.rng.random::<f64>() < 0.1 || d < step {
                ctx.problem
                    .interpolate(&here, &goal, (d / pot.max(f64::MIN_POSITIVE)).min(1.0))
            } else {
                ctx.problem.cspace.random_near(&here, d, &mut ctx.rng)
            };
            if ctx.problem.distance(&target, &goal) >= pot {
                ctx.growth(cur, &target, GrowthOutcome::Trapped, None, d);
                fails += 1;
                continue;
            }
            match extend_from(ctx, cur, d, &target, d) {
                (_, Some(n)) => {
                    cur = n;
                    fails = 0;
                }
                _ => fails += 1,
            }
        } else {
            for _ in 0..walk {
                let here = ctx.nodes[cur].clone();
                let target = ctx.problem.cspace.random_near(&here, step, &mut ctx.rng);
                if let (_, Some(n)) = extend_from(ctx, cur, step, &target, step) {
                    cur = n;
                }
            }
            fails = 0;
        }
    }
}
