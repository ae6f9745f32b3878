//! Sweep throughput (`--jobs 2` against `--jobs 1`, alternating rounds) and the cost of
//! `compare` over many logs against re-analyzing them one by one on one core.

use super::{median, time};
use crate::cmd::sweep::execute;
use planscope_analyzer::compare::{self, Tables};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::{analyze_on, Reading};
use planscope_recorder::sweep::Manifest;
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
    /// Nodes per run of the benchmark sweep.
    #[arg(long, default_value_t = 2000)]
    nodes: u64,
    /// Logs for the compare benchmark (0: skip it).
    #[arg(long, default_value_t = 100)]
    logs: usize,
    /// Nodes per log for the compare benchmark.
    #[arg(long, default_value_t = 3000)]
    log_nodes: u64,
}

fn manifest(dir: &std::path::Path, runs: usize, nodes: u64) -> anyhow::Result<Manifest> {
    let p = dir.join("bench.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"bench\"\nseeds = {runs}\n[stop]\nnodes = {nodes}\n[[group]]\n\
             problems = [\"rigid-walls\"]\nplanners = [\"basic-prm\"]\n"
        ),
    )?;
    Ok(Manifest::load(&p)?)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let stop = Arc::new(AtomicBool::new(false));
    let m = manifest(dir.path(), a.runs, a.nodes)?;
    println!(
        "## Sweep throughput ({} runs of basic-prm on rigid-walls, {} nodes; median of {} rounds per side, alternating; {cores} cores)\n",
        a.runs, a.nodes, a.rounds
    );
    let (mut one, mut two) = (Vec::new(), Vec::new());
    for round in 0..a.rounds.max(1) {
        for side in 0..2 {
            let jobs = if (round + side) % 2 == 0 { 1 } else { 2 };
            let out = dir.path().join(format!("r{round}j{jobs}"));
            std::fs::create_dir_all(&out)?;
            let (t, (_, failed)) = time(|| execute(&m, &m.runs, &out, jobs, &stop, false));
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
    println!("| --jobs 1 s | --jobs 2 s | throughput ratio |");
    println!("|---|---|---|");
    println!(
        "| {:.2} | {:.2} | {:.2}x |\n",
        t1.as_secs_f64(),
        t2.as_secs_f64(),
        t1.as_secs_f64() / t2.as_secs_f64()
    );

    if a.logs == 0 {
        return Ok(());
    }
    let m = manifest(dir.path(), a.logs, a.log_nodes)?;
    let logs_dir = dir.path().join("logs");
    std::fs::create_dir_all(&logs_dir)?;
    let (tr, (_, failed)) = time(|| execute(&m, &m.runs, &logs_dir, cores, &stop, false));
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
            .all(|l| analyze_on(l, &cfg, &mut (), Reading::Inline).is_ok())
    });
    anyhow::ensure!(ok, "a benchmark log did not analyze");
    // What `planscope analyze` does per log: a reading thread beside the fold.
    let (threaded, _) = time(|| compare::analyze_all(&logs, &cfg, 1, &|_| {}));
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
    println!("| one by one, 1 thread s | one by one, reader thread s | compare --jobs {cores} s | target (1 thread / cores) s | compare / target |");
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
