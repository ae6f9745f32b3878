//! The roadmap as the log built it, kept by the replay for what draws it (the roadmap figure,
//! the Foxglove view), so they take the replay's artefact instead of reading the log again.
//!
//! [`TraceFold`] leaves a [`Trace`] in [`Findings::artefacts`](crate::fold::Findings).

use crate::fold::{Findings, Fold, Model, Step, StepKind};
use planscope_schemas::RunStart;
use std::collections::BTreeMap;

/// A node as logged.
#[derive(Debug, Clone)]
pub struct TracedNode {
    /// Its configuration.
    pub config: Vec<f64>,
    /// Its tree (tree planners).
    pub tree: Option<u32>,
    /// Its log time.
    pub log_time: u64,
}

/// A witness-query attempt as logged.
#[derive(Debug, Clone)]
pub struct TracedQuery {
    /// The query's name.
    pub name: String,
    /// Its start configuration.
    pub start: Vec<f64>,
    /// Its goal configuration.
    pub goal: Vec<f64>,
    /// Whether this attempt solved it.
    pub solved: bool,
    /// The path's nodes (empty unless solved).
    pub path: Vec<u64>,
    /// Its log time.
    pub log_time: u64,
    /// Nodes in the roadmap when it was tried.
    pub after_nodes: u64,
}

/// The roadmap as the log built it, in log order.
#[derive(Debug, Clone)]
pub struct Trace {
    /// The log's `/run/start`.
    pub start: RunStart,
    /// The embedded problem's main file name and every file by name (none: not embedded).
    pub problem_files: Option<(String, BTreeMap<String, Vec<u8>>)>,
    /// Every node, by id.
    pub nodes: Vec<TracedNode>,
    /// Every added edge: its ends and the nodes in the roadmap when it was added.
    pub edges: Vec<(u32, u32, u64)>,
    /// Every witness-query attempt.
    pub queries: Vec<TracedQuery>,
    /// The log time of the log's last event.
    pub last_log_time: u64,
}

/// Keeps a [`Trace`] of the replay, left in [`Findings::artefacts`].
#[derive(Debug)]
pub struct TraceFold(Option<Trace>);

impl TraceFold {
    /// A trace of the log that started with `start`, with its embedded problem's files.
    pub fn new(
        start: RunStart,
        problem_files: Option<(String, BTreeMap<String, Vec<u8>>)>,
    ) -> TraceFold {
        TraceFold(Some(Trace {
            start,
            problem_files,
            nodes: Vec::new(),
            edges: Vec::new(),
            queries: Vec::new(),
            last_log_time: 0,
        }))
    }
}

impl Fold for TraceFold {
    fn steps(&self) -> &'static [StepKind] {
        &[StepKind::Node, StepKind::EdgeAdded, StepKind::Query]
    }

    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        let Some(t) = &mut self.0 else { return };
        let log_time = model.log_time;
        t.last_log_time = log_time;
        let nodes = t.nodes.len() as u64;
        match step {
            Step::Node { event, .. } => t.nodes.push(TracedNode {
                config: event.config.clone(),
                tree: event.tree,
                log_time,
            }),
            Step::EdgeAdded { from, to } => t.edges.push((from, to, nodes)),
            Step::Query(q) => t.queries.push(TracedQuery {
                name: q.name.clone(),
                start: q.start.clone(),
                goal: q.goal.clone(),
                solved: q.solved,
                path: if q.solved { q.path.clone() } else { Vec::new() },
                log_time,
                after_nodes: nodes,
            }),
            _ => {}
        }
    }

    fn finish(&mut self, model: &mut Model, out: &mut Findings) {
        if let Some(mut t) = self.0.take() {
            t.last_log_time = t.last_log_time.max(model.log_time);
            out.artefacts.insert(t);
        }
    }
}
