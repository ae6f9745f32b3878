//! The replay as a stream: events in, one at a time, from a log file ([`crate::replay`]) or
//! from a planner as it runs; bins out as they close. It checks each event against what came
//! before (the invariants a recorder keeps), keeps the [`Model`] and feeds its list of
//! [`Fold`]s. A bin closes when the node after its last arrives (so each node's connection
//! attempts fall in the node's own bin), and once more at the end, so the last row always
//! describes the whole stream.

use crate::config::{Config, DiameterWeight};
use crate::fold::{Findings, Fold, Model, Step, StepKind};
use crate::metrics::counts::Counts;
use crate::metrics::diameters::Global;
use crate::metrics::node_class::{Classes, Classified, Classifier};
use crate::metrics::offline::Offline;
use crate::metrics::phases::Phases;
use crate::metrics::rate_of_change::Stages;
use crate::metrics::solutions::Solutions;
use crate::metrics::visibility::GrowthSites;
use crate::regions::Regions;
use crate::rows::{Bin, ExtraColumn, NodeRow};
use planscope_problems::cspace::{CSpace, Metric};
use planscope_schemas::{Clock, Event, GrowthOutcome, RunEnd, RunStart};
use std::fmt;

pub use crate::rows::{bin_of, closes_bin};

/// An event that breaks what the events before it established (e.g. an edge naming a node
/// never added).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidEvent {
    /// The event's sequence number.
    pub sequence: u32,
    /// Its topic.
    pub topic: &'static str,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for InvalidEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "message {} on {}: {}",
            self.sequence, self.topic, self.message
        )
    }
}

impl std::error::Error for InvalidEvent {}

/// What a replay needs besides the events: the run's `/run/start`, the analysis
/// configuration, and the parts that come from the problem.
pub struct Setup<'a> {
    /// The run's `/run/start`.
    pub start: &'a RunStart,
    /// The analysis configuration.
    pub config: &'a Config,
    /// Goal region (centre, radius), if the problem has one.
    pub goal: Option<(Vec<f64>, f64)>,
    /// Offline tests for p > 0.
    pub offline: Option<Offline>,
    /// Per-region rows and statistics (false: only coverage counts).
    pub region_rows: bool,
    /// Node classes (false: no node is classified, and p > 0 runs no offline test; for the live
    /// analysis, whose stages and view do not depend on them).
    pub classes: bool,
}

/// The C-space the log's `/run/start` describes (coordinates, bounds, metric), for the region
/// metrics' distances; `None` when the description is not one planscope knows.
fn logged_cspace(start: &RunStart) -> Option<CSpace> {
    let d = &start.distance;
    let metric = Metric::from_log(&d.metric, d.translation_weight, d.rotation_weight);
    CSpace::from_layout(&start.problem.dof_names, &start.problem.bounds, metric).ok()
}

/// A replay in progress.
pub struct Replay {
    model: Model,
    classifier: Option<Classifier>,
    folds: Vec<Box<dyn Fold>>,
    /// Per step kind, the folds that read it.
    readers: [Vec<usize>; StepKind::ALL.len()],
    bins: Vec<Bin>,
    bin_size: u64,
    keep_configs: bool,
    /// What an added edge weighs in the roadmap (`global.diameter_weight`).
    edge_weight: DiameterWeight,
    /// Values per configuration.
    coords: usize,
    tree_mode: Option<bool>,
    run_end: Option<RunEnd>,
    /// Phase events so far.
    phases: u32,
    /// The columns users' folds add, and how many each fold (by index) adds.
    extra_columns: Vec<ExtraColumn>,
    extra_counts: Vec<usize>,
}

impl Replay {
    /// A replay with planscope's folds, in the order their columns depend on each other (the
    /// stages read the bin's diameters).
    pub fn new(setup: Setup<'_>) -> Replay {
        let Setup {
            start,
            config,
            goal,
            offline,
            region_rows,
            classes,
        } = setup;
        let mut folds: Vec<Box<dyn Fold>> = vec![
            Box::new(Counts::new(start.clock == Clock::Wall)),
            Box::new(Classes::default()),
            Box::new(GrowthSites),
            Box::new(Global::new(&config.global)),
            Box::new(Stages::new(
                config.global.window,
                config.stages.thresholds,
                config.stages.rule,
            )),
            Box::new(Solutions::new(goal, start.clock == Clock::Wall)),
            Box::new(Phases::new(
                start,
                config.bin_size,
                config.global.window,
                config.stages.thresholds,
            )),
        ];
        if config.regions.enabled {
            let mut regions = Regions::new(
                &config.regions,
                logged_cspace(start),
                start.planner.expansion_step,
                start.problem.dof_names.clone(),
                &start.problem.bounds,
            );
            regions.with_rows = region_rows;
            folds.push(Box::new(regions));
        }
        let keep_configs = offline.is_some();
        let mut replay = Replay {
            model: Model::default(),
            classifier: classes.then(|| Classifier::new(config.node.expansion_threshold, offline)),
            folds: Vec::new(),
            readers: Default::default(),
            bins: Vec::new(),
            bin_size: config.bin_size,
            keep_configs,
            edge_weight: config.global.diameter_weight,
            coords: start.problem.dof_names.len(),
            tree_mode: None,
            run_end: None,
            phases: 0,
            extra_columns: Vec::new(),
            extra_counts: Vec::new(),
        };
        for f in folds {
            replay.add(f);
        }
        replay
    }

    fn add(&mut self, fold: Box<dyn Fold>) {
        self.keep_configs |= fold.needs_configs();
        let columns = fold.columns();
        self.extra_counts.push(columns.len());
        self.extra_columns.extend(columns);
        for &k in fold.steps() {
            self.readers[k as usize].push(self.folds.len());
        }
        self.folds.push(fold);
    }

    /// Adds a fold of the caller's after planscope's.
    pub fn with_fold(mut self, fold: Box<dyn Fold>) -> Replay {
        self.add(fold);
        self
    }

    /// The bins closed so far.
    pub fn bins(&self) -> &[Bin] {
        &self.bins
    }

    /// What the replay has built so far.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The run's `/run/end`.
    pub fn end(&mut self, end: RunEnd) {
        self.run_end = Some(end);
    }

    fn dispatch(&mut self, step: Step<'_>) {
        for &i in &self.readers[step.kind() as usize] {
            self.folds[i].step(&mut self.model, step);
        }
    }

    fn classified(&mut self, c: Classified) {
        let i = c.node as usize;
        self.model.class_of[i] = Some(c.class);
        self.model.expansion_of[i] = Some(c.expansion);
        self.dispatch(Step::Classified(&c));
    }

    /// Before an edge or a node leaves the graph: the node whose connections are still being
    /// logged is classified now, on the graph as it stands (its class counts components
    /// before and after its edges, and its neighbours' edges before it, which a removal would
    /// change under it).
    fn before_removal(&mut self) {
        let model = &mut self.model;
        let c =
            (self.classifier.as_mut()).and_then(|cl| cl.finish(&mut model.roadmap, &model.configs));
        if let Some(c) = c {
            self.classified(c);
        }
    }

    fn attempt(&mut self, node: u32, success: bool) {
        let first = self.model.visibility.attempt(node, success);
        self.dispatch(Step::Attempt { node, first });
    }

    fn close_bin(&mut self, last: bool) {
        let mut bin = Bin {
            bin: self.model.bin,
            ..Bin::default()
        };
        for (f, &extra) in self.folds.iter_mut().zip(&self.extra_counts) {
            let before = bin.extra.len();
            f.close_bin(&mut self.model, &mut bin, last);
            // Each fold's cells land under its own columns, whatever it pushed.
            bin.extra.resize(before + extra, f64::NAN);
        }
        self.bins.push(bin);
        self.model.bin += 1;
    }

    /// One event, in sequence order.
    pub fn push(
        &mut self,
        sequence: u32,
        log_time: u64,
        event: &Event,
    ) -> Result<(), InvalidEvent> {
        self.model.log_time = log_time;
        let n = self.model.roadmap.len() as u64;
        let topic = event.topic();
        let invalid = |message: String| InvalidEvent {
            sequence,
            topic,
            message,
        };
        let coords = self.coords;
        let config = |q: &[f64], what: &str| {
            if q.len() != coords {
                Err(invalid(format!(
                    "{what} config has {} values for the {coords} coordinates of /run/start",
                    q.len()
                )))
            } else if let Some(i) = q.iter().position(|x| !x.is_finite()) {
                Err(invalid(format!(
                    "{what} config has the non-finite value {} at coordinate {i}",
                    q[i]
                )))
            } else {
                Ok(())
            }
        };
        let known = |id: u64, what: &str| {
            if id < n {
                Ok(id as u32)
            } else {
                Err(invalid(format!(
                    "{what} names node {id}, which the log has not added"
                )))
            }
        };
        match event {
            Event::Sample(s) => {
                config(&s.config, "the sample's")?;
                self.dispatch(Step::Sample(s))
            }
            Event::Node(node) => {
                if node.node != n {
                    return Err(invalid(format!(
                        "node {} arrives where node {n} was expected (ids must count up from 0)",
                        node.node
                    )));
                }
                if let Some(p) = node.parent {
                    known(p, "the node's parent")?;
                }
                config(&node.config, "the node's")?;
                let v = n as u32;
                let model = &mut self.model;
                let c = (self.classifier.as_mut())
                    .and_then(|cl| cl.node(&mut model.roadmap, v, &model.configs));
                if let Some(c) = c {
                    self.classified(c);
                }
                if closes_bin(n, self.bin_size) {
                    self.close_bin(false);
                }
                let tree = node.tree.is_some();
                match self.tree_mode {
                    None => self.tree_mode = Some(tree),
                    Some(t) if t != tree => {
                        return Err(invalid(format!(
                            "node {v} {} a tree, unlike the nodes before it",
                            if tree { "names" } else { "does not name" }
                        )))
                    }
                    _ => {}
                }
                let m = &mut self.model;
                m.roadmap.add_node();
                m.visibility.add_node();
                if self.keep_configs {
                    m.configs.push(node.config.clone());
                }
                m.class_of.push(None);
                m.expansion_of.push(None);
                m.nodes.push(NodeRow {
                    node: node.node,
                    bin: m.bin,
                    iteration: node.iteration,
                    tree: node.tree,
                    ..NodeRow::default()
                });
                self.dispatch(Step::Node { id: v, event: node });
            }
            Event::Edge(e) => {
                let from = known(e.from, "the edge's 'from'")?;
                let to = match e.to {
                    Some(to) => Some(known(to, "the edge's 'to'")?),
                    None if e.added => {
                        return Err(invalid("edge marked added but has no 'to' node".into()))
                    }
                    None => None,
                };
                if let Some(gone) = std::iter::once(from)
                    .chain(to)
                    .find(|&v| !self.model.roadmap.is_alive(v))
                {
                    return Err(invalid(format!(
                        "the edge names node {gone}, which was removed"
                    )));
                }
                if e.added && !e.success {
                    return Err(invalid("edge marked added but not successful".into()));
                }
                if !(e.length.is_finite() && e.length >= 0.0) {
                    return Err(invalid(format!(
                        "edge length {} (must be finite and >= 0)",
                        e.length
                    )));
                }
                self.dispatch(Step::Edge { from, to, event: e });
                let Some(to) = to else { return Ok(()) };
                if let Some(cl) = &mut self.classifier {
                    cl.edge(&self.model.roadmap, from, to, e.success, e.added);
                }
                if self.tree_mode == Some(false) {
                    self.attempt(from, e.success);
                    self.attempt(to, e.success);
                }
                if e.added {
                    let w = self.edge_weight.edge(e.length, e.checks);
                    self.model.roadmap.add_edge(from, to, w);
                    self.dispatch(Step::EdgeAdded { from, to });
                }
            }
            Event::EdgeChecked(c) => {
                let from = known(c.from, "the checked edge's 'from'")?;
                let to = known(c.to, "the checked edge's 'to'")?;
                if !self.model.roadmap.has_edge(from, to) {
                    return Err(invalid(format!(
                        "edge {from}-{to} is checked, but no edge joins them"
                    )));
                }
                if !c.valid {
                    self.before_removal();
                    self.model.roadmap.remove_edge(from, to);
                }
                self.dispatch(Step::EdgeChecked { from, to, event: c });
            }
            Event::NodeRemoved(r) => {
                let id = known(r.node, "the removed node")?;
                if !self.model.roadmap.is_alive(id) {
                    return Err(invalid(format!("node {id} is removed twice")));
                }
                self.before_removal();
                let former = self.model.roadmap.remove_node(id);
                self.dispatch(Step::NodeRemoved {
                    id,
                    former: &former,
                    event: r,
                });
            }
            Event::Growth(g) => {
                let site = known(g.site, "the growth's site")?;
                self.attempt(site, g.outcome != GrowthOutcome::Trapped);
            }
            Event::Query(q) => {
                // A solved query's claim is checked against the roadmap replayed so far: its
                // path's nodes exist and each step is an edge added before it. A log that
                // claims otherwise is refused, as any other broken invariant: reporting the
                // query unsolved would silently rewrite what the planner said.
                if q.solved {
                    if q.path.is_empty() {
                        return Err(invalid(format!(
                            "query '{}' is solved with an empty path",
                            q.name
                        )));
                    }
                    let mut prev = None;
                    for &p in &q.path {
                        let v = known(p, "the query's path")?;
                        if let Some(u) = prev {
                            if u != v && !self.model.roadmap.neighbours(u).contains(&v) {
                                return Err(invalid(format!(
                                    "query '{}' is solved through nodes {u} and {v}, which no added edge joins",
                                    q.name
                                )));
                            }
                        }
                        prev = Some(v);
                    }
                    if let Some(l) = q.length {
                        if !(l.is_finite() && l >= 0.0) {
                            return Err(invalid(format!(
                                "query '{}' has length {l} (must be finite and >= 0)",
                                q.name
                            )));
                        }
                    }
                }
                self.dispatch(Step::Query(q))
            }
            Event::Phase(p) => {
                if p.phase != self.phases {
                    return Err(invalid(format!(
                        "phase {} arrives where phase {} was expected (phases count up from 0)",
                        p.phase, self.phases
                    )));
                }
                if p.nodes != n {
                    return Err(invalid(format!(
                        "phase {} says it starts at node {}, but the log has {n} nodes",
                        p.phase, p.nodes
                    )));
                }
                self.phases += 1;
                self.dispatch(Step::Phase(p))
            }
        }
        Ok(())
    }

    /// Ends the stream: classifies the last node, closes the last bin and collects every
    /// fold's findings.
    pub fn finish(mut self) -> Findings {
        self.before_removal();
        self.close_bin(true);
        let mut out = Findings {
            bins: std::mem::take(&mut self.bins),
            nodes: std::mem::take(&mut self.model.nodes),
            offline_tests: (self.classifier.as_ref())
                .and_then(|cl| cl.offline())
                .map(|o| (o.tests, o.checks)),
            run_end: self.run_end.take(),
            extra_columns: std::mem::take(&mut self.extra_columns),
            ..Findings::default()
        };
        for f in &mut self.folds {
            f.finish(&mut self.model, &mut out);
        }
        out
    }
}
