//! What every planner shares: the RNG, the graph, id counters, stop rules, witness queries and
//! the calls that both act and record.

use crate::nn;
use crate::record::Recorder;
use crate::Problem;
use planscope_schemas::{
    Counts, EdgeAttempt, Event, GrowthAttempt, GrowthOutcome, NodeAdded, Query, RunEnd, Sample,
    StopReason, Timing,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Stop rules and run settings.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Seed of the run's ChaCha8 RNG.
    pub seed: u64,
    /// Stop after this many nodes.
    pub max_nodes: Option<u64>,
    /// Stop after this many iterations.
    pub max_iterations: Option<u64>,
    /// Stop after this long.
    pub max_time: Option<Duration>,
    /// Stop once every witness query is solved.
    pub stop_when_solved: bool,
    /// Witness queries are tried every this many new nodes (one bin).
    pub query_every: u64,
    /// Set from outside (Ctrl-C) to stop.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Measure phase times (false under the logical clock, where no wall time is written).
    pub timing: bool,
    /// Nodes so far, published for a progress display (one relaxed store per node).
    pub progress: Option<Arc<AtomicU64>>,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            seed: 1,
            max_nodes: Some(500),
            max_iterations: None,
            max_time: None,
            stop_when_solved: false,
            query_every: 20,
            interrupt: None,
            timing: true,
            progress: None,
        }
    }
}

/// Union-find over node ids.
#[derive(Debug, Default, Clone)]
pub struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn push(&mut self) {
        self.parent.push(self.parent.len());
    }

    /// Representative of `x`'s set.
    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// The shared state of a run.
pub struct Ctx<'a, R: Recorder> {
    /// The problem.
    pub problem: &'a Problem,
    /// The run's one RNG.
    pub rng: ChaCha8Rng,
    /// Node configurations by id.
    pub nodes: Vec<Vec<f64>>,
    /// Nearest-neighbour index over `nodes`.
    index: nn::NnIndex,
    /// Tree of each node (tree planners).
    pub tree_of: Vec<Option<u32>>,
    /// Adjacency with edge weights.
    pub adj: Vec<Vec<(usize, f64)>>,
    /// Connected components.
    pub uf: UnionFind,
    /// Current iteration.
    pub iteration: u64,
    rec: R,
    cfg: &'a RunConfig,
    counts: Counts,
    next_sample: u64,
    started: Instant,
    t_sampling: Duration,
    t_connection: Duration,
    t_neighbour: Duration,
    solved: Vec<bool>,
    last_query_nodes: u64,
    search: PathSearch,
}

/// Buffers of the witness-query search, reused across queries (epoch-stamped).
#[derive(Debug, Default)]
struct PathSearch {
    dist: Vec<f64>,
    prev: Vec<usize>,
    stamp: Vec<u32>,
    epoch: u32,
}

impl<'a, R: Recorder> Ctx<'a, R> {
    /// A fresh run.
    pub fn new(problem: &'a Problem, cfg: &'a RunConfig, rec: R) -> Self {
        Ctx {
            problem,
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            nodes: Vec::new(),
            index: nn::NnIndex::new(),
            tree_of: Vec::new(),
            adj: Vec::new(),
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
            solved: vec![false; problem.queries.len()],
            search: PathSearch::default(),
            last_query_nodes: 0,
        }
    }

    fn timed<T>(&mut self, which: u8, f: impl FnOnce(&mut Self) -> T) -> T {
        if !self.cfg.timing {
            return f(self);
        }
        let t = Instant::now();
        let out = f(self);
        let d = t.elapsed();
        match which {
            0 => self.t_sampling += d,
            1 => self.t_connection += d,
            _ => self.t_neighbour += d,
        }
        out
    }

    /// Checks `config`, records it as a sample drawn for `purpose`, returns (sample id, valid).
    pub fn sample(&mut self, config: &[f64], purpose: &'static str) -> (u64, bool) {
        let before = self.problem.checks();
        let valid = self.timed(0, |c| c.problem.is_valid(config));
        let checks = self.problem.checks() - before;
        let id = self.next_sample;
        self.next_sample += 1;
        self.counts.samples += 1;
        self.counts.checks += checks;
        let iteration = self.iteration;
        self.rec.emit(|| {
            Event::Sample(Sample {
                id,
                iteration,
                config: config.to_vec(),
                valid,
                purpose: purpose.into(),
                checks,
                node: None,
            })
        });
        (id, valid)
    }

    /// Like [`Ctx::sample`] for a sample that becomes node `node` (recorded with its node id).
    pub fn sample_as_node(&mut self, config: &[f64], purpose: &'static str) -> Option<(u64, u64)> {
        let before = self.problem.checks();
        let valid = self.timed(0, |c| c.problem.is_valid(config));
        let checks = self.problem.checks() - before;
        let id = self.next_sample;
        self.next_sample += 1;
        self.counts.samples += 1;
        self.counts.checks += checks;
        let node = valid.then_some(self.nodes.len() as u64);
        let iteration = self.iteration;
        self.rec.emit(|| {
            Event::Sample(Sample {
                id,
                iteration,
                config: config.to_vec(),
                valid,
                purpose: purpose.into(),
                checks,
                node,
            })
        });
        node.map(|n| (id, n))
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
        self.rec.emit(|| {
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
        self.tree_of.push(tree);
        self.adj.push(Vec::new());
        self.uf.push();
        self.counts.nodes += 1;
        if let Some(p) = &self.cfg.progress {
            p.store(self.counts.nodes, Ordering::Relaxed);
        }
        id
    }

    /// Tries the motion from node `from` to node `to`; adds the edge when `add` and it succeeds.
    pub fn try_edge(&mut self, from: usize, to: usize, purpose: &'static str, add: bool) -> bool {
        let m = self.timed(1, |c| c.problem.motion(&c.nodes[from], &c.nodes[to]));
        let added = add && m.success;
        if added {
            self.link(from, to, m.length);
        }
        self.counts.edges += 1;
        self.counts.checks += m.checks;
        let iteration = self.iteration;
        self.rec.emit(|| {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: Some(to as u64),
                target: None,
                success: m.success,
                added,
                checks: m.checks,
                length: m.length,
                weight: m.length,
                iteration,
                purpose: purpose.into(),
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
        let m = self.timed(1, |c| c.problem.motion(&c.nodes[from], target));
        self.counts.edges += 1;
        self.counts.checks += m.checks;
        let iteration = self.iteration;
        self.rec.emit(|| {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: None,
                target: Some(target.to_vec()),
                success: m.success,
                added: false,
                checks: m.checks,
                length: m.length,
                weight: m.length,
                iteration,
                purpose: purpose.into(),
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
        let mut m = self.timed(1, |c| c.problem.motion(&c.nodes[from], target));
        if m.success {
            m.checks += 1;
            m.success = self.timed(1, |c| c.problem.is_valid(target));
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
        self.rec.emit(|| {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: node.map(|n| n as u64),
                target: node.is_none().then(|| target.to_vec()),
                success: m.success,
                added: node.is_some(),
                checks: m.checks,
                length: m.length,
                weight: m.length,
                iteration,
                purpose: purpose.into(),
            })
        });
        node
    }

    /// Adds the edge `a`-`b` to the graph (its attempt already recorded).
    pub fn link(&mut self, a: usize, b: usize, w: f64) {
        self.adj[a].push((b, w));
        self.adj[b].push((a, w));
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
        self.rec.emit(|| {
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

    /// Whether a stop rule holds; also tries witness queries every bin.
    pub fn should_stop(&mut self) -> Option<StopReason> {
        let n = self.nodes.len() as u64;
        if n >= self.last_query_nodes + self.cfg.query_every {
            self.last_query_nodes = n;
            self.try_queries();
        }
        if self
            .cfg
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            return Some(StopReason::Interrupted);
        }
        if self.cfg.max_nodes.is_some_and(|m| n >= m) {
            return Some(StopReason::Nodes);
        }
        if self.cfg.max_iterations.is_some_and(|m| self.iteration >= m) {
            return Some(StopReason::Iterations);
        }
        if self
            .cfg
            .max_time
            .is_some_and(|m| self.started.elapsed() >= m)
        {
            return Some(StopReason::Time);
        }
        if self.cfg.stop_when_solved && !self.solved.is_empty() && self.solved.iter().all(|s| *s) {
            return Some(StopReason::Solved);
        }
        None
    }

    /// Connects each witness query's start and goal to the graph and looks for a path.
    pub fn try_queries(&mut self) {
        for qi in 0..self.problem.queries.len() {
            if self.nodes.is_empty() {
                return;
            }
            let q = self.problem.queries[qi].clone();
            let ends = [&q.start, &q.goal].map(|c| self.attach_to_graph(c));
            let mut result = None;
            if let [Some(s), Some(g)] = ends {
                result = self.shortest_path(&s, &g, &q.goal);
            }
            let solved = result.is_some();
            self.solved[qi] |= solved;
            self.counts.queries += 1;
            let (iteration, nodes) = (self.iteration, self.nodes.len() as u64);
            self.rec.emit(|| {
                let (path, length) = match result {
                    Some((p, l)) => (p.into_iter().map(|x| x as u64).collect(), Some(l)),
                    None => (vec![], None),
                };
                Event::Query(Query {
                    name: q.name.clone(),
                    start: q.start.clone(),
                    goal: q.goal.clone(),
                    solved,
                    path,
                    length,
                    iteration,
                    nodes,
                })
            });
        }
    }

    /// Nodes among the 5 nearest to `c` reachable from `c` by a straight motion, with the
    /// motion lengths.
    fn attach_to_graph(&mut self, c: &[f64]) -> Option<Vec<(usize, f64)>> {
        let near = self.k_nearest(c, 5, |_| false);
        let mut ok = Vec::new();
        for (n, _) in near {
            // Connection from a node already in the same component adds nothing.
            if ok
                .iter()
                .any(|(m, _): &(usize, f64)| self.uf.find(*m) == self.uf.find(n))
            {
                continue;
            }
            let (success, len) = self.try_motion(n, c, "query");
            if success {
                ok.push((n, len));
            }
        }
        (!ok.is_empty()).then_some(ok)
    }

    /// Shortest roadmap path from any start attachment to any goal attachment; (node path,
    /// length). A* with the distance to the goal as heuristic: edge weights are motion lengths in
    /// the same metric, so by the triangle inequality it is consistent and the path optimal.
    /// Witness queries run every bin, so on big roadmaps this is the planner's hottest search:
    /// attachments in different components are rejected without searching, and the buffers are
    /// reused across queries.
    fn shortest_path(
        &mut self,
        s: &[(usize, f64)],
        g: &[(usize, f64)],
        goal: &[f64],
    ) -> Option<(Vec<usize>, f64)> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        #[derive(PartialEq)]
        struct F(f64);
        impl Eq for F {}
        impl PartialOrd for F {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for F {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&o.0)
            }
        }
        let connected = s
            .iter()
            .any(|(a, _)| g.iter().any(|(b, _)| self.uf.find(*a) == self.uf.find(*b)));
        if !connected {
            return None;
        }
        let n = self.nodes.len();
        let sp = &mut self.search;
        sp.epoch = sp.epoch.wrapping_add(1);
        if sp.epoch == 0 {
            sp.stamp.iter_mut().for_each(|x| *x = 0);
            sp.epoch = 1;
        }
        sp.dist.resize(n, f64::INFINITY);
        sp.prev.resize(n, usize::MAX);
        sp.stamp.resize(n, 0);
        let ep = sp.epoch;
        let cs = &self.problem.cspace;
        let h = |m: usize| cs.distance(&self.nodes[m], goal);
        // Goal attachments: node -> length of its motion to the goal.
        let mut goal_len = std::collections::HashMap::new();
        for (m, l) in g {
            let e = goal_len.entry(*m).or_insert(*l);
            *e = e.min(*l);
        }
        let mut heap = BinaryHeap::new();
        for (m, l) in s {
            if sp.stamp[*m] != ep || *l < sp.dist[*m] {
                sp.stamp[*m] = ep;
                sp.dist[*m] = *l;
                sp.prev[*m] = usize::MAX;
                heap.push(Reverse((F(*l + h(*m)), *m)));
            }
        }
        let mut best: Option<(usize, f64)> = None;
        while let Some(Reverse((F(f), m))) = heap.pop() {
            if best.is_some_and(|(_, b)| f > b) {
                break;
            }
            let d = sp.dist[m];
            if f > d + h(m) {
                continue;
            }
            if let Some(l) = goal_len.get(&m) {
                let total = d + l;
                if best.is_none_or(|(bm, b)| total < b || (total == b && m < bm)) {
                    best = Some((m, total));
                }
            }
            for &(k, w) in &self.adj[m] {
                let nd = d + w;
                if sp.stamp[k] != ep || nd < sp.dist[k] {
                    sp.stamp[k] = ep;
                    sp.dist[k] = nd;
                    sp.prev[k] = m;
                    heap.push(Reverse((F(nd + h(k)), k)));
                }
            }
        }
        let (end, total) = best?;
        let mut path = vec![end];
        while sp.prev[*path.last()?] != usize::MAX {
            path.push(sp.prev[*path.last()?]);
        }
        path.reverse();
        Some((path, total))
    }

    /// Ends the run: a last round of witness queries, then the totals.
    pub fn finish(mut self, stop_reason: StopReason) -> RunEnd {
        if self.nodes.len() as u64 != self.last_query_nodes {
            self.try_queries();
        }
        self.counts.iterations = self.iteration;
        let ns = |d: Duration| self.cfg.timing.then_some(d.as_nanos() as u64);
        let time = Timing {
            sampling_ns: ns(self.t_sampling),
            connection_ns: ns(self.t_connection),
            neighbour_ns: ns(self.t_neighbour),
            total_ns: ns(self.started.elapsed()),
        };
        RunEnd {
            stop_reason,
            counts: self.counts.clone(),
            time,
        }
    }
}
