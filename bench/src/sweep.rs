//! Sweep throughput (`--jobs 2` against `--jobs 1`, alternating rounds) and the cost of
//! `compare` over many logs against re-analyzing them one by one on one core.

use super::{median, time};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::{analyze_on, Reading};
use planscope_schemas::Clock;
use planscope_study::compare::{self, Tables};
use planscope_study::sweep::{execute, Manifest};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    /// Rounds per side of the sweep benchmark.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// Runs in the benchmark sweep.
    #[arg(long, default_value_t = 8)]
    runs: usize,
    /// Nodes per run of the benchmark sweep on rigid-walls (a fifth of it on serial-hook-5).
    #[arg(long, default_value_t = 2000)]
    nodes: u64,
    /// Logs for the compare benchmark (0: skip it).
    #[arg(long, default_value_t = 100)]
    logs: usize,
    /// Nodes per log for the compare benchmark.
    #[arg(long, default_value_t = 3000)]
    log_nodes: u64,
}

fn manifest(
    dir: &std::path::Path,
    problem: &str,
    runs: usize,
    nodes: u64,
) -> anyhow::Result<Manifest> {
    let p = dir.join("bench.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"bench\"\nseeds = {runs}\n[stop]\nnodes = {nodes}\n[[group]]\n\
             problems = [\"{problem}\"]\nplanners = [\"basic-prm\"]\n"
        ),
    )?;
    Ok(Manifest::load(&p)?)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let stop = Arc::new(AtomicBool::new(false));
    println!(
        "## Sweep throughput (Basic-PRM, {} runs per sweep; median of {} rounds per side, alternating; {cores} cores)\n",
        a.runs, a.rounds
    );
    println!("| problem | nodes per run | --jobs 1 s | --jobs 2 s | throughput ratio |");
    println!("|---|---|---|---|---|");
    // Rigid-walls writes many cheap events (the writer thread's worst case); serial-hook-5
    // spends its time in collision checks, as most of a real sweep's runs do.
    for (problem, nodes) in [("rigid-walls", a.nodes), ("serial-hook-5", a.nodes / 5)] {
        let m = manifest(dir.path(), problem, a.runs, nodes)?;
        let (mut one, mut two) = (Vec::new(), Vec::new());
        for round in 0..a.rounds.max(1) {
            for side in 0..2 {
                let jobs = if (round + side) % 2 == 0 { 1 } else { 2 };
                let out = dir.path().join(format!("r{round}j{jobs}"));
                std::fs::create_dir_all(&out)?;
                let (t, (_, failed)) = time(|| execute(&m, &m.runs, &out, jobs, &stop, &|_| {}));
                anyhow::ensure!(failed.is_empty(), "benchmark runs failed: {failed:?}");
                if jobs == 1 {
                    one.push(t)
                } else {
                    two.push(t)
                }
                std::fs::remove_dir_all(&out)?;
            }
        }
        let (t1, t2) = (median(one), median(two));
        println!(
            "| {problem} | {nodes} | {:.2} | {:.2} | {:.2}x |",
            t1.as_secs_f64(),
            t2.as_secs_f64(),
            t1.as_secs_f64() / t2.as_secs_f64()
        );
    }
    println!();
    // The machine's own ceiling: the same planning, unrecorded, once alone and twice at once.
    let (p, info, params, cfg) = super::setup("basic-prm", "serial-hook-5", a.nodes / 5)?;
    let run = || super::record(&p, info, &params, &cfg, Clock::Wall, None).map(|_| ());
    let (mut alone, mut pair) = (Vec::new(), Vec::new());
    for _ in 0..a.rounds.max(1) {
        let (t, r) = time(run);
        r?;
        alone.push(t);
        let (t, r) = time(|| {
            std::thread::scope(|s| {
                let h = s.spawn(|| {
                    let (p2, info2, params2, cfg2) =
                        super::setup("basic-prm", "serial-hook-5", a.nodes / 5)?;
                    super::record(&p2, info2, &params2, &cfg2, Clock::Wall, None)?;
                    anyhow::Ok(())
                });
                let mine = run();
                let theirs = h
                    .join()
                    .map_err(|_| anyhow::anyhow!("benchmark thread panicked"))?;
                mine?;
                theirs
            })
        });
        r?;
        pair.push(t);
    }
    let (ta, tp) = (median(alone), median(pair));
    println!(
        "Machine ceiling: one unrecorded serial-hook-5 run alone {:.2} s, two at once {:.2} s: {:.2}x\n",
        ta.as_secs_f64(),
        tp.as_secs_f64(),
        2.0 * ta.as_secs_f64() / tp.as_secs_f64()
    );

    if a.logs == 0 {
        return Ok(());
    }
    let m = manifest(dir.path(), "rigid-walls", a.logs, a.log_nodes)?;
    let logs_dir = dir.path().join("logs");
    std::fs::create_dir_all(&logs_dir)?;
    let (tr, (_, failed)) = time(|| execute(&m, &m.runs, &logs_dir, cores, &stop, &|_| {}));
    anyhow::ensure!(failed.is_empty(), "benchmark runs failed: {failed:?}");
    let logs = compare::collect_logs(std::slice::from_ref(&logs_dir))?;
    let cfg = Config::default();
    println!(
        "## compare over {} logs of {} nodes (recorded in {:.1} s on {cores} cores)\n",
        logs.len(),
        a.log_nodes,
        tr.as_secs_f64()
    );
    // A single core's time: every log read and folded in one thread, one after the other.
    let (serial, ok) = time(|| {
        logs.iter()
            .all(|l| analyze_on(l, &cfg, &mut (), Reading::Inline, true).is_ok())
    });
    anyhow::ensure!(ok, "a benchmark log did not analyze");
    // What `planscope analyze` does per log: a reading thread beside the fold.
    let (threaded, _) = time(|| {
        logs.iter()
            .all(|l| analyze_on(l, &cfg, &mut (), Reading::Thread, true).is_ok())
    });
    let cmp_dir = dir.path().join("cmp");
    let (whole, n) = time(|| -> anyhow::Result<usize> {
        let (runs, skipped) = compare::analyze_all(&logs, &cfg, cores, &|_| {});
        let t = Tables {
            runs: runs.len(),
            groups: compare::compare(&runs),
            skipped,
        };
        let _ = t.text();
        compare::write(&cmp_dir, &t)?;
        Ok(runs.len())
    });
    let n = n?;
    anyhow::ensure!(n == logs.len(), "only {n} of {} logs compared", logs.len());
    println!("| analyze one by one, 1 thread s | analyze one by one, reader thread s | compare --jobs {cores} s | target (1 thread / cores) s | compare / target |");
    println!("|---|---|---|---|---|");
    let target = serial.as_secs_f64() / cores as f64;
    println!(
        "| {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
        serial.as_secs_f64(),
        threaded.as_secs_f64(),
        whole.as_secs_f64(),
        target,
        whole.as_secs_f64() / target
    );
    Ok(())
}
