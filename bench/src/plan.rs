//! Planners on OMPL.app problems beside OMPL 1.5's, side by side: this side writes the problem
//! as planscope loaded it (triangles in its frame, bounds, start, goal) for the C++ peer
//! `plan` (built by `bench/ompl/build.sh` against Debian's libompl-dev and libfcl-dev), then
//! alternates a planscope run (unrecorded) and an OMPL run per seed. Both use OMPL's default
//! conventions: motions checked every 1 % of the extent, trees grown by at most 0.2 of it.

use super::peers::{self, median, write_triangles};
use super::time;
use anyhow::bail;
use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::Problem;
use planscope_schemas::Clock;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// OMPL.app problem (.cfg), or the name of a heavy problem of `planscope-bench heavy`
    /// (`piano-apartment`, `spiky-forest`), written to a temporary folder.
    #[arg(long)]
    problem: PathBuf,
    /// `rrt-connect` (until solved, against RRTConnect) or `basic-prm` (--nodes with --k
    /// neighbours, against PRM).
    #[arg(long, default_value = "rrt-connect")]
    planner: String,
    /// Seeds (each side's own RNG).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Roadmap nodes (basic-prm).
    #[arg(long, default_value_t = 3000)]
    nodes: u64,
    /// Neighbours (basic-prm).
    #[arg(long, default_value_t = 20)]
    k: u64,
    /// Seconds each side may plan (rrt-connect); a run that has not solved by then counts at
    /// the limit, and the medians say how many did not.
    #[arg(long, default_value_t = 120.0)]
    time_limit: f64,
    /// The OMPL peer built by bench/ompl/build.sh.
    #[arg(long, default_value = "target/ompl-peers/plan")]
    peer: PathBuf,
    /// Times each seed this many times on both sides, alternating, and keeps each side's
    /// median: runs of a few milliseconds are otherwise timed within the VM's noise. The seed
    /// fixes the run, so the repeats do the same work.
    #[arg(long, default_value_t = 1)]
    repeats: u32,
}

fn write_problem(p: &Problem, dir: &Path) -> anyhow::Result<()> {
    write_triangles(
        p.checker.robot.links[0].shape.as_ref(),
        &dir.join("robot.txt"),
    )?;
    write_triangles(
        p.checker.world.meshes[0].shape.as_ref(),
        &dir.join("world.txt"),
    )?;
    let mut b = String::new();
    for [lo, hi] in &p.cspace.translation {
        let _ = writeln!(b, "{lo:?} {hi:?}");
    }
    std::fs::write(dir.join("bounds.txt"), b)?;
    let (Some(s), Some(g)) = (&p.start, &p.goal) else {
        bail!("{}: no start and goal", p.name);
    };
    let line = |q: &[f64]| {
        q.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    std::fs::write(dir.join("ends.txt"), format!("{}\n{}\n", line(s), line(g)))?;
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    let heavy = match a.problem.to_str() {
        Some(name) => super::heavy::write_named(&dir.path().join("heavy"), name)?,
        None => None,
    };
    let path = heavy.unwrap_or_else(|| a.problem.clone());
    let p = Problem::load(&path)?;
    write_problem(&p, dir.path())?;
    let info = planners::planner(&a.planner)?;
    let params = Params::resolve(
        info.name,
        info.params,
        &p,
        &[("k".into(), a.k.to_string())]
            .into_iter()
            .filter(|_| a.planner == "basic-prm")
            .collect::<Vec<_>>(),
    )?;
    let prm = a.planner == "basic-prm";
    let cfg = |seed| RunConfig {
        seed,
        max_nodes: prm.then_some(a.nodes),
        stop_when_solved: !prm,
        max_time: (!prm).then(|| std::time::Duration::from_secs_f64(a.time_limit)),
        // The time limit, not the default iteration cap, ends an unsolved run, as on OMPL's side.
        max_iterations: (!prm).then_some(u64::MAX),
        ..RunConfig::default()
    };
    println!(
        "| seed | planscope s | solved | nodes | checks | OMPL s | solved | states | checks |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut unsolved_ours, mut unsolved_theirs) = (0, 0);
    let limit = a.time_limit.to_string();
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for seed in 1..=a.seeds {
        let c = cfg(seed);
        let peer_planner = if prm { "prm" } else { "rrtconnect" };
        let (sd, n, k) = (seed.to_string(), a.nodes.to_string(), a.k.to_string());
        let args = [
            dir.path().as_os_str(),
            peer_planner.as_ref(),
            sd.as_ref(),
            n.as_ref(),
            k.as_ref(),
            limit.as_ref(),
        ];
        let (mut ds, mut ts) = (Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..a.repeats.max(1) {
            let (d, r) = time(|| super::record(&p, info, &params, &c, Clock::Wall, None));
            ds.push(d.as_secs_f64());
            let text = peers::run(&a.peer, &args)?;
            let t: f64 = text.split_whitespace().next().unwrap_or("0").parse()?;
            ts.push(t);
            last = Some((r?, text));
        }
        let ((end, _), text) = last.expect("at least one repeat");
        let f: Vec<&str> = text.split_whitespace().collect();
        let (d, t) = (median(&mut ds), median(&mut ts));
        ours.push(d);
        theirs.push(t);
        let solved_ours = prm || end.stop_reason == planscope_schemas::StopReason::Solved;
        let solved_theirs = prm || f.get(1) == Some(&"1");
        unsolved_ours += usize::from(!solved_ours);
        unsolved_theirs += usize::from(!solved_theirs);
        let yes = |b: bool| if b { "yes" } else { "no" };
        println!(
            "| {seed} | {d:.4} | {} | {} | {} | {t:.4} | {} | {} | {} |",
            yes(solved_ours),
            end.counts.nodes,
            end.counts.checks,
            yes(solved_theirs),
            f.get(2).unwrap_or(&"?"),
            f.get(3).unwrap_or(&"?")
        );
    }
    let (m, t) = (median(&mut ours), median(&mut theirs));
    println!(
        "\nmedian: planscope {m:.4} s ({unsolved_ours} unsolved at {limit} s), OMPL {t:.4} s ({unsolved_theirs} unsolved), ratio {:.2}",
        m / t,
        limit = a.time_limit
    );
    Ok(())
}
