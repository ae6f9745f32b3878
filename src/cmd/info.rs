//! `planscope info`.

use planscope_analyzer::reader::{Item, LogReader};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The log.
    pub log: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut r = LogReader::open(&a.log)?;
    let mut end = None;
    while let Some(item) = r.next_item()? {
        if let Item::End(e) = item {
            end = Some(e);
        }
    }
    let s = &r.start;
    outln!("log:        {}", a.log.display());
    outln!(
        "planner:    {} {}",
        s.planner.name,
        serde_json::to_string(&s.planner.params)?
    );
    outln!(
        "problem:    {} ({} DOF, sha256 {})",
        s.problem.name,
        s.problem.dof,
        &s.problem.sha256[..12.min(s.problem.sha256.len())]
    );
    outln!("seed:       {}", s.seed);
    outln!("clock:      {:?}", s.clock);
    outln!("schema:     {}", s.schema_version);
    outln!(
        "truncated:  {}",
        if r.truncated {
            "yes (read up to the last complete chunk)"
        } else {
            "no"
        }
    );
    if let Some(e) = end {
        outln!("stopped:    {:?}", e.stop_reason);
    }
    outln!("topics:");
    for (t, n) in &r.counts {
        outln!("  {t:<12} {n}");
    }
    outln!("attachments:");
    for at in &r.attachments {
        outln!("  {} ({}, {} bytes)", at.name, at.media_type, at.data.len());
    }
    if r.truncated {
        eprintln!("warning: {}: log is truncated", a.log.display());
    }
    Ok(())
}
