//! Collision checks and local-planner calls per second through `Problem` (bounds, forward
//! kinematics, world, containment in closed meshes, self-collision with its bounding-sphere
//! prefilter, check counting), beside bare parry `intersection_test`s of the same shapes at the
//! same poses, computed beforehand: every link against the world, and the link pairs the
//! checker tests for self-collision (without its prefilter). The raw side does no kinematics,
//! interpolation or containment test.

use super::{median, time};
use parry3d_f64::math::Pose;
use parry3d_f64::query;
use planscope_problems::local_planner::LocalPlanner;
use planscope_recorder::Problem;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Configurations checked per problem and round (divided by the robot's link count).
    #[arg(long, default_value_t = 20000)]
    checks: usize,
    /// Motions checked per problem and round (divided by the robot's link count).
    #[arg(long, default_value_t = 500)]
    motions: usize,
    /// Rounds (alternating wrapper and raw); medians are reported.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// OMPL.app resources folder (for Twistycool); skipped when absent.
    #[arg(long, default_value = "../shared/ompl-resources")]
    ompl: PathBuf,
    /// Only these problems (names or files); default: every bundled problem and Twistycool.
    #[arg(long)]
    problem: Vec<String>,
}

/// The same question asked of parry directly: every link against the world's shapes, then (if
/// the problem checks self-collision) every link pair the checker considers, without its
/// bounding-sphere prefilter.
fn raw_collides(p: &Problem, poses: &[Pose]) -> bool {
    let id = Pose::IDENTITY;
    let w = &p.checker.world;
    for (pose, link) in poses.iter().zip(&p.checker.robot.links) {
        let s = link.shape.as_ref();
        if let Some(prims) = &w.primitives {
            if query::intersection_test(pose, s, &id, prims.as_ref())
                .map(|i| i.intersecting)
                .unwrap_or(true)
            {
                return true;
            }
        }
        for m in &w.meshes {
            if query::intersection_test(pose, s, &id, m.shape.as_ref())
                .map(|i| i.intersecting)
                .unwrap_or(true)
            {
                return true;
            }
        }
    }
    if p.checker.self_collision {
        let links = &p.checker.robot.links;
        for i in 0..links.len() {
            for j in i + 2..links.len() {
                let hit = query::intersection_test(
                    &poses[i],
                    links[i].shape.as_ref(),
                    &poses[j],
                    links[j].shape.as_ref(),
                );
                if hit.map(|i| i.intersecting).unwrap_or(true) {
                    return true;
                }
            }
        }
    }
    false
}

/// The configurations the local planner checks on a motion, in its order.
fn motion_configs(p: &Problem, lp: &LocalPlanner, a: &[f64], b: &[f64]) -> Vec<Vec<f64>> {
    let n = lp.segments(p, a, b);
    let mut out = Vec::new();
    let mut queue = std::collections::VecDeque::from([(0usize, n)]);
    while let Some((lo, hi)) = queue.pop_front() {
        if hi - lo < 2 {
            continue;
        }
        let mid = (lo + hi) / 2;
        let mut q = Vec::new();
        p.cspace.interpolate(a, b, mid as f64 / n as f64, &mut q);
        out.push(q);
        queue.push_back((lo, mid));
        queue.push_back((mid, hi));
    }
    out
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut names: Vec<String> = a.problem.clone();
    if names.is_empty() {
        names = planscope_problems::problem::bundled_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        let twisty = a.ompl.join("3D/Twistycool.cfg");
        if twisty.exists() {
            names.push(twisty.display().to_string());
        } else {
            eprintln!("note: {} not found; Twistycool skipped", twisty.display());
        }
    }
    println!("| problem | links | checks/s ours | checks/s raw parry | ours/raw | motions/s ours | motions/s raw | ours/raw | checks/motion |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in &names {
        let p = Problem::open(name)?;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // Long chains cost ~links^2 per raw check: fewer configurations keep the run short.
        let links = p.checker.robot.links.len().max(1);
        let n_checks = (a.checks / links).max(200);
        let n_motions = (a.motions / links).max(20);
        let qs: Vec<Vec<f64>> = (0..n_checks).map(|_| p.sample(&mut rng)).collect();
        let poses: Vec<Vec<Pose>> = qs
            .iter()
            .map(|q| {
                let mut v = Vec::new();
                p.placement(q, &mut v);
                v
            })
            .collect();
        // Motions between valid configurations a tenth of the bounds' diagonal apart.
        let diag = p.cspace.translation_diagonal();
        let valid: Vec<&Vec<f64>> = qs.iter().filter(|q| p.is_valid(q)).collect();
        let lp = p.local_planner;
        let mut pairs = Vec::new();
        // Keep the raw side's precomputed poses under ~4 million.
        let mut budget: usize = 4_000_000;
        for (i, q) in valid.iter().enumerate().take(n_motions) {
            let b = p.cspace.random_near(q, 0.1 * diag, &mut rng);
            let cfgs = motion_configs(&p, &lp, q, &b);
            let cost = cfgs.len() * p.checker.robot.links.len();
            if cost > budget && i > 10 {
                break;
            }
            budget = budget.saturating_sub(cost);
            let mp: Vec<Vec<Pose>> = cfgs
                .iter()
                .map(|c| {
                    let mut v = Vec::new();
                    p.placement(c, &mut v);
                    v
                })
                .collect();
            pairs.push(((*q).clone(), b, mp));
        }
        let (mut ours, mut raw, mut mo, mut mr) = (vec![], vec![], vec![], vec![]);
        let (mut hits_o, mut hits_r) = (0, 0);
        let mut motion_checks = 0;
        for _ in 0..a.rounds.max(1) {
            let (t, h) = time(|| qs.iter().filter(|q| !p.is_valid(q)).count());
            ours.push(t);
            hits_o = h;
            let (t, h) = time(|| poses.iter().filter(|ps| raw_collides(&p, ps)).count());
            raw.push(t);
            hits_r = h;
            let (t, _) = time(|| {
                pairs
                    .iter()
                    .filter(|(x, y, _)| {
                        let m = lp.check(&p, x, y);
                        motion_checks += m.checks;
                        m.success
                    })
                    .count()
            });
            mo.push(t);
            let (t, _) = time(|| {
                pairs
                    .iter()
                    .filter(|(_, _, mp)| mp.iter().all(|ps| !raw_collides(&p, ps)))
                    .count()
            });
            mr.push(t);
        }
        let motion_checks = motion_checks as f64 / a.rounds.max(1) as f64;
        let rate = |n: usize, d: std::time::Duration| n as f64 / d.as_secs_f64().max(1e-12);
        let (co, cr) = (rate(qs.len(), median(ours)), rate(qs.len(), median(raw)));
        let (lo, lr) = (rate(pairs.len(), median(mo)), rate(pairs.len(), median(mr)));
        println!(
            "| {} | {} | {:.0} | {:.0} | {:.2} | {:.0} | {:.0} | {:.2} | {:.1} |",
            p.name,
            p.checker.robot.links.len(),
            co,
            cr,
            co / cr,
            lo,
            lr,
            lo / lr,
            motion_checks / pairs.len().max(1) as f64
        );
        if hits_o != hits_r {
            eprintln!(
                "  {}: {hits_o} invalid by ours vs {hits_r} colliding by the raw world query (bounds, containment and self-collision are ours only)",
                p.name
            );
        }
    }
    Ok(())
}
