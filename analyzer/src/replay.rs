//! The replay: one pass over the log in sequence order that rebuilds the roadmap from `/nodes`
//! and the added `/edges` and feeds every metric fold. A bin closes when the node after its
//! last arrives (so each node's connection attempts fall in the node's own bin), and once more
//! at the end of the log, so the last row always describes the whole log.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::metrics::diameters::Diameters;
use crate::metrics::node_class::{Classified, Classifier, NodeClass};
use crate::metrics::offline::Offline;
use crate::metrics::rate_of_change;
use crate::metrics::visibility::Visibility;
use crate::reader::{Item, LogReader, Message};
use crate::regions::Regions;
use crate::report::{file_sha256, Bin, NodeRow, Report};
use crate::roadmap::Roadmap;
use planscope_problems::cspace::{CSpace, Metric};
use planscope_schemas::{Clock, Event, GrowthOutcome};
use std::collections::BTreeMap;
use std::path::Path;

/// The C-space the log's `/run/start` describes (coordinates, bounds, metric), for the region
/// metrics' distances; `None` when the description is not one planscope knows.
fn logged_cspace(start: &planscope_schemas::RunStart) -> Option<CSpace> {
    let d = &start.distance;
    let metric = Metric::from_log(&d.metric, d.translation_weight, d.rotation_weight);
    CSpace::from_layout(&start.problem.dof_names, &start.problem.bounds, metric).ok()
}

/// A goal region: centre and radius.
type Goal = (Vec<f64>, f64);

/// The goal region (from `/run/start`; for 1.x logs, which do not carry it there, from the
/// embedded problem) and the offline tester for p > 0.
#[cfg(feature = "offline")]
fn problem_parts(r: &LogReader, config: &Config) -> Result<(Option<Goal>, Option<Offline>)> {
    use crate::metrics::offline::embedded_problem;
    let logged_goal = r
        .start
        .goal_region
        .as_ref()
        .map(|g| (g.center.clone(), g.radius));
    let problem = if config.needs_problem() {
        let why = format!("node.expansion_probability = {}", config.probability_text());
        Some(embedded_problem(r, &why)?)
    } else if logged_goal.is_none() && old_major(&r.start) {
        embedded_problem(r, "the goal region").ok()
    } else {
        None
    };
    let goal = logged_goal.or_else(|| {
        problem
            .as_ref()
            .and_then(|p| p.goal_region.as_ref().map(|g| (g.center.clone(), g.radius)))
    });
    let offline = if config.needs_problem() {
        problem.map(|problem| {
            Offline::new(
                problem,
                r.start.local_planner.resolution,
                config.node.expansion_probability,
                config.node.seed,
            )
        })
    } else {
        None
    };
    Ok((goal, offline))
}

/// Without the `offline` feature: the goal region from `/run/start` only, and p > 0 refused.
#[cfg(not(feature = "offline"))]
fn problem_parts(r: &LogReader, config: &Config) -> Result<(Option<Goal>, Option<Offline>)> {
    if config.needs_problem() {
        return Err(Error::Config(format!(
            "node.expansion_probability = {} needs offline tests, and this analyzer was built without its `offline` feature",
            config.probability_text()
        )));
    }
    let goal = r
        .start
        .goal_region
        .as_ref()
        .map(|g| (g.center.clone(), g.radius));
    Ok((goal, None))
}

/// Whether the log is of a contract version before `goal_region` was in `/run/start`.
#[cfg(feature = "offline")]
fn old_major(start: &planscope_schemas::RunStart) -> bool {
    planscope_schemas::major_version(&start.schema_version).is_some_and(|m| m < 2)
}

/// Messages handed from the reading thread to the fold at a time.
const READ_BATCH: usize = 1024;

/// Progress of a replay: bytes read of the file's length, and warnings. The library never
/// prints; the binary renders both.
pub trait Progress {
    /// Called now and then with bytes read so far and the file length.
    fn update(&mut self, read: u64, len: u64);

    /// Something the user should know that does not stop the analysis (e.g. a truncated log,
    /// which the report also marks). Ignored by default.
    fn warn(&mut self, message: &str) {
        let _ = message;
    }
}

impl Progress for () {
    fn update(&mut self, _: u64, _: u64) {}
}

struct State {
    g: Roadmap,
    classifier: Classifier,
    visibility: Visibility,
    diameters: Diameters,
    tree_mode: Option<bool>,
    configs: Vec<Vec<f64>>,
    keep_configs: bool,
    cur: Bin,
    class_totals: [u64; 4],
    bins: Vec<Bin>,
    nodes: Vec<NodeRow>,
    first_solved: BTreeMap<String, Option<u64>>,
    regions: Option<Regions>,
    diameter_every: crate::config::Every,
    diameter_bin: u64,
    /// First node inside the goal region: (samples drawn so far, nodes, log time).
    goal_reached: Option<(u64, u64, u64)>,
    /// Class and E(v) of each node once decided (for region statistics and groups).
    class_of: Vec<Option<NodeClass>>,
    expansion_of: Vec<Option<f64>>,
}

impl State {
    fn classified(&mut self, c: Classified) {
        let row = &mut self.nodes[c.node as usize];
        row.class = Some(c.class);
        row.expansion = c.expansion;
        row.component = c.component;
        row.offline_tests = c.offline_tests;
        let i = NodeClass::ALL
            .iter()
            .position(|&k| k == c.class)
            .unwrap_or(0);
        self.class_totals[i] += 1;
        self.class_of[c.node as usize] = Some(c.class);
        self.expansion_of[c.node as usize] = Some(c.expansion);
        if let Some(r) = &mut self.regions {
            r.classify(c.node, c.class);
            r.regroup(
                c.node,
                &self.visibility,
                &self.expansion_of,
                &self.configs,
                &self.class_of,
            );
        }
        // The node belongs to the bin it arrived in, which may already be closed only at
        // the very end (finish), where the current bin is still open.
        let b = row.bin as usize;
        if b == self.cur.bin as usize {
            self.cur.new_nodes[i] += 1;
        } else if let Some(bin) = self.bins.get_mut(b) {
            bin.new_nodes[i] += 1;
        }
    }

    /// A growth attempt at `node`.
    fn attempt(&mut self, node: u32, success: bool) {
        let first = self.visibility.attempt(node, success);
        if let Some(r) = &mut self.regions {
            if first {
                r.growth_site(node, &self.configs, &self.class_of);
            }
            // V_g moves a node between feature groups (regroup marks both); the other
            // families' statistics do not depend on it.
            r.regroup(
                node,
                &self.visibility,
                &self.expansion_of,
                &self.configs,
                &self.class_of,
            );
        }
    }

    fn close_bin(&mut self, last: bool) {
        if let Some(r) = &mut self.regions {
            let sites = self.visibility.sites();
            r.close_bin(
                self.cur.bin,
                &self.g,
                &self.class_of,
                &self.configs,
                sites,
                last,
            );
        }
        let every = self.diameter_every.at(self.g.len() as u64, 2500);
        if last || self.cur.bin.is_multiple_of(every) {
            self.diameters.update(&mut self.g);
            self.diameter_bin = self.cur.bin;
        }
        let (max, sum) = self.diameters.max_and_sum(&mut self.g);
        self.cur.diameter_bin = self.diameter_bin;
        let c = &mut self.cur;
        c.components = self.g.components();
        c.largest_component = match self.g.largest_root() {
            Some(r) => self.g.component_size(r) as u64,
            None => 0,
        };
        c.edges_added = self.g.edges();
        c.max_diameter = max;
        c.sum_diameter = sum;
        c.classified = self.class_totals;
        c.growth_sites = self.visibility.sites();
        c.visibility = self.visibility.distribution();
        c.queries_solved = self.first_solved.values().filter(|v| v.is_some()).count() as u64;
        self.bins.push(c.clone());
        c.bin += 1;
        c.new_nodes = [0; 4];
    }
}

/// Replays the log at `path` with the analysis `config`.
pub fn analyze(path: &Path, config: &Config) -> Result<Report> {
    analyze_with(path, config, &mut ())
}

/// [`analyze`], reporting progress.
pub fn analyze_with(path: &Path, config: &Config, progress: &mut dyn Progress) -> Result<Report> {
    analyze_on(path, config, progress, Reading::Thread, true)
}

/// Where the log is read and decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// On a thread of its own, a batch ahead of the fold: fastest for one log.
    Thread,
    /// In the calling thread: for many logs analyzed in parallel, where the cores are already
    /// busy and a second thread per log only adds hand-overs.
    Inline,
}

/// Batches of read messages, from a reading thread or read in place.
enum Source {
    Thread {
        rx: std::sync::mpsc::Receiver<Result<(Vec<Message>, u64)>>,
        handle: std::thread::JoinHandle<LogReader>,
    },
    Inline {
        r: Box<LogReader>,
        done: bool,
    },
}

/// Reads up to [`READ_BATCH`] messages, their JSON decoded if `decode`; `true` once the log
/// is exhausted.
fn read_batch(r: &mut LogReader, decode: bool) -> Result<(Vec<Message>, bool)> {
    let mut batch = Vec::with_capacity(READ_BATCH);
    while batch.len() < READ_BATCH {
        match r.next_message(decode)? {
            Some(m) => batch.push(m),
            None => return Ok((batch, true)),
        }
    }
    Ok((batch, false))
}

impl Source {
    /// `share_decoding`: the reading thread leaves every other batch's JSON to the fold
    /// thread. Decoding is most of the reading thread's work, so when the folds are light
    /// (no regions, no offline tests: the reader was the bottleneck, 1.35 G instructions
    /// against the folds' 0.35 G on a 3000-node Basic-PRM log) this splits it across the two.
    fn new(r: LogReader, reading: Reading, share_decoding: bool) -> Source {
        match reading {
            Reading::Inline => Source::Inline {
                r: Box::new(r),
                done: false,
            },
            Reading::Thread => {
                let (tx, rx) = std::sync::mpsc::sync_channel(4);
                let handle = std::thread::spawn(move || {
                    let mut r = r;
                    let mut batches = 0u64;
                    loop {
                        batches += 1;
                        let decode = !share_decoding || batches.is_multiple_of(2);
                        let (out, stop) = match read_batch(&mut r, decode) {
                            Ok((b, done)) => (Ok((b, r.bytes_read)), done),
                            Err(e) => (Err(e), true),
                        };
                        if tx.send(out).is_err() || stop {
                            return r;
                        }
                    }
                });
                Source::Thread { rx, handle }
            }
        }
    }

    fn next(&mut self) -> Option<Result<(Vec<Message>, u64)>> {
        match self {
            Source::Thread { rx, .. } => rx.recv().ok(),
            Source::Inline { done: true, .. } => None,
            Source::Inline { r, done } => Some(read_batch(r, true).map(|(b, end)| {
                *done = end;
                (b, r.bytes_read)
            })),
        }
    }

    /// The reader back, once every batch was taken (None: the reading thread panicked).
    fn finish(self) -> Option<LogReader> {
        match self {
            Source::Thread { rx, handle } => {
                drop(rx);
                handle.join().ok()
            }
            Source::Inline { r, .. } => Some(*r),
        }
    }
}

/// [`analyze_with`], choosing where the log is read, and whether per-region statistics (the
/// rows of `regions.csv`, box splits, memberships) are computed; without them the report still
/// has every bin, node class, visibility group count and coverage rate.
pub fn analyze_on(
    path: &Path,
    config: &Config,
    progress: &mut dyn Progress,
    reading: Reading,
    region_rows: bool,
) -> Result<Report> {
    let r = LogReader::open(path)?;
    // The log's hash for the report is a pass of its own over the file: on its own thread it
    // runs beside the reading and the folds (one of which leaves a core mostly idle) instead
    // of after them.
    let sha = {
        let path = path.to_path_buf();
        std::thread::Builder::new()
            .name("log-sha256".into())
            .spawn(move || file_sha256(&path))
    };
    let (goal, offline) = problem_parts(&r, config)?;
    let regions = config.regions.enabled.then(|| {
        let mut regions = Regions::new(
            &config.regions,
            logged_cspace(&r.start),
            r.start.planner.expansion_step,
            r.start.problem.dof_names.clone(),
            &r.start.problem.bounds,
        );
        regions.with_rows = region_rows;
        regions
    });
    let mut st = State {
        g: Roadmap::default(),
        keep_configs: offline.is_some() || regions.is_some(),
        classifier: Classifier::new(config.node.expansion_threshold, offline),
        visibility: Visibility::default(),
        diameters: Diameters::new(config.global.diameter, config.global.diameter_weight),
        tree_mode: None,
        configs: Vec::new(),
        cur: Bin::default(),
        class_totals: [0; 4],
        bins: Vec::new(),
        nodes: Vec::new(),
        first_solved: BTreeMap::new(),
        regions,
        diameter_every: config.global.diameter_every,
        diameter_bin: 0,
        class_of: Vec::new(),
        expansion_of: Vec::new(),
        goal_reached: None,
    };
    let mut run_end = None;
    let mut since_bin = 0;
    let log_err = |message: String| Error::Log {
        path: path.into(),
        message,
    };
    let file_len = r.file_len;
    let share_decoding = !config.regions.enabled && !config.needs_problem();
    let mut src = Source::new(r, reading, share_decoding);
    while let Some(batch) = src.next() {
        let (items, read) = batch?;
        progress.update(read, file_len);
        for item in items {
            let (sequence, log_time, event) = match item.decode(path)? {
                Item::End(e) => {
                    run_end = Some(e);
                    continue;
                }
                Item::Event {
                    sequence,
                    log_time,
                    event,
                } => (sequence, log_time, event),
            };
            st.cur.log_time = log_time;
            let n = st.g.len() as u64;
            let known = |id: u64, what: &str| {
                if id < n {
                    Ok(id as u32)
                } else {
                    Err(log_err(format!(
                        "message {sequence}: {what} names node {id}, which the log has not added"
                    )))
                }
            };
            match event {
                Event::Sample(s) => {
                    st.cur.samples += 1;
                    st.cur.valid_samples += s.valid as u64;
                    st.cur.checks += s.checks;
                    if let Some(r) = &mut st.regions {
                        r.sample(&s.config, s.valid);
                    }
                }
                Event::Node(node) => {
                    if node.node != n {
                        return Err(log_err(format!(
                        "message {sequence}: node {} arrives where node {n} was expected (ids must count up from 0)",
                        node.node
                    )));
                    }
                    if let Some(p) = node.parent {
                        known(p, "the node's parent")?;
                    }
                    let v = node.node as u32;
                    if let Some(c) = st.classifier.node(&mut st.g, v, &st.configs) {
                        st.classified(c);
                    }
                    if since_bin == config.bin_size {
                        since_bin = 0;
                        st.close_bin(false);
                    }
                    let tree = node.tree.is_some();
                    match st.tree_mode {
                        None => st.tree_mode = Some(tree),
                        Some(t) if t != tree => {
                            return Err(log_err(format!(
                            "message {sequence}: node {v} {} a tree, unlike the nodes before it",
                            if tree { "names" } else { "does not name" }
                        )))
                        }
                        _ => {}
                    }
                    // Trees other than the start tree (RRT-Connect's goal tree) start in the
                    // goal region: only the start tree, or a roadmap, reaching it counts.
                    let from_start = node.tree.is_none_or(|t| t == 0);
                    if let (None, Some((center, radius)), true) =
                        (st.goal_reached, &goal, from_start)
                    {
                        let d2: f64 = center
                            .iter()
                            .zip(&node.config)
                            .map(|(c, x)| (c - x) * (c - x))
                            .sum();
                        if d2 <= radius * radius {
                            st.goal_reached = Some((st.cur.samples, n + 1, log_time));
                        }
                    }
                    st.g.add_node();
                    st.visibility.add_node();
                    if st.keep_configs {
                        st.configs.push(node.config);
                    }
                    st.class_of.push(None);
                    st.expansion_of.push(None);
                    if let Some(r) = &mut st.regions {
                        r.node(v, &st.configs);
                    }
                    st.nodes.push(NodeRow {
                        node: node.node,
                        bin: st.cur.bin,
                        iteration: node.iteration,
                        tree: node.tree,
                        ..NodeRow::default()
                    });
                    st.cur.nodes += 1;
                    since_bin += 1;
                }
                Event::Edge(e) => {
                    st.cur.edges_tried += 1;
                    st.cur.checks += e.checks;
                    let from = known(e.from, "the edge's 'from'")?;
                    let Some(to) = e.to else {
                        if e.added {
                            return Err(log_err(format!(
                                "message {sequence}: edge marked added but has no 'to' node"
                            )));
                        }
                        continue;
                    };
                    let to = known(to, "the edge's 'to'")?;
                    if e.added && !e.success {
                        return Err(log_err(format!(
                            "message {sequence}: edge marked added but not successful"
                        )));
                    }
                    st.classifier.edge(&st.g, from, to, e.success, e.added);
                    if st.tree_mode == Some(false) {
                        st.attempt(from, e.success);
                        st.attempt(to, e.success);
                    }
                    if e.added {
                        st.g.add_edge(from, to, e.length);
                        if let Some(r) = &mut st.regions {
                            r.touch(from);
                            r.touch(to);
                        }
                    }
                }
                Event::Growth(gr) => {
                    let site = known(gr.site, "the growth's site")?;
                    st.attempt(site, gr.outcome != GrowthOutcome::Trapped);
                }
                Event::Query(q) => {
                    let e = st.first_solved.entry(q.name.clone()).or_insert(None);
                    if q.solved && e.is_none() {
                        *e = Some(q.nodes);
                    }
                }
            }
        }
    }
    let r = src
        .finish()
        .ok_or_else(|| log_err("the reading thread panicked".into()))?;
    if let Some(c) = st.classifier.finish(&mut st.g, &st.configs) {
        st.classified(c);
    }
    st.close_bin(true);
    progress.update(r.file_len, r.file_len);
    if r.truncated {
        progress.warn(&format!(
            "{}: log is truncated (no footer or no /run/end); analysed up to its last complete chunk",
            path.display()
        ));
    }

    // Rates of change and stages need the whole series.
    let k = config.global.window;
    let maxs: Vec<f64> = st.bins.iter().map(|b| b.max_diameter).collect();
    let sums: Vec<f64> = st.bins.iter().map(|b| b.sum_diameter).collect();
    let (dmax, dsum) = (
        rate_of_change::rates(&maxs, k),
        rate_of_change::rates(&sums, k),
    );
    let crossings = rate_of_change::crossings(&dmax, &dsum, &config.stages.thresholds);
    for (i, b) in st.bins.iter_mut().enumerate() {
        b.delta_max_diameter = dmax[i];
        b.delta_sum_diameter = dsum[i];
        b.stage = rate_of_change::stage(i, &crossings);
    }
    for row in st.nodes.iter_mut() {
        let (a, s, v) = st.visibility.of(row.node as u32);
        row.growth_attempts = a;
        row.growth_successes = s;
        row.visibility = v;
        if let Some(r) = st.regions.as_ref().filter(|r| r.with_rows) {
            let (f, c, gap, gain) = r.membership(row.node as u32);
            row.regions = [f, c, gap, gain];
        }
    }
    if let Some(r) = &st.regions {
        for (b, &(regions, sites)) in st.bins.iter_mut().zip(&r.coverage_per_bin) {
            b.coverage = Some((regions, sites));
        }
    }
    let offline = st.classifier.offline().map(|o| (o.tests, o.checks));
    let log_sha256 = match sha {
        Ok(handle) => handle
            .join()
            .map_err(|_| log_err("hashing thread panicked".into()))??,
        // No thread to be had: hash here.
        Err(_) => file_sha256(path)?,
    };
    Report::new(
        path,
        &r,
        log_sha256,
        config.clone(),
        st.bins,
        st.nodes,
        crossings,
        st.first_solved,
        run_end,
        offline,
        (st.diameters.recomputed, st.diameters.unproven),
        r.start.clock == Clock::Wall,
        st.regions,
        goal.map(|(center, radius)| crate::report::GoalRegionSummary {
            center,
            radius,
            reached: st
                .goal_reached
                .map(|(samples, nodes, log_time)| crate::report::GoalReached {
                    samples,
                    nodes,
                    log_time,
                }),
        }),
    )
}
