//! `planscope export`: logs in other tools' formats.

use anyhow::bail;
use planscope_study::compare;
use planscope_study::export::ompl_benchmark;

use std::path::PathBuf;

#[derive(clap::Subcommand)]
pub enum Command {
    /// OMPL's benchmark log (one experiment per problem, a planner per group, a run per log),
    /// for `ompl_benchmark_statistics.py` and Planner Arena.
    OmplBenchmark(OmplBenchmark),
    /// A companion MCAP of Foxglove's well-known schemas: environment, robot, the roadmap or
    /// trees growing (nodes coloured by class), witness-query paths, per-bin metrics.
    Foxglove(Foxglove),
}

#[derive(clap::Args)]
pub struct Foxglove {
    /// The planscope log.
    pub log: PathBuf,
    /// Output MCAP for Foxglove.
    #[arg(short, long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub cfg: super::common::ConfigArgs,
}

#[derive(clap::Args)]
pub struct OmplBenchmark {
    /// Logs, or folders whose `.mcap` files are exported (a sweep's output folder).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output file; logs of several problems write `STEM.PROBLEM.EXT` beside it, one each.
    #[arg(short, long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub cfg: super::common::ConfigArgs,
    /// Logs analyzed at a time (default: the number of cores).
    #[arg(long, allow_negative_numbers = true, value_parser = super::common::positive::<usize>)]
    pub jobs: Option<usize>,
}

pub fn run(c: Command) -> anyhow::Result<()> {
    match c {
        Command::OmplBenchmark(a) => ompl(a),
        Command::Foxglove(a) => foxglove(a),
    }
}

/// Refuses an output that would replace an input or a special file, before any work.
fn check_out(out: &std::path::Path, inputs: &[&std::path::Path]) -> anyhow::Result<()> {
    planscope_recorder::problems::files::check_output(out, inputs)
        .map_err(|e| anyhow::anyhow!("-o {}: {e}", out.display()))
}

fn foxglove(a: Foxglove) -> anyhow::Result<()> {
    check_out(&a.out, &[&a.log])?;
    let cfg = a.cfg.load()?;
    let report = planscope_analyzer::replay::analyze_traced(&a.log, &cfg, &mut ())?;
    if report.summary.truncated {
        eprintln!(
            "warning: {} is truncated: the view shows it up to its last complete chunk",
            a.log.display()
        );
    }
    let w = planscope_study::export::foxglove::write(&report, &a.out)?;
    if w.start_ns == 0 {
        eprintln!("warning: the log has no start time (logical clock): times start at 1970");
    }
    let total: u64 = w.messages.iter().sum();
    eprintln!("wrote {} ({total} messages)", a.out.display());
    Ok(())
}

fn ompl(a: OmplBenchmark) -> anyhow::Result<()> {
    let cfg = a.cfg.load()?;
    let logs = compare::collect_logs(&a.inputs)?;
    if logs.is_empty() {
        bail!("no .mcap logs in the inputs");
    }
    let inputs: Vec<&std::path::Path> = logs.iter().map(|l| l.as_path()).collect();
    check_out(&a.out, &inputs)?;
    let bar = super::common::counted_bar(
        logs.len(),
        "analyzing {pos}/{len} logs [{wide_bar}] {elapsed} (eta {eta})",
        "export: {pos} of {len} logs analyzed after {elapsed}",
    );
    let (runs, skipped) = compare::analyze_all(&logs, &cfg, super::common::jobs(a.jobs), &|n| {
        bar.set_position(n as u64)
    });
    bar.finish_and_clear();
    for s in &skipped {
        eprintln!("warning: skipped {}: {}", s.log, s.reason);
    }
    if runs.is_empty() {
        bail!("none of the {} logs could be exported", logs.len());
    }
    for f in ompl_benchmark::write(&a.out, &runs)? {
        eprintln!("wrote {}", f.display());
    }
    if !skipped.is_empty() {
        bail!(
            "{} of {} logs were left out (listed above); the benchmark log holds the other {}",
            skipped.len(),
            logs.len(),
            runs.len()
        );
    }
    Ok(())
}
