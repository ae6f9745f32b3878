//! EST: grow from sites of low density.

use super::tree::{diagonal, extend_from, root, Q};
use super::{Ctx, ParamSpec, Params, Planner, PlannerInfo};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;
use rand::RngExt;
use std::collections::HashMap;

/// Expansive-space tree.
#[derive(Debug, Clone)]
pub struct Est {
    q: f64,
    k: usize,
    density: Density,
}

/// How EST counts a configuration's neighbours.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Density {
    /// Within radius q in the C-space metric, among its `k` nearest (at most `k`).
    Metric,
    /// Every node whose translation lies within q of its translation (Hsu et al.'s w(x), in the
    /// workspace): with rotations in the metric, 6-D neighbourhoods are near-empty everywhere
    /// and the count tells the frontier from the interior only in the workspace.
    Workspace,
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
                help: "neighbours counted for the density (density 0)",
            },
            ParamSpec {
                name: "density",
                default: 0.0,
                min: 0.0,
                max: 1.0,
                integer: true,
                help: "0: neighbours within q in the C-space metric among the k nearest; 1: every node within q in the workspace",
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
            density: if p.int("density")? == 1 {
                Density::Workspace
            } else {
                Density::Metric
            },
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        grow(self.q, self.k, self.density, ctx)
    }
}

/// EST (Hsu, Latombe and Motwani): pick a growth site with probability proportional to
/// 1 / (1 + its neighbours within radius q), draw a random configuration within q of it, and
/// keep it with probability 1 / (1 + its own neighbours within q).
fn grow<R: Recorder>(q: f64, k: usize, density: Density, ctx: &mut Ctx<'_, R>) -> StopReason {
    let radius = q * diagonal(ctx);
    let start = ctx.problem.start.clone().unwrap_or_default();
    root(ctx, &start, 0);
    let mut weight: Vec<f64> = vec![1.0];
    let mut grid = WorkspaceGrid::new(radius, ctx.problem.cspace.translation.len());
    if density == Density::Workspace {
        grid.insert(0, &start);
    }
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
        let dim = ctx.node(site).len() as f64;
        let dist = radius * ctx.rng.random::<f64>().powf(1.0 / dim);
        let target = ctx.random_near(site, dist);
        // Hsu et al.'s filter: a target is kept with probability 1 / (1 + its neighbours within
        // the radius), which pushes growth to the sparse frontier. A dropped target made no local
        // planner call, so it is no growth attempt and is not logged as one.
        let crowd = match density {
            Density::Metric => ctx
                .k_nearest(&target, k, |_| false)
                .iter()
                .filter(|(_, d)| *d <= radius)
                .count(),
            Density::Workspace => {
                let mut n = 0;
                grid.each_within(&target, ctx.nodes(), |_| n += 1);
                n
            }
        };
        if ctx.rng.random::<f64>() * (1.0 + crowd as f64) >= 1.0 {
            continue;
        }
        let d = ctx.problem.distance(ctx.node(site), &target);
        if let (_, Some(n)) = extend_from(ctx, site, d, &target, d.max(f64::MIN_POSITIVE)) {
            let q = ctx.node(n).to_vec();
            let near: Vec<usize> = match density {
                Density::Metric => ctx
                    .k_nearest(&q, k + 1, |i| i == n)
                    .into_iter()
                    .filter(|(_, d)| *d <= radius)
                    .map(|(i, _)| i)
                    .collect(),
                Density::Workspace => {
                    let mut near = Vec::new();
                    grid.each_within(&q, ctx.nodes(), |i| near.push(i));
                    grid.insert(n, &q);
                    near
                }
            };
            weight.push(1.0 / (1.0 + near.len() as f64));
            // Sites near the new node became denser.
            for i in near {
                weight[i] = 1.0 / (1.0 / weight[i] + 1.0);
            }
        }
    }
}

/// Nodes hashed by their translation into cubes of the radius's size, so that the nodes within
/// the radius of a point are among the 27 (9 in the plane) cubes around it.
struct WorkspaceGrid {
    radius: f64,
    dims: usize,
    cells: HashMap<[i64; 3], Vec<usize>>,
}

impl WorkspaceGrid {
    fn new(radius: f64, dims: usize) -> Self {
        WorkspaceGrid {
            radius: radius.max(f64::MIN_POSITIVE),
            dims,
            cells: HashMap::new(),
        }
    }

    fn key(&self, q: &[f64]) -> [i64; 3] {
        let mut k = [0i64; 3];
        for (a, x) in q.iter().take(self.dims).enumerate() {
            k[a] = (x / self.radius).floor() as i64;
        }
        k
    }

    fn insert(&mut self, id: usize, q: &[f64]) {
        let k = self.key(q);
        self.cells.entry(k).or_default().push(id);
    }

    /// Calls `f` with each node whose translation lies within the radius of `q`'s.
    fn each_within(&self, q: &[f64], nodes: &[Vec<f64>], mut f: impl FnMut(usize)) {
        let c = self.key(q);
        let span = |a: usize| if a < self.dims { -1..=1 } else { 0..=0 };
        for dx in span(0) {
            for dy in span(1) {
                for dz in span(2) {
                    let Some(ids) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &i in ids {
                        let d2: f64 = (0..self.dims).map(|a| (nodes[i][a] - q[a]).powi(2)).sum();
                        if d2 <= self.radius * self.radius {
                            f(i);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::WorkspaceGrid;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn the_grid_finds_what_a_scan_finds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for dims in [2, 3] {
            let nodes: Vec<Vec<f64>> = (0..400)
                .map(|_| (0..dims + 1).map(|_| rng.random_range(-3.0..3.0)).collect())
                .collect();
            let mut grid = WorkspaceGrid::new(0.7, dims);
            for (i, q) in nodes.iter().enumerate() {
                grid.insert(i, q);
            }
            for q in nodes.iter().take(50) {
                let mut got = Vec::new();
                grid.each_within(q, &nodes, |i| got.push(i));
                got.sort_unstable();
                let want: Vec<usize> = (0..nodes.len())
                    .filter(|&i| {
                        (0..dims).map(|a| (nodes[i][a] - q[a]).powi(2)).sum::<f64>() <= 0.49
                    })
                    .collect();
                assert_eq!(got, want);
            }
        }
    }
}
