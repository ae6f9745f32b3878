//! `planscope compare`: analyze many logs and aggregate them per (problem, planner, parameters).

use anyhow::bail;
use indicatif::{ProgressBar, ProgressStyle};
use planscope_analyzer::compare::{self, Tables};
use planscope_analyzer::config::Config;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Logs, or folders whose `.mcap` files are compared (a sweep's output folder).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Analysis config (TOML; see samples/analysis.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override one config key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder for series.csv, std_thresholds.csv, learning_decay.csv, goal_region.csv,
    /// compare.json (and plots/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Logs analyzed at a time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also draw the group plots into OUT/plots.
    #[arg(long)]
    pub plots: bool,
    #[command(flatten)]
    pub plot: super::plot_args::PlotArgs,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.plots && a.out.is_none() {
        bail!("--plots needs --out DIR for the figures");
    }
    let plot_opts = a.plot.options()?;
    let cfg = Config::load(a.config.as_deref(), &a.set)?;
    let logs = compare::collect_logs(&a.inputs)?;
    if logs.is_empty() {
        bail!(
            "no .mcap logs in {}",
            a.inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(logs.len() as u64);
        if let Ok(s) = ProgressStyle::with_template(
            "analyzing {pos}/{len} logs [{wide_bar}] {elapsed} (eta {eta})",
        ) {
            b.set_style(s);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let (runs, skipped) = compare::analyze_all(&logs, &cfg, jobs, &|n| bar.set_position(n as u64));
    bar.finish_and_clear();
    for s in &skipped {
        eprintln!("warning: skipped {}: {}", s.log, s.reason);
    }
    if runs.is_empty() {
        bail!("none of the {} logs could be compared", logs.len());
    }
    let tables = Tables {
        runs: runs.len(),
        groups: compare::compare(&runs),
        skipped,
    };
    print!("{}", tables.text());
    if let Some(out) = &a.out {
        compare::write(out, &tables)?;
        if a.plots {
            let dir = out.join("plots");
            let n = planscope_analyzer::plots::groups(&dir, &tables.groups, &plot_opts)?;
            eprintln!("wrote {n} plots to {}", dir.display());
        }
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
