//! `planscope`: record sampling-based motion-planner runs to MCAP logs and analyze them offline.

mod cmd;

use clap::Parser;

fn main() {
    let cli = cmd::Cli::parse();
    if let Err(e) = cmd::run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
