//! EST: grow from sites of low density.

use super::tree::{diagonal, extend_from, root, Q};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;
use rand::RngExt;

/// Expansive-space tree.
#[derive(Debug, Clone)]
pub struct Est {
    q: f64,
    k: usize,
}

impl Planner for Est {
    const INFO: PlannerInfo = PlannerInfo {
        name: "est",
        about: "expansive-space tree: grow from sites of low density within radius q",
        params: &[
            Q,
            ParamSpec {
                name: "k",
                default: 5.0,
                min: 1.0,
                max: 1e6,
                integer: true,
                help: "neighbours counted for the density",
            },
        ],
        step_param: Some("q"),
        needs_goal: false,
        grows_trees: true,
        uses_live: false,
    };

    fn from_params(p: &Params) -> Result<Self> {
        Ok(Est {
            q: p.get("q")?,
            k: p.int("k")?,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, self.k, ctx)
    }
}

/// EST (Hsu, Latombe and Motwani): pick a growth site with probability proportional to
/// 1 / (1 + neighbours within radius q among its `k` nearest), draw a random configuration within
/// q of it, and keep it with probability 1 / (1 + its own neighbours within q).
fn grow<R: Recorder>(q: f64, k: usize, ctx: &mut Ctx<'_, R>) -> StopReason {
    let radius = q * diagonal(ctx);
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
        // Uniform in the neighbourhood ball: the distance's density grows as r^(dim - 1).
        let dim = ctx.nodes[site].len() as f64;
        let dist = radius * ctx.rng.random::<f64>().powf(1.0 / dim);
        let target = ctx
            .problem
            .cspace
            .random_near(&ctx.nodes[site].clone(), dist, &mut ctx.rng);
        // Hsu et al.'s filter: a target is kept with probability 1 / (1 + its neighbours within
        // the radius), which pushes growth to the sparse frontier. A dropped target made no local
        // planner call, so it is no growth attempt and is not logged as one.
        let crowd = ctx
            .k_nearest(&target, k, |_| false)
            .iter()
            .filter(|(_, d)| *d <= radius)
            .count();
        if ctx.rng.random::<f64>() * (1.0 + crowd as f64) >= 1.0 {
            continue;
        }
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
