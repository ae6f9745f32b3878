//! `planscope-bench`: the speed figures of BENCHMARKS.md, each measured side by side in one run
//! (alternating the two sides, medians of several rounds), since the machines are noisy.
//!
//! A binary of its own so that the shipped `planscope` does not carry the benchmarks'
//! dependencies; run it as `cargo run --release -p planscope-bench -- WHAT`.

mod analyze;
mod collision;
mod encoding;
mod fcl;
mod heavy;
mod live;
mod nn;
mod peers;
mod plan;
mod record;
mod sweep;

use planscope_recorder::planners::{self, Params, PlannerInfo, RunConfig};
use planscope_recorder::Problem;
use std::time::{Duration, Instant};

/// A bundled problem, a planner with its defaults, and a run to `nodes` nodes with seed 1.
fn setup(
    planner: &str,
    problem: &str,
    nodes: u64,
) -> anyhow::Result<(Problem, &'static PlannerInfo, Params, RunConfig)> {
    let p = Problem::open(problem)?;
    let info = planners::planner(planner)?;
    let params = Params::resolve(info.name, info.params, &p, &[])?;
    let cfg = RunConfig {
        seed: 1,
        max_nodes: Some(nodes),
        ..RunConfig::default()
    };
    Ok((p, info, params, cfg))
}

/// The run of `info` (with `params`) on `p` under `cfg`, recorded to `out` (`None`: nothing
/// written) as `planscope record` runs it: through the study crate's `RunSpec`. The benchmarks
/// that measure a sink `RunSpec` does not take (the null and discarding recorders, a tee,
/// compression settings) call the recorder's `session` layer under it instead.
fn record(
    p: &Problem,
    info: &'static PlannerInfo,
    params: &Params,
    cfg: &RunConfig,
    clock: planscope_schemas::Clock,
    out: Option<&std::path::Path>,
) -> anyhow::Result<(
    planscope_schemas::RunEnd,
    Option<planscope_recorder::record::RecordSummary>,
)> {
    let spec = planscope_study::run_spec::RunSpec {
        problem: p,
        phases: vec![planners::PhasePlan {
            info,
            params: params.clone(),
        }],
        switch_at: None,
        stop_at: None,
        live: false,
        analysis: Default::default(),
        cfg: cfg.clone(),
        clock,
        compression: Default::default(),
    };
    let o = spec.run(out)?;
    Ok((o.end, o.summary))
}

/// Speed benchmarks of planscope (the figures of BENCHMARKS.md); build with --release.
#[derive(clap::Parser)]
#[command(name = "planscope-bench", version, about)]
struct Args {
    #[command(subcommand)]
    what: What,
}

// The same allocator as the shipped binary, so that the figures are the binary's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let a = <Args as clap::Parser>::parse();
    if let Err(e) = run(a) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

#[derive(clap::Subcommand)]
enum What {
    /// Collision checks and local-planner calls per second, ours beside raw parry queries.
    Collision(collision::Args),
    /// Collision checks on OMPL.app meshes beside FCL on the same triangles and poses.
    Fcl(fcl::Args),
    /// Planners on an OMPL.app problem beside OMPL's, seed by seed (needs bench/ompl).
    Plan(plan::Args),
    /// Nearest-neighbour queries beside OMPL's GNAT on the same points (needs bench/ompl).
    Nn(nn::Args),
    /// Recording overhead (MCAP vs --no-record), nodes per second and bytes per event.
    Record(record::Args),
    /// Analysis cost against recording, events per second against a bare read, p costs, big logs.
    Analyze(analyze::Args),
    /// The live analysis' cost on the planner thread (record --live / --stop-at).
    Live(live::Args),
    /// Sweep throughput with --jobs 2 against --jobs 1, and compare over many logs.
    Sweep(sweep::Args),
    /// A log's events encoded as JSON, the contract's protobuf, CBOR and MessagePack: time, bytes, zstd.
    Encoding(encoding::Args),
    /// Writes the heavy OMPL.app-style problems (.cfg and OBJ meshes) that fcl and plan use.
    Heavy(heavy::Args),
}

fn run(a: Args) -> anyhow::Result<()> {
    match a.what {
        What::Collision(a) => collision::run(a),
        What::Encoding(a) => encoding::run(a),
        What::Fcl(a) => fcl::run(a),
        What::Heavy(a) => heavy::run(a),
        What::Nn(a) => nn::run(a),
        What::Plan(a) => plan::run(a),
        What::Record(a) => record::run(a),
        What::Analyze(a) => analyze::run(a),
        What::Sweep(a) => sweep::run(a),
        What::Live(a) => live::run(a),
    }
}

/// CPU seconds (user + system) of this process's waited-for children so far, from
/// /proc/self/stat (clock ticks of 1/100 s).
pub(crate) fn children_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces) start after the last ')': the
    // state (field 3) first, so field k is token k - 3; cutime and cstime are fields 16 and 17.
    let rest: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let field = |k: usize| {
        rest.get(k - 3)
            .and_then(|x| x.parse::<u64>().ok())
            .unwrap_or(0)
    };
    (field(16) + field(17)) as f64 / 100.0
}

/// Times `f`.
fn time<T>(f: impl FnOnce() -> T) -> (Duration, T) {
    let t = Instant::now();
    let out = f();
    (t.elapsed(), out)
}

/// Median of durations (upper median for even counts).
fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v.get(v.len() / 2).copied().unwrap_or_default()
}
