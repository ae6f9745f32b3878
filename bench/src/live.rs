//! The live analysis' cost (`record --live` / `--stop-at`): the same planner, seed and problem
//! run with a recorder that builds every event and drops it, and with the same recorder behind
//! the analyzer's folds fed live (p = 0, on their own thread), alternately; the planner thread's
//! CPU time compared (it copies and hands over the events; the folds run beside it).

use super::median;
use planscope_analyzer::config::Config;
use planscope_analyzer::live::LiveAnalysis;
use planscope_recorder::record::Tee;
use planscope_recorder::session;
use planscope_schemas::Clock;

use super::record::Discard;

#[derive(clap::Args)]
pub struct Args {
    /// Runs per side.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Nodes per run.
    #[arg(long, default_value_t = 3000)]
    nodes: u64,
}

/// `planscope record` as a child process: (whole-process CPU s, wall s).
fn child(exe: &std::path::Path, args: &[&str]) -> anyhow::Result<(f64, f64)> {
    let before = super::children_cpu();
    let t = std::time::Instant::now();
    let out = std::process::Command::new(exe).args(args).output()?;
    let wall = t.elapsed().as_secs_f64();
    if !out.status.success() {
        anyhow::bail!(
            "planscope {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok((super::children_cpu() - before, wall))
}

/// The shipped binary's `record`, `record --live` and `record --stop-at learning-decay`, as a
/// user runs them: whole-process CPU and wall time, alternating, medians.
fn whole_process(a: &Args) -> anyhow::Result<()> {
    let exe = std::env::current_exe()?.with_file_name("planscope");
    if !exe.exists() {
        println!(
            "(no {} beside planscope-bench: build it with cargo build --release)\n",
            exe.display()
        );
        return Ok(());
    }
    let dir = tempfile::tempdir()?;
    let log = dir.path().join("o.mcap");
    let log = log.to_str().unwrap_or("o.mcap");
    let nodes = a.nodes.to_string();
    let base = [
        "record",
        "--problem",
        "rigid-maze",
        "--planner",
        "basic-prm",
        "--nodes",
        &nodes,
        "-o",
        log,
    ];
    let sides: [(&str, &[&str]); 3] = [
        ("record", &[]),
        ("record --live", &["--live"]),
        (
            "record --stop-at learning-decay (window 200 bins: no crossing before the node cap)",
            &["--stop-at", "learning-decay", "--set", "global.window=200"],
        ),
    ];
    let mut cpu = vec![vec![]; 3];
    let mut wall = vec![vec![]; 3];
    for round in 0..a.runs.max(1) {
        for k in 0..3 {
            let i = (round + k) % 3;
            let mut args: Vec<&str> = base.to_vec();
            args.extend_from_slice(sides[i].1);
            let (c, w) = child(&exe, &args)?;
            cpu[i].push(c);
            wall[i].push(w);
        }
    }
    let med = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!("## `planscope record` with the live analysis, whole process (Basic-PRM rigid-maze, {} nodes, medians of {} alternating runs)\n", a.nodes, a.runs);
    println!("| command | CPU s | / record | wall s | / record |");
    println!("|---|---|---|---|---|");
    let (c0, w0) = (med(cpu[0].clone()), med(wall[0].clone()));
    for i in 0..3 {
        let (c, w) = (med(cpu[i].clone()), med(wall[i].clone()));
        println!(
            "| {} | {c:.3} | {:.2} | {w:.3} | {:.2} |",
            sides[i].0,
            c / c0,
            w / w0
        );
    }
    println!();
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    whole_process(&a)?;
    let sets: Vec<String> = std::env::var("LIVE_SETS")
        .map(|s| s.split_whitespace().map(String::from).collect())
        .unwrap_or_default();
    let config = Config::load(
        None,
        &[vec!["node.expansion_probability=0".to_string()], sets].concat(),
    )?;
    println!(
        "## Live analysis overhead (p = 0, {} nodes, median of {} runs per side, alternating)\n",
        a.nodes, a.runs
    );
    println!("| planner | problem | CPU without s | CPU with live folds s | overhead (median) | overhead (min) |");
    println!("|---|---|---|---|---|---|");
    for (planner, problem) in [("basic-prm", "rigid-maze"), ("rrt-connect", "rigid-walls")] {
        let (p, info, params, cfg) = super::setup(planner, problem, a.nodes)?;
        let start = session::run_start(&p, info, &params, cfg.seed, Clock::Wall)?;
        let config = config.for_run(&start);
        let (mut without, mut with) = (Vec::new(), Vec::new());
        for round in 0..a.runs.max(1) {
            for side in 0..2 {
                let cpu = cpu_time::ThreadTime::now();
                if (round + side) % 2 == 0 {
                    session::run(info, &params, &p, &cfg, Discard(0))?;
                    without.push(cpu.elapsed());
                } else {
                    let live = LiveAnalysis::new(&start, None, &config, None, false)?;
                    let mut tee = Tee(Discard(0), live);
                    session::run(info, &params, &p, &cfg, &mut tee)?;
                    // Waiting for the analysis thread to drain costs this thread no CPU.
                    let _ = tee.1.finish();
                    with.push(cpu.elapsed());
                }
            }
        }
        let pct = |a: f64, b: f64| 100.0 * (b / a - 1.0);
        let (w0, w1) = (median(without.clone()), median(with.clone()));
        let min0 = without.iter().min().copied().unwrap_or_default();
        let min1 = with.iter().min().copied().unwrap_or_default();
        println!(
            "| {planner} | {problem} | {:.3} | {:.3} | {:+.1} % | {:+.1} % |",
            w0.as_secs_f64(),
            w1.as_secs_f64(),
            pct(w0.as_secs_f64(), w1.as_secs_f64()),
            pct(min0.as_secs_f64(), min1.as_secs_f64())
        );
    }
    Ok(())
}
