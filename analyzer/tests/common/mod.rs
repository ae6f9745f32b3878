//! Hand-built logs on planar-point, shared by the analyzer's test binaries.
#![allow(dead_code)]

use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use planscope_analyzer::report::Report;
use planscope_recorder::planners::{self, Params};
use planscope_recorder::record::McapOptions;
use planscope_recorder::record::Recorder;
use planscope_recorder::{session, Problem};
use planscope_schemas::*;
use std::collections::BTreeMap;
use std::path::PathBuf;

pub struct Log {
    _dir: tempfile::TempDir,
    pub path: PathBuf,
}

/// A log of `events` on planar-point, with or without its problem attached.
pub fn log(events: Vec<Event>, attach: bool) -> Log {
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hand.mcap");
    let att = if attach {
        session::attachments(&problem)
    } else {
        vec![]
    };
    let mut rec = McapOptions::new()
        .clock(Clock::Logical)
        .create(&path, &start, &att, BTreeMap::new())
        .unwrap();
    for e in events {
        rec.record(e);
    }
    let end = RunEnd {
        stop_reason: StopReason::Nodes,
        counts: Counts {
            iterations: 0,
            samples: 0,
            nodes: 0,
            edges: 0,
            edges_added: 0,
            growth: 0,
            queries: 0,
            checks: 0,
        },
        time: Timing {
            sampling_ns: None,
            connection_ns: None,
            neighbour_ns: None,
            total_ns: None,
        },
    };
    rec.finish(end).unwrap();
    Log { _dir: dir, path }
}

pub fn node(id: u64, config: [f64; 2]) -> Event {
    Event::Node(NodeAdded {
        node: id,
        sample: None,
        iteration: id,
        config: config.to_vec(),
        tree: None,
        parent: None,
    })
}

/// A local-planner call between two nodes; successful ones are added.
pub fn edge(from: u64, to: u64, success: bool) -> Event {
    Event::Edge(EdgeAttempt {
        from,
        to: Some(to),
        target: None,
        success,
        added: success,
        checks: 1,
        length: 1.0,
        iteration: 0,
        purpose: "connect".into(),
        unchecked: false,
    })
}

/// An edge placed unchecked (a lazy planner's).
pub fn lazy_edge(from: u64, to: u64) -> Event {
    Event::Edge(EdgeAttempt {
        from,
        to: Some(to),
        target: None,
        success: true,
        added: true,
        checks: 0,
        length: 1.0,
        iteration: 0,
        purpose: "connect".into(),
        unchecked: true,
    })
}

/// A lazy planner's check of an unchecked edge.
pub fn checked(from: u64, to: u64, valid: bool) -> Event {
    Event::EdgeChecked(EdgeChecked {
        from,
        to,
        valid,
        checks: 3,
        iteration: 0,
        purpose: "path".into(),
    })
}

/// A node taken out with its edges.
pub fn removed(node: u64) -> Event {
    Event::NodeRemoved(NodeRemoved {
        node,
        checks: 1,
        iteration: 0,
        purpose: "invalid".into(),
    })
}

pub fn run(events: Vec<Event>, sets: &[&str]) -> Report {
    let l = log(events, true);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    analyze(&l.path, &Config::load(None, &sets).unwrap()).unwrap()
}

/// A sample at `config`.
pub fn sample(id: u64, config: [f64; 2], valid: bool) -> Event {
    Event::Sample(Sample {
        id,
        iteration: id,
        config: config.to_vec(),
        valid,
        purpose: "node".into(),
        checks: 1,
    })
}

/// Analyzes `events` (problem attached) with `sets`, returning the report.
pub fn run_with(events: Vec<Event>, sets: &[String]) -> Report {
    let l = log(events, true);
    analyze(&l.path, &Config::load(None, sets).unwrap()).unwrap()
}
