//! Recording overhead: the same planner, seed and problem run with the null recorder and with
//! the MCAP recorder, alternately, `--runs` times each; medians compared, in wall time and in
//! the planner thread's CPU time plus the wait at `finish`. Then nodes per second
//! and log bytes per event for every planner on rigid-maze.

use super::{median, time};
use planscope_recorder::planners::{self, Params, RunConfig, PLANNERS};
use planscope_recorder::record::{Compression, Feedback, McapOptions, Recorder};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, Event};
use std::time::Duration;

/// Wall time and the calling thread's CPU time of `f`. The planner runs on the calling thread
/// and the MCAP writer on its own, so CPU time separates the planner's share of recording from
/// the writer's, and is not inflated when the VM takes the core away.
fn timed<T>(f: impl FnOnce() -> T) -> (Duration, Duration, T) {
    let cpu = cpu_time::ThreadTime::now();
    let (t, out) = time(f);
    (t, cpu.elapsed(), out)
}

/// Builds every event and drops it: the planner-thread share of recording.
pub(crate) struct Discard(pub(crate) u64);

impl Feedback for Discard {}

impl Recorder for Discard {
    fn enabled(&self) -> bool {
        true
    }
    fn record(&mut self, event: Event) {
        self.0 += 1;
        drop(event);
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Runs per side.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Nodes per overhead run.
    #[arg(long, default_value_t = 3000)]
    nodes: u64,
    /// Nodes per run of the per-planner table on rigid-maze.
    #[arg(long, default_value_t = 1000)]
    table_nodes: u64,
    /// Node counts of the scaling table (Basic-PRM on planar-point, logical clock, seed 1):
    /// whole-process CPU per node, recorded.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    per_node: Vec<u64>,
    /// Only the scaling table.
    #[arg(long)]
    per_node_only: bool,
    /// Only the writer table (whole-process CPU of each part of recording).
    #[arg(long)]
    writer_only: bool,
    /// Keep the largest scaling run's log at this path (the million-node log of BENCHMARKS.md:
    /// `--per-node 1000000 --per-node-only --keep big.mcap`).
    #[arg(long)]
    keep: Option<std::path::PathBuf>,
}

/// Recording's whole-process CPU per node as the roadmap grows: witness queries and the writer
/// included, so a cost that grows with the roadmap shows as a growing figure.
fn per_node(a: &Args, dir: &std::path::Path) -> anyhow::Result<()> {
    println!("## Recording CPU per node, Basic-PRM planar-point (logical clock, seed 1, whole process)\n");
    println!(
        "| nodes | CPU s | wall s | CPU us / node | / first row | messages | bytes | peak RSS MB |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut first = None;
    for (i, &n) in a.per_node.iter().enumerate() {
        let (p, info, params, cfg) = super::setup("basic-prm", "planar-point", n)?;
        let log = match &a.keep {
            Some(k) if i + 1 == a.per_node.len() => k.clone(),
            _ => dir.join(format!("per-node-{n}.mcap")),
        };
        let cpu = cpu_time::ProcessTime::now();
        let (t, r) = time(|| super::record(&p, info, &params, &cfg, Clock::Logical, Some(&log)));
        let c = cpu.elapsed().as_secs_f64();
        let s = r?.1.unwrap_or_default();
        let per = 1e6 * c / n as f64;
        let base = *first.get_or_insert(per);
        println!(
            "| {n} | {c:.2} | {:.2} | {per:.1} | {:.2} | {} | {} | {} |",
            t.as_secs_f64(),
            per / base,
            s.messages,
            s.bytes,
            peak_rss_mb()
        );
    }
    println!();
    Ok(())
}

/// Whole-process CPU of recording, part by part: the null recorder, every event built and
/// dropped (the planner thread's share), then the MCAP writer uncompressed, with LZ4 (the
/// default) and with zstd level 1. Sides alternate, medians of `--runs`.
fn writer(a: &Args, dir: &std::path::Path) -> anyhow::Result<()> {
    println!(
        "## Where recording's CPU goes ({} nodes, whole process, median of {} runs per side, alternating)\n",
        a.nodes, a.runs
    );
    const SIDES: [&str; 5] = [
        "null recorder",
        "events built, dropped",
        "MCAP uncompressed",
        "MCAP LZ4 (default)",
        "MCAP zstd 1",
    ];
    println!("| planner | problem | side | CPU s | / null | bytes |");
    println!("|---|---|---|---|---|---|");
    for (planner, problem) in [("basic-prm", "rigid-maze"), ("rrt-connect", "rigid-walls")] {
        let (p, info, params, cfg) = super::setup(planner, problem, a.nodes)?;
        let log = dir.join("w.mcap");
        let mut cpu = vec![Vec::new(); SIDES.len()];
        let mut bytes = [0u64; SIDES.len()];
        for round in 0..a.runs.max(1) {
            for k in 0..SIDES.len() {
                let side = (round + k) % SIDES.len();
                let t = cpu_time::ProcessTime::now();
                let options = McapOptions::new().clock(Clock::Wall);
                let summary = match side {
                    0 => super::record(&p, info, &params, &cfg, Clock::Wall, None)?.1,
                    1 => {
                        session::run(info, &params, &p, &cfg, Discard(0))?;
                        None
                    }
                    2 => {
                        session::record_with(
                            &p,
                            info,
                            &params,
                            &cfg,
                            options.compression(Compression::None),
                            Some(&log),
                        )?
                        .1
                    }
                    3 => session::record_with(&p, info, &params, &cfg, options, Some(&log))?.1,
                    _ => {
                        session::record_with(
                            &p,
                            info,
                            &params,
                            &cfg,
                            options.compression(Compression::Zstd(1)),
                            Some(&log),
                        )?
                        .1
                    }
                };
                cpu[side].push(t.elapsed());
                bytes[side] = summary.map_or(0, |s| s.bytes);
            }
        }
        let medians: Vec<f64> = cpu.into_iter().map(|v| median(v).as_secs_f64()).collect();
        for (k, side) in SIDES.iter().enumerate() {
            println!(
                "| {planner} | {problem} | {side} | {:.3} | {:.2} | {} |",
                medians[k],
                medians[k] / medians[0],
                if bytes[k] > 0 {
                    bytes[k].to_string()
                } else {
                    String::new()
                }
            );
        }
    }
    println!();
    Ok(())
}

/// This process's peak resident memory so far (VmHWM), in MB; 0 where /proc does not say.
fn peak_rss_mb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb / 1024)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    if !a.per_node.is_empty() && !a.writer_only {
        per_node(&a, dir.path())?;
    }
    if a.per_node_only {
        return Ok(());
    }
    writer(&a, dir.path())?;
    if a.writer_only {
        return Ok(());
    }
    println!(
        "## Recording overhead ({} nodes, median of {} runs per side, alternating)\n",
        a.nodes, a.runs
    );
    println!("| planner | problem | --no-record s | build-only s | MCAP s | overhead (median) | overhead (min) | CPU --no-record s | CPU MCAP s | finish wait ms | CPU overhead (median) | messages | bytes |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (planner, problem) in [("basic-prm", "rigid-maze"), ("rrt-connect", "rigid-walls")] {
        let (p, info, params, cfg) = super::setup(planner, problem, a.nodes)?;
        let log = dir.path().join("o.mcap");
        let (mut null, mut build, mut mcap) = (vec![], vec![], vec![]);
        let (mut null_cpu, mut mcap_cpu, mut waits) = (vec![], vec![], vec![]);
        let mut summary = None;
        for round in 0..a.runs.max(1) {
            // Rotate which side goes first, so warm-up and drift fall on all sides alike.
            for side in 0..3 {
                match (round + side) % 3 {
                    0 => {
                        let (t, c, _) =
                            timed(|| super::record(&p, info, &params, &cfg, Clock::Wall, None));
                        null.push(t);
                        null_cpu.push(c);
                    }
                    1 => build.push(time(|| session::run(info, &params, &p, &cfg, Discard(0))).0),
                    _ => {
                        let (t, c, r) = timed(|| {
                            super::record(&p, info, &params, &cfg, Clock::Wall, Some(&log))
                        });
                        let s = r?.1.unwrap_or_default();
                        mcap.push(t);
                        // The planner thread's own CPU plus the time finish kept it waiting.
                        mcap_cpu.push(c + s.finish_wait);
                        waits.push(s.finish_wait);
                        summary = Some(s);
                    }
                }
            }
        }
        let min = |v: &Vec<Duration>| v.iter().min().copied().unwrap_or_default().as_secs_f64();
        let (nm, mm) = (min(&null), min(&mcap));
        let (n, b, m) = (
            median(null).as_secs_f64(),
            median(build).as_secs_f64(),
            median(mcap).as_secs_f64(),
        );
        let (nc, mc) = (
            median(null_cpu).as_secs_f64(),
            median(mcap_cpu).as_secs_f64(),
        );
        let wait = median(waits).as_secs_f64() * 1e3;
        let s = summary.unwrap_or_default();
        println!(
            "| {planner} | {problem} | {n:.3} | {b:.3} | {m:.3} | {:+.2} % | {:+.2} % | {nc:.3} | {mc:.3} | {wait:.1} | {:+.2} % | {} | {} |",
            100.0 * (m - n) / n,
            100.0 * (mm - nm) / nm,
            100.0 * (mc - nc) / nc,
            s.messages,
            s.bytes
        );
    }
    println!(
        "\n## Every planner on rigid-maze ({} nodes or 20000 iterations, recorded)\n",
        a.table_nodes
    );
    println!("| planner | nodes | s | nodes/s | messages | bytes | bytes/event |");
    println!("|---|---|---|---|---|---|---|");
    let p = Problem::open("rigid-maze")?;
    for info in PLANNERS {
        if planners::check_applicable(info, &p).is_err() {
            println!("| {} | not applicable |  |  |  |  |  |", info.name);
            continue;
        }
        let params = Params::resolve(info.name, info.params, &p, &[])?;
        let cfg = RunConfig {
            seed: 1,
            max_nodes: Some(a.table_nodes),
            max_iterations: Some(20000),
            ..RunConfig::default()
        };
        let log = dir.path().join(format!("{}.mcap", info.name));
        let (t, r) = time(|| super::record(&p, info, &params, &cfg, Clock::Wall, Some(&log)));
        let (end, s) = r?;
        let s = s.unwrap_or_default();
        let nodes = end.counts.nodes;
        println!(
            "| {} | {nodes} | {:.3} | {:.0} | {} | {} | {:.1} |",
            info.name,
            t.as_secs_f64(),
            nodes as f64 / t.as_secs_f64(),
            s.messages,
            s.bytes,
            s.bytes as f64 / s.messages.max(1) as f64
        );
    }
    Ok(())
}
