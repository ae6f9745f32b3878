//! `planscope info`.

use planscope_analyzer::metrics::solutions::Solved;
use planscope_analyzer::reader::{Item, LogReader};
use planscope_schemas::{Clock, Event};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The log.
    pub log: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut r = LogReader::open(&a.log)?;
    let mut end = None;
    let mut solved = Solved::new(r.start.clock == Clock::Wall);
    let mut nodes = 0u64;
    let mut phases = Vec::new();
    while let Some(item) = r.next_item()? {
        match item {
            Item::End(e) => end = Some(e),
            Item::Event {
                event, log_time, ..
            } => match &event {
                Event::Sample(s) => solved.sample(s.checks),
                Event::Edge(e) => solved.motion(e.checks),
                Event::Query(q) => {
                    // The analysis checks a solved path's edges too; info, which keeps no
                    // roadmap, checks that its nodes exist.
                    if let Some(p) = q.path.iter().find(|&&p| p >= nodes) {
                        anyhow::bail!(
                            "{}: query '{}' is solved through node {p}, which the log has not added (it has {nodes} nodes there)",
                            a.log.display(),
                            q.name
                        );
                    }
                    solved.query(q, log_time)
                }
                Event::Node(_) => nodes += 1,
                Event::EdgeChecked(c) => solved.motion(c.checks),
                Event::NodeRemoved(r) => solved.motion(r.checks),
                Event::Growth(_) => {}
                Event::Phase(p) => phases.push(format!(
                    "{} from node {}{}",
                    p.planner,
                    p.nodes,
                    p.after_stage.as_ref().map_or(String::new(), |s| format!(
                        " ({s} at bin {})",
                        p.after_bin.unwrap_or(0)
                    ))
                )),
            },
        }
    }
    // The same warnings `analyze` shows (trailing data, a damaged summary, a cut chunk).
    for w in &r.warnings {
        eprintln!("warning: {}: {w}", a.log.display());
    }
    let (first, length, queries) = solved.finish();
    let s = &r.start;
    outln!("log:        {}", a.log.display());
    outln!(
        "planner:    {} {}",
        s.planner.name,
        super::common::params_text(&s.planner.params)
    );
    outln!(
        "problem:    {} ({} DOF, sha256 {})",
        s.problem.name,
        s.problem.dof,
        &s.problem.sha256[..12.min(s.problem.sha256.len())]
    );
    outln!("seed:       {}", s.seed);
    outln!("clock:      {}", super::common::word(&s.clock));
    outln!("schema:     {}", s.schema_version);
    outln!(
        "truncated:  {}",
        if r.truncated {
            "yes (read up to the last complete chunk)"
        } else {
            "no"
        }
    );
    if let Some(e) = &end {
        outln!("stopped:    {}", super::common::word(&e.stop_reason));
        if let Some(ns) = e.time.total_ns {
            outln!("time:       {:.3} s", ns as f64 * 1e-9);
        }
    }
    outln!("nodes:      {nodes}");
    if !phases.is_empty() {
        outln!("phases:     {}", phases.join("; "));
    }
    match (first, queries.is_empty()) {
        (_, true) => outln!("solved:     no witness queries"),
        (None, false) => outln!("solved:     no"),
        (Some(f), false) => {
            let secs = f.seconds.map_or(String::new(), |x| format!("{x:.3} s, "));
            outln!(
                "solved:     yes; first solution at {secs}{} nodes, {} checks; length {}",
                f.nodes,
                f.checks,
                length.map_or("?".into(), |l| format!("{l:.4}"))
            );
        }
    }
    outln!("topics:");
    for (t, n) in &r.counts() {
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
