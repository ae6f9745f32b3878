//! `planscope record`.

use anyhow::{bail, Context};
use clap::ValueEnum;
use planscope_recorder::planners::{self, params::parse_assignment, RunConfig};
use planscope_recorder::Problem;
use planscope_schemas::{Clock, Stage};
use planscope_study::run_spec::{self, split_sets, RunSpec};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

#[derive(Clone, Copy, ValueEnum)]
pub enum ClockArg {
    Wall,
    Logical,
}

#[derive(clap::Args)]
pub struct Args {
    /// Bundled problem name or problem file (.toml or OMPL.app .cfg).
    #[arg(long)]
    pub problem: String,
    /// Planner name (see `planscope planners`).
    #[arg(long)]
    pub planner: String,
    /// Stop after this many nodes (default 500 when no other stop rule is given).
    #[arg(long, allow_negative_numbers = true, value_parser = super::common::positive::<u64>)]
    pub nodes: Option<u64>,
    /// Stop after this many iterations.
    #[arg(long, allow_negative_numbers = true, value_parser = super::common::positive::<u64>)]
    pub iterations: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f64>,
    /// Stop once every witness query is solved.
    #[arg(long)]
    pub until_solved: bool,
    /// Seed of the run's ChaCha8 RNG.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Planner parameter override, `key=value` (repeatable); a dotted key
    /// (`stages.thresholds=...`, `node.expansion_probability=0`) sets the live analysis'
    /// configuration instead, with `analyze`'s keys.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Analyze while recording, with the analyzer's own folds, and stop at this stage crossing
    /// (the first by the first-fall rule): `quick-learning` or `end-of-quick-learning` (t_hg,
    /// where quick learning ends), `model-enhancement` or `t_md` (t_md, inside model
    /// enhancement), `learning-decay` or `start-of-learning-decay` (t_lw, where learning decay
    /// starts). With no other stop rule the run is capped at 20000 nodes.
    #[arg(long, value_name = "STAGE")]
    pub stop_at: Option<String>,
    /// Switch planners when this learning stage starts (the seed's IMG change of strategy):
    /// `--planner` plans first, then each of `--then` in turn, on the same roadmap; a phase
    /// ends at the stage's first crossing over its own bins, the last on the run's stop rules
    /// (or `--stop-at`).
    #[arg(long, value_name = "STAGE", requires = "then")]
    pub switch_at: Option<String>,
    /// The planners that follow `--planner` at each `--switch-at` crossing, comma-separated
    /// (roadmap planners).
    #[arg(
        long,
        value_name = "PLANNER,...",
        value_delimiter = ',',
        requires = "switch_at"
    )]
    pub then: Vec<String>,
    /// Analyze while recording (the stage is reported at the end; `Ctx::stage` for planners).
    #[arg(long)]
    pub live: bool,
    /// Analysis configuration for the live analysis (TOML, as `analyze --config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// `logical`: log_time = sequence and no wall time written (byte-identical reruns).
    #[arg(long, value_enum, default_value_t = ClockArg::Wall)]
    pub clock: ClockArg,
    /// Run with the null recorder and write nothing (for overhead measurements).
    #[arg(long)]
    pub no_record: bool,
    /// Witness queries are tried every this many new nodes.
    #[arg(long, default_value_t = 20, allow_negative_numbers = true, value_parser = super::common::positive::<u64>)]
    pub query_every: u64,
    /// Output log.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: Option<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.out.is_none() && !a.no_record {
        bail!("give -o FILE for the log, or --no-record");
    }
    let max_time = a
        .time
        .map(planners::check_time_limit)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--time {e}"))?;
    let stage = |flag: &str, name: &Option<String>| {
        name.as_deref()
            .map(|s| {
                Stage::from_name(s).ok_or_else(|| {
                    anyhow::anyhow!(
                        "{flag} {s}: not a learning stage crossing ({})",
                        Stage::names_with_aliases()
                    )
                })
            })
            .transpose()
    };
    let stop_at = stage("--stop-at", &a.stop_at)?;
    let switch_at = stage("--switch-at", &a.switch_at)?;
    let (analysis_sets, planner_sets) = split_sets(&a.set);
    let mut infos = vec![planners::planner(&a.planner)?];
    for name in &a.then {
        infos.push(planners::planner(name.trim()).map_err(|e| anyhow::anyhow!("--then: {e}"))?);
    }
    let live =
        a.live || stop_at.is_some() || switch_at.is_some() || infos.iter().any(|i| i.uses_live);
    if !live && (a.config.is_some() || !analysis_sets.is_empty()) {
        bail!(
            "--config and dotted --set keys configure the live analysis: add --live, --stop-at or --switch-at"
        );
    }
    let analysis = planscope_analyzer::config::Config::load(a.config.as_deref(), &analysis_sets)?;
    let problem = Problem::open(&a.problem)?;
    if let (Some(out), false) = (&a.out, a.no_record) {
        // The problem's own files (when it was given as a path) are inputs too.
        let main = std::path::Path::new(&a.problem);
        let dir = main.parent().unwrap_or(std::path::Path::new("."));
        let inputs: Vec<PathBuf> = std::iter::once(main.to_path_buf())
            .chain(problem.files.files.keys().map(|n| dir.join(n)))
            .collect();
        let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
        planscope_recorder::problems::files::check_output(out, &inputs)
            .map_err(|e| anyhow::anyhow!("-o {}: {e}", out.display()))?;
    }
    let overrides = planner_sets
        .iter()
        .map(|s| parse_assignment(s))
        .collect::<Result<Vec<_>, _>>()?;
    let phases = run_spec::phases(&problem, &infos, &overrides)?;
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        // Ctrl-C, SIGTERM (what Slurm sends at a job's time limit) and SIGHUP stop planning;
        // the log is then finished with stop_reason "interrupted".
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let clock = match a.clock {
        ClockArg::Wall => Clock::Wall,
        ClockArg::Logical => Clock::Logical,
    };
    let no_rule =
        a.nodes.is_none() && a.iterations.is_none() && a.time.is_none() && !a.until_solved;
    let default_nodes = if stop_at.is_some() {
        run_spec::STOP_AT_NODE_CAP
    } else {
        500
    };
    let cfg = RunConfig {
        seed: a.seed,
        max_nodes: if no_rule {
            Some(default_nodes)
        } else {
            a.nodes
        },
        max_iterations: a.iterations,
        max_time,
        stop_when_solved: a.until_solved,
        query_every: a.query_every.max(1),
        interrupt: Some(interrupt),
        timing: clock == Clock::Wall,
        progress: None,
        first_solution: Some(Arc::new(OnceLock::new())),
    };
    let first = cfg.first_solution.clone();
    let mut spec = RunSpec {
        problem: &problem,
        phases,
        switch_at,
        stop_at,
        live: a.live,
        analysis,
        cfg,
        clock,
    };
    let began = std::time::Instant::now();
    let out = if a.no_record { None } else { a.out.as_deref() };
    let info = spec.phases[0].info;
    let bar = Progress::start(&mut spec.cfg);
    let outcome = spec.run(out);
    bar.finish();
    let outcome =
        outcome.with_context(|| format!("recording {} on {}", info.name, problem.name))?;
    let (end, summary, decision, started) = (
        outcome.end,
        outcome.summary,
        outcome.decision,
        outcome.phases_started,
    );
    let phases = spec.phases;
    let c = &end.counts;
    let seconds = end
        .time
        .total_ns
        .map_or(began.elapsed().as_secs_f64(), |ns| ns as f64 * 1e-9);
    let solved = match first.as_ref().and_then(|f| f.get()) {
        Some(f) => format!(
            "solved (first solution at {:.3} s, {} nodes, {} checks)",
            f.elapsed.as_secs_f64(),
            f.nodes,
            f.checks
        ),
        None if problem.queries.is_empty() => "no queries".into(),
        None => "not solved".into(),
    };
    let name = phases
        .iter()
        .map(|p| p.info.name)
        .collect::<Vec<_>>()
        .join(">");
    eprintln!(
        "{name} on {}: {solved}; {seconds:.3} s, {} nodes, {} edges ({} tried), {} samples, {} checks; \
         stopped on {}",
        problem.name,
        c.nodes,
        c.edges_added,
        c.edges,
        c.samples,
        c.checks,
        super::common::word(&end.stop_reason)
    );
    if let Some(stage) = switch_at {
        if started < phases.len() {
            eprintln!(
                "switch-at {stage}: not reached in phase {} ({}); {} of {} phases ran",
                started - 1,
                phases[started - 1].info.name,
                started,
                phases.len()
            );
        }
    }
    if let Some(stage) = stop_at {
        match &decision {
            Some(d) => eprintln!(
                "stop-at {stage}: started at bin {} ({} nodes; t = {}), decided at {} nodes",
                d.bin, d.nodes, d.threshold, d.nodes_at_decision
            ),
            None => eprintln!(
                "stop-at {stage}: not reached; the run ended on its other stop rule ({})",
                super::common::word(&end.stop_reason)
            ),
        }
    }
    if let (Some(s), Some(p)) = (summary, out) {
        eprintln!(
            "wrote {} ({} messages, {} bytes)",
            p.display(),
            s.messages,
            s.bytes
        );
    }
    if end.stop_reason == planscope_schemas::StopReason::Interrupted {
        // The log is finished; the exit says the run was cut short, as shells expect of a
        // program a signal stopped (128 + SIGINT).
        eprintln!("interrupted: the log is finished, with stop reason interrupted");
        std::process::exit(130);
    }
    Ok(())
}

/// A node-count progress bar on stderr (a line every few seconds when stderr is not a
/// terminal: `common::progress_target`) while a run plans; the planner only stores its node
/// count, a thread draws.
struct Progress {
    bar: indicatif::ProgressBar,
    done: Arc<AtomicBool>,
    drawer: std::thread::JoinHandle<()>,
}

impl Progress {
    /// Starts drawing the node count the run of `cfg` will store.
    fn start(cfg: &mut RunConfig) -> Progress {
        let nodes = Arc::new(AtomicU64::new(0));
        cfg.progress = Some(nodes.clone());
        let bar = super::common::bar(
            cfg.max_nodes,
            "{spinner} {pos} nodes {wide_bar} {per_sec} {elapsed}",
            if cfg.max_nodes.is_some() {
                "record: {pos} of {len} nodes after {elapsed}"
            } else {
                "record: {pos} nodes after {elapsed}"
            },
        );
        let done = Arc::new(AtomicBool::new(false));
        let drawer = {
            let (bar, done) = (bar.clone(), done.clone());
            std::thread::spawn(move || {
                while !done.load(Ordering::Relaxed) {
                    bar.set_position(nodes.load(Ordering::Relaxed));
                    // Parked, not asleep: `finish` wakes it, so the run's end never waits for
                    // the next redraw.
                    std::thread::park_timeout(Duration::from_millis(100));
                }
            })
        };
        Progress { bar, done, drawer }
    }

    /// Stops drawing and clears the bar.
    fn finish(self) {
        self.done.store(true, Ordering::Relaxed);
        self.drawer.thread().unpark();
        let _ = self.drawer.join();
        self.bar.finish_and_clear();
    }
}
