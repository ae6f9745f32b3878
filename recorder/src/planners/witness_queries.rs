//! Witness queries (seed, section VI.A): every bin, each query's start and goal are attached to
//! the roadmap and a shortest path is searched, so the log says when each query was solved.

use super::Ctx;
use crate::record::{EventKind, Recorder};
use planscope_schemas::{Event, Query};

/// What the witness queries of a run keep between rounds.
#[derive(Debug, Default)]
pub(crate) struct WitnessQueries {
    /// Solved at least once, per query.
    pub(crate) solved: Vec<bool>,
    /// Node count at the last round.
    pub(crate) last_round_nodes: u64,
    search: PathSearch,
}

impl WitnessQueries {
    pub(crate) fn new(queries: usize) -> Self {
        WitnessQueries {
            solved: vec![false; queries],
            ..WitnessQueries::default()
        }
    }

    /// Whether every query is solved; `None` when the problem has none.
    pub(crate) fn all_solved(&self) -> Option<bool> {
        (!self.solved.is_empty()).then(|| self.solved.iter().all(|s| *s))
    }
}

/// Buffers of the witness-query search, reused across queries (epoch-stamped).
#[derive(Debug, Default)]
struct PathSearch {
    dist: Vec<f64>,
    prev: Vec<usize>,
    stamp: Vec<u32>,
    epoch: u32,
}

impl<R: Recorder> Ctx<'_, R> {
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
            self.queries.solved[qi] |= solved;
            self.counts.queries += 1;
            let (iteration, nodes) = (self.iteration, self.nodes.len() as u64);
            self.rec.emit(EventKind::Query, || {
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
        self.note_solved();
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
        let sp = &mut self.queries.search;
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
}
