//! `planscope demo`: the main job on a bundled default.

use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze_traced;
use planscope_recorder::Problem;
use planscope_study::run_spec::{RunRequest, Stop};
use std::path::PathBuf;

const PROBLEM: &str = "rigid-windows";
const PLANNER: &str = "basic-prm";

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (default: a fresh temporary folder, kept).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = match a.out {
        Some(d) => {
            std::fs::create_dir_all(&d).map_err(|e| anyhow::anyhow!("{}: {e}", d.display()))?;
            d
        }
        None => tempfile::Builder::new()
            .prefix("planscope-demo-")
            .tempdir()?
            .keep(),
    };
    let problem = Problem::open(PROBLEM)?;
    let spec = RunRequest {
        stop: Stop {
            nodes: Some(300),
            ..Stop::default()
        },
        ..RunRequest::new(PLANNER)
    }
    .spec(&problem, None)?;
    let log = dir.join(format!("{PROBLEM}-{PLANNER}-seed1.mcap"));
    eprintln!("recording {PLANNER} on {PROBLEM} (300 nodes) ...");
    spec.run(Some(&log))?;
    let report = analyze_traced(&log, &Config::default(), &mut ())?;
    let out = dir.join("analysis");
    report.write(&out)?;
    let plots = out.join("plots");
    let n = planscope_study::plots::report(&plots, &report, &Default::default())?;
    out!("{}", report.summary_text());
    outln!("log:      {}", log.display());
    outln!(
        "analysis: {} (bins.csv, nodes.csv, regions.csv, summary.json)",
        out.display()
    );
    outln!(
        "figures:  {} ({n} PNGs: node types, diameters, the roadmap, ...)",
        plots.display()
    );
    outln!("next:     planscope info {}", log.display());
    Ok(())
}
