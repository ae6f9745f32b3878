//! The state every planner shares during a run (the RNG, the graph, id counters, phase timers)
//! and the calls that both act and record: a planner does nothing to the graph that the log
//! does not see.

use super::stop_rules::{FirstSolution, RunConfig};
use super::witness_queries::WitnessQueries;
use crate::record::{EventKind, LiveView, Recorder};
use crate::Problem;
use planscope_problems::local_planner::Motion;
use planscope_problems::nn;
use planscope_problems::union_find::UnionFind;
use planscope_schemas::{
    Counts, EdgeAttempt, Event, GrowthAttempt, GrowthOutcome, NodeAdded, PhaseStarted, RunEnd,
    Sample, Stage, StopReason, Timing,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// The phases whose time `/run/end` reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Drawing and checking samples.
    Sampling,
    /// Local planning.
    Connection,
    /// Nearest-neighbour search.
    Neighbour,
}

/// Where a motion goes: a node, or a configuration that is not one (yet).
#[derive(Clone, Copy)]
pub(super) enum To<'t> {
    Node(usize),
    Config(&'t [f64]),
}

/// The shared state of a run.
pub struct Ctx<'a, R: Recorder> {
    /// The problem.
    pub problem: &'a Problem,
    /// The run's one RNG.
    pub rng: ChaCha8Rng,
    /// Node configurations by id.
    pub(super) nodes: Vec<Vec<f64>>,
    /// Nearest-neighbour index over `nodes`.
    index: nn::NnIndex,
    /// One index per tree over that tree's nodes: a search of the whole index that skips the
    /// other trees' nodes would visit them all.
    tree_index: Vec<nn::NnIndex>,
    /// Tree of each node (tree planners).
    pub(super) tree_of: Vec<Option<u32>>,
    /// Adjacency with edge weights: the edges whose motions were checked.
    pub(super) adj: Vec<Vec<(usize, f64)>>,
    /// Edges a lazy planner placed unchecked and has not checked yet, with their lengths: in
    /// the log's graph, not in `adj` (so components, witness queries and `neighbours` see
    /// checked edges only).
    pub(super) lazy: Vec<Vec<(usize, f64)>>,
    /// Connected components.
    pub(super) uf: UnionFind,
    /// Current iteration.
    pub iteration: u64,
    pub(super) rec: R,
    cfg: &'a RunConfig,
    pub(super) counts: Counts,
    next_sample: u64,
    started: Instant,
    t_sampling: Duration,
    t_connection: Duration,
    t_neighbour: Duration,
    pub(crate) queries: WitnessQueries,
    /// Set when a motion was given up for an interrupt or the time limit: the run ends, with
    /// the totals as of that moment, and nothing after it is recorded (a planner would go on
    /// with the abandoned motion counted as blocked, which the log must not claim).
    abandoned: Option<(StopReason, Counts)>,
    /// The final witness queries run after the time limit: only an interrupt stops them.
    finishing: bool,
}

impl<'a, R: Recorder> Ctx<'a, R> {
    /// A fresh run.
    pub fn new(problem: &'a Problem, cfg: &'a RunConfig, rec: R) -> Self {
        Ctx {
            problem,
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            nodes: Vec::new(),
            index: nn::NnIndex::new(),
            tree_index: Vec::new(),
            tree_of: Vec::new(),
            adj: Vec::new(),
            lazy: Vec::new(),
            uf: UnionFind::default(),
            iteration: 0,
            rec,
            cfg,
            counts: Counts::default(),
            next_sample: 0,
            started: Instant::now(),
            t_sampling: Duration::ZERO,
            t_connection: Duration::ZERO,
            t_neighbour: Duration::ZERO,
            queries: WitnessQueries::new(problem.queries.len()),
            abandoned: None,
            finishing: false,
        }
    }

    /// Runs `f`, adding its time to `phase` (when the run measures time).
    pub fn timed<T>(&mut self, phase: Phase, f: impl FnOnce(&mut Self) -> T) -> T {
        if !self.cfg.timing {
            return f(self);
        }
        let t = Instant::now();
        let out = f(self);
        let d = t.elapsed();
        match phase {
            Phase::Sampling => self.t_sampling += d,
            Phase::Connection => self.t_connection += d,
            Phase::Neighbour => self.t_neighbour += d,
        }
        out
    }

    /// Records `event` unless the run was cut short by an abandoned motion.
    pub(super) fn emit(&mut self, kind: EventKind, event: impl FnOnce() -> Event) {
        if self.abandoned.is_none() {
            self.rec.emit(kind, event);
        }
    }

    /// The motion from node `from` to `to`, timed as connection, given up when an interrupt
    /// arrives or (while planning) the time limit passes; a given-up motion reads as blocked,
    /// and ends the run (see `abandoned`).
    pub(super) fn motion(&mut self, from: usize, to: To<'_>) -> Motion {
        let a = &self.nodes[from];
        let b = match to {
            To::Node(n) => &self.nodes[n],
            To::Config(c) => c,
        };
        if self.abandoned.is_some() {
            let length = self.problem.distance(a, b);
            return Motion {
                success: false,
                checks: 0,
                length,
            };
        }
        let interrupt = self.cfg.interrupt.as_deref();
        let deadline = (!self.finishing)
            .then(|| self.cfg.max_time.map(|t| self.started + t))
            .flatten();
        let mut why = None;
        let stop = || {
            why = if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                Some(StopReason::Interrupted)
            } else if deadline.is_some_and(|d| Instant::now() >= d) {
                Some(StopReason::Time)
            } else {
                None
            };
            why.is_some()
        };
        let t = self.cfg.timing.then(Instant::now);
        let result = self.problem.motion_until(a, b, stop);
        if let Some(t) = t {
            self.t_connection += t.elapsed();
        }
        result.unwrap_or_else(|m| {
            let reason = why.unwrap_or(StopReason::Interrupted);
            self.abandoned = Some((reason, self.counts.clone()));
            m
        })
    }

    /// Checks `config`, records it as a sample drawn for `purpose`, returns (sample id, valid).
    pub fn sample(&mut self, config: &[f64], purpose: &'static str) -> (u64, bool) {
        let (valid, checks) = self.timed(Phase::Sampling, |c| c.problem.check(config));
        let id = self.next_sample;
        self.next_sample += 1;
        self.counts.samples += 1;
        self.counts.checks += checks;
        let iteration = self.iteration;
        self.emit(EventKind::Sample, || {
            Event::Sample(Sample {
                id,
                iteration,
                config: config.to_vec(),
                valid,
                purpose: purpose.into(),
                checks,
            })
        });
        (id, valid)
    }

    /// Adds a node; `sample` is the sample it came from (None for motion-made tree nodes).
    pub fn add_node(
        &mut self,
        config: Vec<f64>,
        sample: Option<u64>,
        tree: Option<u32>,
        parent: Option<usize>,
    ) -> usize {
        let id = self.nodes.len();
        let iteration = self.iteration;
        self.emit(EventKind::Node, || {
            Event::Node(NodeAdded {
                node: id as u64,
                sample,
                iteration,
                config: config.clone(),
                tree,
                parent: parent.map(|p| p as u64),
            })
        });
        self.nodes.push(config);
        self.index.insert(&self.problem.cspace, &self.nodes, id);
        if let Some(t) = tree {
            let t = t as usize;
            if self.tree_index.len() <= t {
                self.tree_index.resize_with(t + 1, nn::NnIndex::new);
            }
            self.tree_index[t].insert(&self.problem.cspace, &self.nodes, id);
        }
        self.tree_of.push(tree);
        self.adj.push(Vec::new());
        self.lazy.push(Vec::new());
        self.uf.push();
        self.counts.nodes += 1;
        self.cfg.publish(self.counts.nodes);
        id
    }

    /// Tries the motion from node `from` to node `to`; adds the edge when `add` and it succeeds.
    pub fn try_edge(&mut self, from: usize, to: usize, purpose: &'static str, add: bool) -> bool {
        let m = self.motion(from, To::Node(to));
        let added = add && m.success;
        if added {
            self.link(from, to, m.length);
        }
        self.counts.edges += 1;
        self.counts.checks += m.checks;
        let iteration = self.iteration;
        self.emit(EventKind::Edge, || {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: Some(to as u64),
                target: None,
                success: m.success,
                added,
                checks: m.checks,
                length: m.length,
                iteration,
                purpose: purpose.into(),
                unchecked: false,
            })
        });
        m.success
    }

    /// Tries the motion from node `from` to a configuration that is not a node (yet).
    pub fn try_motion(
        &mut self,
        from: usize,
        target: &[f64],
        purpose: &'static str,
    ) -> (bool, f64) {
        let m = self.motion(from, To::Config(target));
        self.counts.edges += 1;
        self.counts.checks += m.checks;
        let iteration = self.iteration;
        self.emit(EventKind::Edge, || {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: None,
                target: Some(target.to_vec()),
                success: m.success,
                added: false,
                checks: m.checks,
                length: m.length,
                iteration,
                purpose: purpose.into(),
                unchecked: false,
            })
        });
        (m.success, m.length)
    }

    /// Tree growth: checks the motion from node `from` to `target` and `target` itself; when
    /// both are free, `target` becomes a child of `from` in `from`'s tree, joined by an added
    /// edge. The edge attempt is recorded after the node so that it names it.
    pub fn extend_to(
        &mut self,
        from: usize,
        target: &[f64],
        purpose: &'static str,
    ) -> Option<usize> {
        let mut m = self.motion(from, To::Config(target));
        if m.success && self.abandoned.is_none() {
            m.checks += 1;
            m.success = self.timed(Phase::Connection, |c| c.problem.is_valid(target));
        }
        self.counts.edges += 1;
        self.counts.checks += m.checks;
        let node = m.success.then(|| {
            let tree = self.tree_of[from];
            let n = self.add_node(target.to_vec(), None, tree, Some(from));
            self.link(from, n, m.length);
            n
        });
        let iteration = self.iteration;
        self.emit(EventKind::Edge, || {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: node.map(|n| n as u64),
                target: node.is_none().then(|| target.to_vec()),
                success: m.success,
                added: node.is_some(),
                checks: m.checks,
                length: m.length,
                iteration,
                purpose: purpose.into(),
                unchecked: false,
            })
        });
        node
    }

    /// Node configurations by id. The graph is the context's own, changed only through
    /// [`Ctx::add_node`], [`Ctx::try_edge`] and the other recording calls, so the log and the
    /// graph the planner reads never disagree.
    pub fn nodes(&self) -> &[Vec<f64>] {
        &self.nodes
    }

    /// The configuration of node `n`.
    pub fn node(&self, n: usize) -> &[f64] {
        &self.nodes[n]
    }

    /// The tree node `n` belongs to (tree planners; `None` for a roadmap's node).
    pub fn tree_of(&self, n: usize) -> Option<u32> {
        self.tree_of[n]
    }

    /// Node `n`'s neighbours in the graph, with the edges' weights.
    pub fn neighbours(&self, n: usize) -> &[(usize, f64)] {
        &self.adj[n]
    }

    /// Whether nodes `a` and `b` are in one connected component.
    pub fn connected(&mut self, a: usize, b: usize) -> bool {
        self.uf.find(a) == self.uf.find(b)
    }

    /// A representative of node `n`'s connected component (the same for every node of it until
    /// an edge joins it to another).
    pub fn component(&mut self, n: usize) -> usize {
        self.uf.find(n)
    }

    /// A configuration at distance `d` from node `n` in a random direction, from the run's RNG
    /// ([`planscope_problems::CSpace::random_near`]).
    pub fn random_near(&mut self, n: usize, d: f64) -> Vec<f64> {
        self.problem
            .cspace
            .random_near(&self.nodes[n], d, &mut self.rng)
    }

    /// Adds the edge `a`-`b` to the graph (its attempt already recorded).
    pub fn link(&mut self, a: usize, b: usize, w: f64) {
        self.adj[a].push((b, w));
        self.adj[b].push((a, w));
        self.queries.edge_added(a, b, w);
        self.uf.union(a, b);
        self.counts.edges_added += 1;
    }

    /// Records a tree growth attempt.
    pub fn growth(
        &mut self,
        site: usize,
        target: &[f64],
        outcome: GrowthOutcome,
        new_node: Option<usize>,
        step: f64,
    ) {
        self.counts.growth += 1;
        let iteration = self.iteration;
        let tree = self.tree_of[site];
        self.emit(EventKind::Growth, || {
            Event::Growth(GrowthAttempt {
                site: site as u64,
                tree,
                target: target.to_vec(),
                outcome,
                new_node: new_node.map(|n| n as u64),
                step,
                iteration,
            })
        });
    }

    /// The `k` nearest nodes to `q` (skipping by predicate), timed as neighbour search.
    pub fn k_nearest(
        &mut self,
        q: &[f64],
        k: usize,
        skip: impl Fn(usize) -> bool,
    ) -> Vec<(usize, f64)> {
        let (cs, nodes) = (&self.problem.cspace, &self.nodes);
        if !self.cfg.timing {
            return self.index.k_nearest(cs, nodes, q, k, skip);
        }
        let t = Instant::now();
        let out = self.index.k_nearest(cs, nodes, q, k, skip);
        self.t_neighbour += t.elapsed();
        out
    }

    /// The node of `tree` nearest to `q`, timed as neighbour search.
    pub fn nearest_in_tree(&mut self, q: &[f64], tree: u32) -> Option<(usize, f64)> {
        let cs = &self.problem.cspace;
        let t = self.cfg.timing.then(Instant::now);
        let out = self
            .tree_index
            .get(tree as usize)
            .and_then(|ix| ix.k_nearest(cs, &self.nodes, q, 1, |_| false).pop());
        if let Some(t) = t {
            self.t_neighbour += t.elapsed();
        }
        out
    }

    /// Whether a stop rule holds; also tries witness queries every bin (every
    /// [`RunConfig::query_every`] new nodes).
    pub fn should_stop(&mut self) -> Option<StopReason> {
        if let Some((reason, _)) = &self.abandoned {
            return Some(*reason);
        }
        if self.rec.failed() {
            // Nothing more can be kept; the recorder reports why when it is finished.
            return Some(StopReason::Interrupted);
        }
        if self.rec.stop_requested() {
            return Some(StopReason::Stage);
        }
        let n = self.nodes.len() as u64;
        if n >= self.queries.last_round_nodes + self.cfg.query_every || self.trees_just_joined() {
            self.queries.last_round_nodes = n;
            self.try_queries();
        }
        self.cfg
            .stop_reason(n, self.iteration, self.started, self.queries.all_solved())
    }

    /// The learning stage the run (in a switching run: the current phase, over its own bins) is
    /// in, when the recorder analyzes the events live (`record --live`, `--stop-at`,
    /// `--switch-at`; `None` otherwise): a planner can change strategy, or stop, on it. A
    /// planner that reads it declares
    /// [`PlannerInfo::uses_live`](super::PlannerInfo::uses_live), so that it reads the same
    /// stage at the same node in every rerun.
    pub fn stage(&self) -> Option<Stage> {
        self.rec.stage()
    }

    /// What the live analysis knows as of its last closed bin (`None` without one): the stage,
    /// the low-visibility nodes, coverage. A planner can sample where it says the problem is
    /// hard.
    pub fn view(&self) -> Option<LiveView> {
        self.rec.view()
    }

    /// Whether the run has its `--nodes`: a planner that adds several nodes in one iteration
    /// (RPP's random walks) stops there, so a run ends with exactly the nodes asked for.
    pub fn at_node_cap(&self) -> bool {
        self.cfg
            .max_nodes
            .is_some_and(|m| self.nodes.len() as u64 >= m)
    }

    /// Samples drawn so far.
    pub fn samples_drawn(&self) -> u64 {
        self.next_sample
    }

    /// Records that phase `phase` of a switching run, planned by `planner`, starts now.
    pub(super) fn begin_phase(&mut self, phase: u32, planner: &str) {
        let after = (phase > 0).then(|| self.rec.stop_crossing()).flatten();
        let event = PhaseStarted {
            phase,
            planner: planner.into(),
            nodes: self.nodes.len() as u64,
            samples: self.next_sample,
            iteration: self.iteration,
            after_stage: after.map(|(s, _)| s.name().to_string()),
            after_bin: after.map(|(_, b)| b),
        };
        self.emit(EventKind::Phase, || Event::Phase(event));
    }

    /// Under `stop_when_solved`, whether the first two trees (start and goal) have joined and
    /// the queries are not yet solved: tree planners then try them at once, not at the end of
    /// the bin (two union-find look-ups a node).
    fn trees_just_joined(&mut self) -> bool {
        if !self.cfg.stop_when_solved {
            return false;
        }
        let root = |t: usize| self.tree_index.get(t).and_then(nn::NnIndex::first);
        let (Some(a), Some(b)) = (root(0), root(1)) else {
            return false;
        };
        self.queries.all_solved() == Some(false)
            && self.queries.last_round_nodes < self.nodes.len() as u64
            && self.uf.find(a) == self.uf.find(b)
    }

    /// Notes the first moment every witness query is solved.
    pub(super) fn note_solved(&mut self) {
        if self.queries.all_solved() != Some(true) {
            return;
        }
        if let Some(cell) = &self.cfg.first_solution {
            let _ = cell.set(FirstSolution {
                nodes: self.nodes.len() as u64,
                checks: self.counts.checks,
                iteration: self.iteration,
                elapsed: self.started.elapsed(),
            });
        }
    }

    /// Ends the run: a last round of witness queries, then the totals.
    pub fn finish(mut self, stop_reason: StopReason) -> RunEnd {
        self.finishing = true;
        if self.nodes.len() as u64 != self.queries.last_round_nodes {
            self.try_queries();
        }
        let stop_reason = match self.abandoned.take() {
            Some((reason, counts)) => {
                self.counts = counts;
                reason
            }
            None => stop_reason,
        };
        self.counts.iterations = self.iteration;
        let ns = |d: Duration| self.cfg.timing.then_some(d.as_nanos() as u64);
        let time = Timing {
            sampling_ns: ns(self.t_sampling),
            connection_ns: ns(self.t_connection),
            neighbour_ns: ns(self.t_neighbour),
            total_ns: ns(self.started.elapsed()),
        };
        let end = RunEnd {
            stop_reason,
            counts: self.counts.clone(),
            time,
        };
        self.rec.end(&end);
        end
    }
}
