//! A metric written outside planscope: one fold (`planscope_analyzer::fold::Fold`) that declares
//! its columns and fills them at every bin, run by the analyzer beside its own folds
//! (`replay::analyze_with_folds`), with its cells written after planscope's in `bins.csv`.
//! Nothing in the analyzer crate changes to add it.
//!
//! The metric: the roadmap's mean degree (2 edges / nodes) and its isolated nodes (no edge yet),
//! bin by bin. The example records a Basic-PRM run, analyzes it with the fold, and checks the new
//! columns against planscope's own `nodes` and `edges_added` columns of the same rows.
//!
//! `cargo run --example custom_metric [OUT_DIR]`

use planscope_analyzer::config::Config;
use planscope_analyzer::fold::{Fold, Model, Step, StepKind};
use planscope_analyzer::replay::analyze_with_folds;
use planscope_analyzer::rows::{Bin, ExtraColumn};
use planscope_recorder::Problem;
use planscope_schemas::Clock;
use planscope_study::run_spec::{RunRequest, Stop};

/// Degrees kept edge by edge; the mean and the isolated count written at each bin's end.
#[derive(Default)]
struct Degrees {
    degree: Vec<u32>,
    edges: u64,
    isolated: u64,
}

impl Fold for Degrees {
    fn steps(&self) -> &'static [StepKind] {
        &[StepKind::Node, StepKind::EdgeAdded]
    }

    fn step(&mut self, _model: &mut Model, step: Step<'_>) {
        match step {
            Step::Node { .. } => {
                self.degree.push(0);
                self.isolated += 1;
            }
            Step::EdgeAdded { from, to } => {
                self.edges += 1;
                for n in [from, to] {
                    let d = &mut self.degree[n as usize];
                    if *d == 0 {
                        self.isolated -= 1;
                    }
                    *d += 1;
                }
            }
            _ => {}
        }
    }

    fn columns(&self) -> Vec<ExtraColumn> {
        vec![
            ExtraColumn {
                name: "mean_degree".into(),
                unit: "edges per node".into(),
                meaning: "2 x edges / nodes".into(),
            },
            ExtraColumn {
                name: "isolated".into(),
                unit: "count".into(),
                meaning: "nodes without an edge".into(),
            },
        ]
    }

    fn close_bin(&mut self, _model: &mut Model, bin: &mut Bin, _last: bool) {
        let n = self.degree.len().max(1) as f64;
        bin.extra.push(2.0 * self.edges as f64 / n);
        bin.extra.push(self.isolated as f64);
    }
}

fn main() -> anyhow::Result<()> {
    let problem = Problem::open("rigid-windows")?;
    let dir = tempfile::tempdir()?;
    let out = match std::env::args_os().nth(1) {
        Some(path) => std::path::PathBuf::from(path),
        None => dir.path().to_path_buf(),
    };
    std::fs::create_dir_all(&out)?;
    let run = RunRequest {
        seed: 3,
        stop: Stop {
            nodes: Some(400),
            ..Stop::default()
        },
        clock: Clock::Logical,
        ..RunRequest::new("basic-prm")
    };
    let log = out.join("basic-prm.mcap");
    run.spec(&problem, None)?.run(Some(&log))?;

    let config = Config::default();
    let report = analyze_with_folds(&log, &config, vec![Box::new(Degrees::default())])?;
    let analysis = out.join("analysis");
    report.write(&analysis)?;

    // The new columns follow planscope's, and agree with planscope's own counts.
    let csv = std::fs::read_to_string(analysis.join("bins.csv"))?;
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| anyhow::anyhow!("bins.csv has no column {name}"))
    };
    let (nodes, edges, mean, isolated) = (
        col("nodes")?,
        col("edges_added")?,
        col("mean_degree")?,
        col("isolated")?,
    );
    anyhow::ensure!(
        header[header.len() - 2..] == ["mean_degree", "isolated"],
        "the fold's columns are not last: {header:?}"
    );
    let mut rows = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let n: f64 = cells[nodes].parse()?;
        let e: f64 = cells[edges].parse()?;
        let m: f64 = cells[mean].parse()?;
        anyhow::ensure!(
            (m - 2.0 * e / n.max(1.0)).abs() < 1e-6,
            "mean degree {m} against {e} edges on {n} nodes"
        );
        let iso: f64 = cells[isolated].parse()?;
        anyhow::ensure!(iso <= n, "{iso} isolated of {n} nodes");
        rows += 1;
    }
    anyhow::ensure!(rows == report.bins.len(), "{rows} rows");
    let last = report
        .bins
        .last()
        .map(|b| b.extra.clone())
        .unwrap_or_default();
    println!(
        "custom metric: {rows} bins with mean_degree and isolated after planscope's columns (last bin: mean degree {:.3}, {} isolated)",
        last.first().copied().unwrap_or(f64::NAN),
        last.get(1).copied().unwrap_or(f64::NAN)
    );
    Ok(())
}
