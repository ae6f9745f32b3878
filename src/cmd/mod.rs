//! One module per subcommand.

/// `println!` to stdout that returns the write's error (a closed pipe ends the command quietly
/// in `main`, as `planscope check ... | head` expects) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($t)*)?;
    }};
}

/// `print!` to stdout, returning the write's error (see [`outln`]).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($t)*)?;
    }};
}

mod analyze;
mod check;
mod common;
mod compare;
mod demo;
mod export;
mod info;
mod list;
mod record;
mod sweep;

use clap::{Parser, Subcommand};

/// Record sampling-based motion-planner runs to MCAP logs and analyze them offline.
#[derive(Parser)]
#[command(name = "planscope", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a planner on a problem and record every event to an MCAP log.
    Record(record::Args),
    /// Replay logs and compute metrics.
    Analyze(analyze::Args),
    /// Record every run of a sweep manifest (problems x planners x seeds), in parallel.
    Sweep(sweep::Args),
    /// Analyze many logs (or sweep folders) and compare them per problem, planner and parameters.
    Compare(compare::Args),
    /// Write logs in other tools' formats (OMPL's benchmark log, a Foxglove view).
    #[command(subcommand)]
    Export(export::Command),
    /// Show what a log holds: planner, problem, seed, counts per topic, attachments.
    Info(info::Args),
    /// Record a bundled problem with a default planner, analyze it, and say where the outputs are.
    Demo(demo::Args),
    /// List the bundled problems.
    Problems,
    /// List the planners with their parameters.
    Planners,
    /// Check states (and the motions between them) for validity.
    Check(check::Args),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Record(a) => record::run(a),
        Command::Analyze(a) => analyze::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Export(c) => export::run(c),
        Command::Info(a) => info::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Problems => list::problems(),
        Command::Planners => list::planners(),
        Command::Check(a) => check::run(a),
    }
}
