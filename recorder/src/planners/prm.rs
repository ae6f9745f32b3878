//! Roadmap planners: one node per iteration (up to `attempts` tries), connected to its `k`
//! nearest nodes with the straight-line local planner.

use super::{Ctx, Params};
use crate::cspace::gaussian;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// A candidate node: its configuration and the sample it was recorded as.
type Candidate = (Vec<f64>, u64);

/// Records `q` as a sample for `purpose` and returns it if valid.
fn valid<R: Recorder>(ctx: &mut Ctx<R>, q: &[f64], purpose: &'static str) -> (u64, bool) {
    ctx.sample(q, purpose)
}

fn uniform<R: Recorder>(ctx: &mut Ctx<R>) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (id, ok) = valid(ctx, &q, "node");
    ok.then_some((q, id))
}

/// Walks from `q` along a random direction in steps of `d / 10` until validity flips (at most
/// 20 steps); returns the last valid configuration met.
fn obprm<R: Recorder>(ctx: &mut Ctx<R>, d: f64) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (id, ok) = valid(ctx, &q, "obprm-seed");
    let dir = ctx.problem.cspace.random_direction(&mut ctx.rng);
    let step = d / 10.0;
    let mut last_valid = ok.then(|| (q.clone(), id));
    for i in 1..=20 {
        let p = ctx.problem.cspace.step_along(&q, &dir, step * i as f64);
        let (pid, pok) = valid(ctx, &p, "obprm-push");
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

fn gauss<R: Recorder>(ctx: &mut Ctx<R>, d: f64) -> Option<Candidate> {
    let a = ctx.problem.sample(&mut ctx.rng);
    let dist = (gaussian(&mut ctx.rng) * d).abs();
    let b = ctx.problem.cspace.random_near(&a, dist, &mut ctx.rng);
    let (ia, va) = valid(ctx, &a, "gauss-pair");
    let (ib, vb) = valid(ctx, &b, "gauss-pair");
    match (va, vb) {
        (true, false) => Some((a, ia)),
        (false, true) => Some((b, ib)),
        _ => None,
    }
}

fn bridge<R: Recorder>(ctx: &mut Ctx<R>, d: f64) -> Option<Candidate> {
    let a = ctx.problem.sample(&mut ctx.rng);
    if valid(ctx, &a, "bridge-end").1 {
        return None;
    }
    let dist = (gaussian(&mut ctx.rng) * d).abs();
    let b = ctx.problem.cspace.random_near(&a, dist, &mut ctx.rng);
    if valid(ctx, &b, "bridge-end").1 {
        return None;
    }
    let m = ctx.problem.interpolate(&a, &b, 0.5);
    let (id, ok) = valid(ctx, &m, "bridge-mid");
    ok.then_some((m, id))
}

/// Approximate MAPRM: a free configuration (an invalid one pushed out first, as OBPRM does),
/// then clearance ascent: of a few random steps of `d / 10`, move to the one with the largest
/// clearance while clearance grows.
fn maprm<R: Recorder>(ctx: &mut Ctx<R>, d: f64, retractions: usize) -> Option<Candidate> {
    let q = ctx.problem.sample(&mut ctx.rng);
    let (mut id, ok) = valid(ctx, &q, "maprm-seed");
    let mut cur = q.clone();
    if !ok {
        let dir = ctx.problem.cspace.random_direction(&mut ctx.rng);
        let found = (1..=20).find_map(|i| {
            let p = ctx.problem.cspace.step_along(&q, &dir, d / 10.0 * i as f64);
            let (pid, pok) = valid(ctx, &p, "maprm-push");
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
        let (rid, rok) = valid(ctx, &cur, "maprm-retract");
        if !rok {
            return None;
        }
        id = rid;
    }
    Some((cur, id))
}

/// Connects node `v` to its `k` nearest nodes (only other components with `components`).
fn connect<R: Recorder>(ctx: &mut Ctx<R>, v: usize, k: usize, components: bool) {
    let q = ctx.nodes[v].clone();
    let near = ctx.k_nearest(&q, k, |i| i == v);
    for (u, _) in near {
        if components && ctx.uf.find(u) == ctx.uf.find(v) {
            continue;
        }
        ctx.try_edge(v, u, "connect", true);
    }
}

/// The PRM loop shared by the sampling variants.
pub(super) fn run<R: Recorder>(name: &str, p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let (k, attempts, components) = (p.int("k"), p.int("attempts"), p.int("components") == 1);
    let d = p.get("d");
    loop {
        if let Some(r) = ctx.should_stop() {
            return r;
        }
        ctx.iteration += 1;
        let mut made = None;
        for _ in 0..attempts {
            made = match name {
                "obprm" => obprm(ctx, d),
                "gauss-prm" => gauss(ctx, d),
                "bridge-test" => bridge(ctx, d),
                "maprm" => maprm(ctx, d, p.int("retractions")),
                _ => uniform(ctx),
            };
            if made.is_some() {
                break;
            }
        }
        if let Some((q, sample)) = made {
            let v = ctx.add_node(q, Some(sample), None, None);
            connect(ctx, v, k, components);
        }
    }
}

/// Visibility-PRM (Nissoux, Laumond, Siméon): a free sample is kept when it sees no guard (a new
/// guard) or sees guards of two or more components (a connector, linked to one guard of each);
/// otherwise it is dropped. Only guards are tested for visibility.
pub(super) fn run_visibility<R: Recorder>(p: &Params, ctx: &mut Ctx<R>) -> StopReason {
    let attempts = p.int("attempts");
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
