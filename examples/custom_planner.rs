//! A planner written outside planscope, recorded to an MCAP log through the public traits and
//! analyzed and compared with a bundled planner like any other:
//! `cargo run --example custom_planner [-- OUT_DIR]`.
//!
//! The planner, "sparse-prm", keeps a free sample only when no node lies within `delta` of it
//! (a coarse version of SPARS' visibility criterion), and connects it to its `k` nearest nodes.
//! Everything it does goes through [`Ctx`]: `sample` checks and records a configuration,
//! `add_node` and `try_edge` change the roadmap and record it, `should_stop` applies the stop
//! rules and runs the witness queries, so the log keeps the analyzer's invariants.

use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use planscope_recorder::planners::{Ctx, ParamSpec, Params, Planner, PlannerInfo, RunConfig};
use planscope_recorder::record::Recorder;
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, Stage, StopReason};
use planscope_study::compare;

/// A PRM that keeps only samples at least `delta` from every node.
struct SparsePrm {
    k: usize,
    delta: f64,
    /// Stop itself once the live analysis says learning decay has started (IMG's use of the
    /// metrics); the stage is there only when the run is recorded with the live folds.
    stop_at_decay: bool,
}

impl Planner for SparsePrm {
    const INFO: PlannerInfo = PlannerInfo {
        name: "sparse-prm",
        about: "PRM that keeps a free sample only when no node is within delta",
        params: &[
            ParamSpec {
                name: "k",
                default: 8.0,
                min: 1.0,
                max: 1e6,
                integer: true,
                help: "nearest nodes each new node is connected to",
            },
            ParamSpec {
                name: "delta",
                default: 0.3,
                min: 0.0,
                max: 1e12,
                integer: false,
                help: "samples closer than this to a node are dropped",
            },
        ],
        step_param: None,
        needs_goal: false,
        grows_trees: false,
        // It reads the live stage (with `stop_at_decay`): the recorder then waits for the
        // folds at each bin's end, so the bin it stops at is the same on any machine.
        uses_live: true,
    };

    fn from_params(p: &Params) -> planscope_recorder::Result<Self> {
        Ok(SparsePrm {
            k: p.int("k")?,
            delta: p.get("delta")?,
            stop_at_decay: false,
        })
    }

    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
        loop {
            if let Some(reason) = ctx.should_stop() {
                return reason;
            }
            if self.stop_at_decay && ctx.stage() == Some(Stage::LearningDecay) {
                return StopReason::Planner;
            }
            ctx.iteration += 1;
            let q = ctx.problem.sample(&mut ctx.rng);
            let (sample, valid) = ctx.sample(&q, "node");
            if !valid {
                continue;
            }
            let near = ctx.k_nearest(&q, self.k, |_| false);
            if near.first().is_some_and(|(_, d)| *d < self.delta) {
                continue;
            }
            let v = ctx.add_node(q, Some(sample), None, None);
            for (u, _) in near {
                ctx.try_edge(v, u, "connect", true);
            }
        }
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
    let cfg = |seed| RunConfig {
        seed,
        max_nodes: Some(100),
        // A sparse roadmap can fill its space before it has 100 nodes: this bounds the run.
        max_iterations: Some(20_000),
        ..RunConfig::default()
    };
    let mut logs = Vec::new();
    for seed in [7, 8] {
        // The planner of this file, through the same session as the bundled ones.
        let info = SparsePrm::INFO;
        let params = Params::resolve(info.name, info.params, &problem, &[])?;
        let mut planner = SparsePrm::from_params(&params)?;
        let log = out.join(format!("sparse-prm-{seed}.mcap"));
        let (end, _) = session::record_planner(
            &problem,
            &mut planner,
            &params,
            &cfg(seed),
            Clock::Logical,
            Some(&log),
        )?;
        let report = analyze(&log, &Config::default())?;
        let last = report
            .bins
            .last()
            .ok_or_else(|| anyhow::anyhow!("the analysis has no bins"))?;
        anyhow::ensure!(
            last.nodes == end.counts.nodes,
            "the analysis saw {} nodes, the planner added {}",
            last.nodes,
            end.counts.nodes
        );
        println!(
            "sparse-prm on {} (seed {seed}): {} nodes, {} edge attempts ({} added), {} components, stopped on {:?}",
            problem.name, end.counts.nodes, end.counts.edges, end.counts.edges_added, last.components, end.stop_reason
        );
        logs.push(log);
        // A bundled planner beside it, for the comparison.
        let basic = planner_info("basic-prm")?;
        let params = Params::resolve(basic.name, basic.params, &problem, &[])?;
        let log = out.join(format!("basic-prm-{seed}.mcap"));
        session::record(
            &problem,
            basic,
            &params,
            &cfg(seed),
            Clock::Logical,
            Some(&log),
        )?;
        logs.push(log);
    }
    // Compared like any sweep's logs: grouped per planner, each group's means over its seeds.
    let (runs, skipped) = compare::analyze_all(&logs, &Config::default(), 2, &|_| {});
    anyhow::ensure!(
        skipped.is_empty(),
        "logs left out of the comparison: {skipped:?}"
    );
    let groups = compare::compare(&runs);
    let names: Vec<&str> = groups.iter().map(|g| g.planner.as_str()).collect();
    anyhow::ensure!(
        names == ["basic-prm", "sparse-prm"] && groups.iter().all(|g| g.logs.len() == 2),
        "expected a group of two runs per planner, got {names:?}"
    );
    for g in &groups {
        println!(
            "{}: {} runs, final nodes {:.0} (std {:.1}), solved {}/{}",
            g.name,
            g.logs.len(),
            g.final_nodes.mean,
            g.final_nodes.std,
            g.benchmark.solved,
            g.logs.len()
        );
    }

    // The same planner asks the analyzer's folds, fed live, for the learning stage, and stops
    // itself when learning decay starts; `analyze` on its log finds that crossing.
    let info = SparsePrm::INFO;
    let params = Params::resolve(info.name, info.params, &problem, &[])?;
    let mut planner = SparsePrm {
        stop_at_decay: true,
        ..SparsePrm::from_params(&params)?
    };
    let log = out.join("sparse-prm-img.mcap");
    let long = RunConfig {
        max_nodes: Some(5000),
        ..cfg(9)
    };
    let (end, _, _) = planscope_study::run_spec::record_planner(
        &problem,
        &mut planner,
        &params,
        &long,
        Clock::Logical,
        Some(&log),
        &planscope_analyzer::live::LiveOptions::default(),
    )?;
    let report = analyze(&log, &Config::default())?;
    let decay = report.summary.stages[2].bin.ok_or_else(|| {
        anyhow::anyhow!("analyze finds no learning decay in the self-stopped run")
    })?;
    // The run reads its live analysis one bin behind: it learns of the crossing at bin `decay`
    // at the end of bin `decay + 1`, and stops in the bin after (the log's last, partial bin).
    anyhow::ensure!(
        end.stop_reason == StopReason::Planner && report.bins.len() as u64 <= decay + 3,
        "stopped on {:?} with {} bins, learning decay at bin {decay}",
        end.stop_reason,
        report.bins.len()
    );
    println!(
        "sparse-prm stopped itself at learning decay: bin {decay}, {} nodes",
        end.counts.nodes
    );
    println!("logs in {}", out.display());
    Ok(())
}

fn planner_info(name: &str) -> anyhow::Result<&'static PlannerInfo> {
    Ok(planscope_recorder::planners::planner(name)?)
}
