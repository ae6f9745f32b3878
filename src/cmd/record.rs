//! `planscope record`.

use anyhow::{bail, Context};
use clap::ValueEnum;
use planscope_recorder::planners::RunConfig;
use planscope_recorder::record::Compression;
use planscope_recorder::Problem;
use planscope_schemas::Clock;
use planscope_study::run_spec::{self, RunRequest, Stop};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

#[derive(Clone, Copy, ValueEnum)]
pub enum ClockArg {
    Wall,
    Logical,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum CompressionArg {
    /// LZ4 chunks: the cheapest to write and to read.
    Lz4,
    /// zstd (level 1) chunks: about two thirds of LZ4's bytes for about twice its writing CPU.
    Zstd,
    /// Uncompressed chunks.
    None,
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
    /// How the log's chunks are compressed.
    #[arg(long, value_enum, default_value_t = CompressionArg::Lz4)]
    pub compression: CompressionArg,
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

impl Args {
    /// The run the flags describe.
    fn request(&self) -> RunRequest {
        RunRequest {
            then: self.then.clone(),
            seed: self.seed,
            stop: Stop {
                nodes: self.nodes,
                iterations: self.iterations,
                time: self.time,
                until_solved: self.until_solved,
            },
            sets: self.set.clone(),
            stop_at: self.stop_at.clone(),
            switch_at: self.switch_at.clone(),
            live: self.live,
            config: self.config.clone(),
            clock: match self.clock {
                ClockArg::Wall => Clock::Wall,
                ClockArg::Logical => Clock::Logical,
            },
            query_every: self.query_every,
            compression: match self.compression {
                CompressionArg::Lz4 => Compression::Lz4,
                CompressionArg::Zstd => Compression::Zstd(1),
                CompressionArg::None => Compression::None,
            },
            ..RunRequest::new(self.planner.clone())
        }
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let out = match (&a.out, a.no_record) {
        (_, true) => None,
        (Some(out), false) => Some(out.as_path()),
        (None, false) => bail!("give -o FILE for the log, or --no-record"),
    };
    let request = a.request();
    // Flags are checked before the problem is loaded, and the output before anything runs.
    request.check()?;
    let problem = Problem::open(&a.problem)?;
    if let Some(out) = out {
        run_spec::check_output(&a.problem, &problem, out)?;
    }
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        // Ctrl-C, SIGTERM (what Slurm sends at a job's time limit) and SIGHUP stop planning;
        // the log is then finished with stop_reason "interrupted".
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let mut spec = request.spec(&problem, Some(interrupt))?;
    let began = std::time::Instant::now();
    let bar = Progress::start(&mut spec.cfg);
    let outcome = spec.run(out);
    bar.finish();
    let outcome = outcome
        .with_context(|| format!("recording {} on {}", spec.phases[0].info.name, problem.name))?;
    for line in outcome.describe(&spec, began.elapsed()) {
        eprintln!("{line}");
    }
    if let (Some(s), Some(p)) = (&outcome.summary, out) {
        eprintln!(
            "wrote {} ({} messages, {} bytes)",
            p.display(),
            s.messages,
            s.bytes
        );
    }
    if outcome.interrupted() {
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
