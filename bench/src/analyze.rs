//! Analysis speed: p = 0 analysis time against the time the run took to record (same log),
//! analyzer events per second against a bare read + JSON decode of the same file, the JSON
//! decode alone (messages already in memory: the floor under any analysis), the cost of
//! p > 0 (the seed's Table II), and optionally a big Basic-PRM log analyzed in a child process
//! whose peak memory is reported.

use super::{median, time};
use planscope_analyzer::config::Config;
use planscope_analyzer::reader::LogReader;
use planscope_analyzer::replay::analyze;
use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::Problem;
use planscope_schemas::Clock;
use std::path::Path;

#[derive(clap::Args)]
pub struct Args {
    /// Rounds for the medians.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Nodes per recorded run.
    #[arg(long, default_value_t = 3000)]
    nodes: u64,
    /// Also record a Basic-PRM log of this many nodes on planar-point and analyze it in a child
    /// process (time and peak memory).
    #[arg(long)]
    big: Option<u64>,
    /// Node counts of the scaling table (Basic-PRM on rigid-maze, seed 1): whole-process CPU of
    /// the default analysis (files written) against the recording's; empty to skip.
    #[arg(long, value_delimiter = ',', default_value = "1000,3000,10000,30000")]
    scale: Vec<u64>,
    /// Skip the per-planner and p tables (only the scaling table and the big log).
    #[arg(long)]
    scale_only: bool,
    /// Skip the scaling table.
    #[arg(long)]
    no_scale: bool,
    /// Where the big log is (kept); an existing file there is analyzed without recording.
    #[arg(long)]
    big_log: Option<std::path::PathBuf>,
}

/// Whole-process CPU time (every thread: the writer's and the reader's too) of `f`.
fn process_cpu<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = cpu_time::ProcessTime::now();
    let out = f();
    (t.elapsed().as_secs_f64(), out)
}

/// Median of seconds.
fn median_s(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or_default()
}

/// The scaling table: for each node count, recording and the analysis' variants, alternating,
/// medians of `runs`; CPU of the whole process.
fn scaling(a: &Args, dir: &Path) -> anyhow::Result<()> {
    println!(
        "## Analysis CPU against recording CPU, Basic-PRM rigid-maze seed 1 (whole process, medians of {} alternating rounds)\n",
        a.runs
    );
    println!("| nodes | record CPU s | analyze (default, files written) CPU s | / record | no regions s | / record | p = 1 s | / record | diameter = exact s | / record | max_diameter | upper | bins proven exact |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let variants: [&[&str]; 4] = [
        &[],
        &["regions.enabled=false"],
        &["node.expansion_probability=1", "regions.enabled=false"],
        &["global.diameter=exact", "regions.enabled=false"],
    ];
    for &n in &a.scale {
        let (p, info, params, cfg) = super::setup("basic-prm", "rigid-maze", n)?;
        let log = dir.join(format!("scale-{n}.mcap"));
        let out = dir.join(format!("scale-{n}"));
        let mut rec = vec![];
        let mut an: Vec<Vec<f64>> = vec![vec![]; variants.len()];
        let mut last = None;
        for _ in 0..a.runs.max(1) {
            let (t, r) =
                process_cpu(|| super::record(&p, info, &params, &cfg, Clock::Logical, Some(&log)));
            r?;
            rec.push(t);
            for (i, sets) in variants.iter().enumerate() {
                let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
                let config = Config::load(None, &sets)?;
                let (t, r) = process_cpu(|| -> anyhow::Result<_> {
                    let report = analyze(&log, &config)?;
                    if i == 0 {
                        report.write(&out)?;
                    }
                    Ok(report)
                });
                let report = r?;
                an[i].push(t);
                if i == 0 {
                    let exact = report.bins.iter().filter(|b| b.diameter_exact).count();
                    last = report.bins.last().cloned().map(|b| (b, exact));
                }
            }
        }
        let rec = median_s(rec);
        let cells: Vec<String> = an
            .into_iter()
            .map(|v| {
                let m = median_s(v);
                format!("{m:.3} | {:.3}", m / rec)
            })
            .collect();
        let (last, exact_bins) = last.unwrap_or_default();
        println!(
            "| {n} | {rec:.3} | {} | {:.6} | {:.6} | {exact_bins} of {} |",
            cells.join(" | "),
            last.max_diameter,
            last.max_diameter_upper,
            last.bin + 1
        );
    }
    println!();
    Ok(())
}

fn bare_read(log: &Path) -> anyhow::Result<u64> {
    let mut r = LogReader::open(log)?;
    let mut n = 0;
    while r.next_item()?.is_some() {
        n += 1;
    }
    Ok(n)
}

/// A message's topic, encoding and payload.
type Payload = (String, planscope_schemas::Encoding, Vec<u8>);

/// Every message's topic, encoding and payload, held in memory, so decoding can be timed alone.
fn payloads(log: &Path) -> anyhow::Result<Vec<Payload>> {
    let bytes = std::fs::read(log)?;
    let mut out = vec![];
    for m in mcap::MessageStream::new(&bytes)? {
        let m = m?;
        let Some(enc) = planscope_schemas::Encoding::parse(&m.channel.message_encoding) else {
            continue;
        };
        out.push((m.channel.topic.clone(), enc, m.data.into_owned()));
    }
    Ok(out)
}

/// The decode of every event message: the floor under any reading of a log.
fn decode_all(msgs: &[Payload]) -> anyhow::Result<usize> {
    let mut n = 0;
    for (topic, enc, data) in msgs {
        if let Some(ev) = planscope_schemas::Event::decode(topic, *enc, data) {
            ev.map_err(anyhow::Error::msg)?;
            n += 1;
        }
    }
    Ok(n)
}

fn with_p(p: &str) -> anyhow::Result<Config> {
    Ok(Config::load(
        None,
        &[
            format!("node.expansion_probability={p}"),
            "regions.enabled=false".into(),
        ],
    )?)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    if !a.no_scale {
        scaling(&a, dir.path())?;
    }
    if a.scale_only {
        return big(&a, dir.path());
    }
    println!(
        "## Analysis against recording ({} nodes; analysis medians of {} runs)\n",
        a.nodes, a.runs
    );
    println!("| planner | problem | events | record s | analyze, no regions s | / record | regions alone s | / record | bare read s | JSON decode alone s | / record | events/s analyze (no regions) | events/s bare | analyze/bare |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut logs = vec![];
    for (planner, problem) in [("basic-prm", "rigid-maze"), ("rrt-connect", "rigid-walls")] {
        let (p, info, params, cfg) = super::setup(planner, problem, a.nodes)?;
        let log = dir.path().join(format!("{planner}-{problem}.mcap"));
        let (rec, r) = time(|| super::record(&p, info, &params, &cfg, Clock::Wall, Some(&log)));
        r?;
        let (mut an, mut full, mut bare, mut dec) = (vec![], vec![], vec![], vec![]);
        let mut events = 0;
        let msgs = payloads(&log)?;
        let no_regions = Config::load(None, &["regions.enabled=false".into()])?;
        let cfg0 = Config::default();
        for _ in 0..a.runs.max(1) {
            let (t, r) = time(|| bare_read(&log));
            events = r?;
            bare.push(t);
            let (t, r) = time(|| decode_all(&msgs));
            r?;
            dec.push(t);
            let (t, r) = time(|| analyze(&log, &no_regions));
            r?;
            an.push(t);
            let (t, r) = time(|| analyze(&log, &cfg0));
            r?;
            full.push(t);
        }
        let (an, full, bare, dec) = (
            median(an).as_secs_f64(),
            median(full).as_secs_f64(),
            median(bare).as_secs_f64(),
            median(dec).as_secs_f64(),
        );
        let rec = rec.as_secs_f64();
        println!(
            "| {planner} | {problem} | {events} | {rec:.3} | {an:.3} | {:.2} % | {:.3} | {:.2} % | {bare:.3} | {dec:.3} | {:.2} % | {:.0} | {:.0} | {:.2} |",
            100.0 * an / rec,
            full - an,
            100.0 * (full - an) / rec,
            100.0 * dec / rec,
            events as f64 / an,
            events as f64 / bare,
            bare / an
        );
        logs.push((planner, problem, log, rec, an));
    }
    println!("\n## Cost of p (node classes with offline tests; one run each)\n");
    println!("| planner | problem | p | analyze s | / record | offline tests | cc-expand |");
    println!("|---|---|---|---|---|---|---|");
    for (planner, problem, log, rec, _) in &logs {
        for p in ["0", "0.1", "0.5", "1", "inverse-degree"] {
            let (t, r) = time(|| analyze(log, &with_p(p)?).map_err(anyhow::Error::from));
            // (region metrics are off here: this table isolates the node-level cost)
            let r = r?;
            println!(
                "| {planner} | {problem} | {p} | {:.3} | {:.2} | {} | {} |",
                t.as_secs_f64(),
                t.as_secs_f64() / rec,
                r.summary.offline_tests.map(|o| o.0).unwrap_or(0),
                r.summary.classes["cc-expand"].count
            );
        }
    }
    big(&a, dir.path())
}

/// The big log: recorded, then analyzed in a child process (time and peak memory).
fn big(a: &Args, dir: &Path) -> anyhow::Result<()> {
    if let Some(n) = a.big {
        let p = Problem::open("planar-point")?;
        let info = planners::planner("basic-prm")?;
        let params = Params::resolve(info.name, info.params, &p, &[])?;
        let cfg = RunConfig {
            seed: 1,
            max_nodes: Some(n),
            ..RunConfig::default()
        };
        let log = a.big_log.clone().unwrap_or_else(|| dir.join("big.mcap"));
        let recorded = if log.exists() && a.big_log.is_some() {
            eprintln!("analyzing the existing {}", log.display());
            format!(
                "the existing {} ({} bytes)",
                log.display(),
                std::fs::metadata(&log)?.len()
            )
        } else {
            eprintln!("recording {n} Basic-PRM nodes on planar-point ...");
            let (c, (t, r)) = process_cpu(|| {
                time(|| super::record(&p, info, &params, &cfg, Clock::Logical, Some(&log)))
            });
            let s = r?.1.unwrap_or_default();
            format!(
                "recorded in {:.1} s wall, {c:.1} s CPU, {} messages, {} bytes",
                t.as_secs_f64(),
                s.messages,
                s.bytes
            )
        };
        let exe = std::env::current_exe()?.with_file_name("planscope");
        let before = super::children_cpu();
        let (t, out) = time(|| {
            std::process::Command::new(&exe)
                .arg("analyze")
                .arg(&log)
                .arg("--stats")
                .arg("--out")
                .arg(dir.join("big"))
                .output()
        });
        let cpu = super::children_cpu() - before;
        let out = out?;
        let stats = String::from_utf8_lossy(&out.stderr);
        println!("\n## Big log\n");
        println!(
            "Basic-PRM planar-point {n} nodes (logical clock): {recorded}; `planscope analyze LOG --out DIR` (child process, defaults) {:.1} s wall, {cpu:.1} s CPU; {}",
            t.as_secs_f64(),
            stats.lines().find(|l| l.contains("peak")).unwrap_or("no stats").trim()
        );
        if !out.status.success() {
            anyhow::bail!("analysis of the big log failed: {stats}");
        }
    }
    Ok(())
}
