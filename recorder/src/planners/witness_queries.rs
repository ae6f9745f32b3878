//! Witness queries (seed, section VI.A): every bin, each query's start and goal are attached to
//! the roadmap and a shortest path is searched, so the log says when each query was solved.
//!
//! The roadmap only grows, so distances only shrink: each query keeps the shortest paths from
//! its start attachments ([`GrowingPaths`]) and brings them up to date with the edges added
//! since the last round, instead of searching the roadmap again every bin. A new attachment
//! costs one search; a round then costs the edges since the last one. The answer is the one a
//! full search gives (tested against the A* search this replaced).

use super::Ctx;
use crate::record::{EventKind, Recorder};
use planscope_problems::growing_paths::GrowingPaths;
use planscope_schemas::{Event, Query};

/// What the witness queries of a run keep between rounds.
#[derive(Debug, Default)]
pub(crate) struct WitnessQueries {
    /// Solved at least once, per query.
    pub(crate) solved: Vec<bool>,
    /// Node count at the last round.
    pub(crate) last_round_nodes: u64,
    /// Edges added since the last round, for the kept searches.
    pending: Vec<(usize, usize, f64)>,
    /// Per query, the shortest paths from its current start attachments.
    kept: Vec<Vec<GrowingPaths>>,
    #[cfg(test)]
    search: PathSearch,
}

impl WitnessQueries {
    pub(crate) fn new(queries: usize) -> Self {
        WitnessQueries {
            solved: vec![false; queries],
            kept: (0..queries).map(|_| Vec::new()).collect(),
            ..WitnessQueries::default()
        }
    }

    /// Whether every query is solved; `None` when the problem has none.
    pub(crate) fn all_solved(&self) -> Option<bool> {
        (!self.solved.is_empty()).then(|| self.solved.iter().all(|s| *s))
    }

    /// Notes an edge added to the graph, if some search is kept to bring up to date.
    pub(crate) fn edge_added(&mut self, a: usize, b: usize, w: f64) {
        if self.kept.iter().any(|k| !k.is_empty()) {
            self.pending.push((a, b, w));
        }
    }

    /// Brings the kept searches up to date with the pending edges.
    fn catch_up(&mut self, adj: &[Vec<(usize, f64)>]) {
        for paths in self.kept.iter_mut().flatten() {
            for &(a, b, w) in &self.pending {
                paths.edge_added(adj, a, b, w, &mut |_, _, _| {});
            }
        }
        self.pending.clear();
    }
}

/// The weight of the lightest edge `a`-`b` (what a search relaxes it with).
fn edge_weight(adj: &[Vec<(usize, f64)>], a: usize, b: usize) -> f64 {
    adj[a]
        .iter()
        .filter(|e| e.0 == b)
        .map(|e| e.1)
        .fold(f64::INFINITY, f64::min)
}

/// Buffers of the A* search, reused across queries (epoch-stamped); kept as the reference the
/// kept searches are tested against.
#[cfg(test)]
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
        self.queries.catch_up(&self.adj);
        for qi in 0..self.problem.queries.len() {
            if self.nodes.is_empty() {
                return;
            }
            let q = self.problem.queries[qi].clone();
            let ends = [&q.start, &q.goal].map(|c| self.attach_to_graph(c));
            let mut result = None;
            if let [Some(s), Some(g)] = ends {
                result = self.kept_path(qi, &s, &g);
                #[cfg(test)]
                assert_eq!(result, self.shortest_path(&s, &g, &q.goal), "query {qi}");
            }
            let solved = result.is_some();
            self.queries.solved[qi] |= solved;
            self.counts.queries += 1;
            let (iteration, nodes) = (self.iteration, self.nodes.len() as u64);
            self.emit(EventKind::Query, || {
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
    /// length), from the kept searches of the start attachments (made for new attachments,
    /// dropped for those gone). The length is summed as a search from the start configuration
    /// sums it (attachment, then each edge), and ties go to the smaller goal node, as in A*.
    fn kept_path(
        &mut self,
        qi: usize,
        s: &[(usize, f64)],
        g: &[(usize, f64)],
    ) -> Option<(Vec<usize>, f64)> {
        let connected = s
            .iter()
            .any(|(a, _)| g.iter().any(|(b, _)| self.uf.find(*a) == self.uf.find(*b)));
        let kept = &mut self.queries.kept[qi];
        kept.retain(|p| s.iter().any(|(a, _)| *a == p.source()));
        if !connected {
            return None;
        }
        for (a, _) in s {
            if !kept.iter().any(|p| p.source() == *a) {
                kept.push(GrowingPaths::new(self.adj.as_slice(), *a, true));
            }
        }
        let adj = self.adj.as_slice();
        // Per goal attachment, the best start (first in attachment order on ties).
        let mut best: Option<(f64, usize, Vec<usize>)> = None;
        let mut goals: Vec<(usize, f64)> = Vec::new();
        for &(m, l) in g {
            match goals.iter_mut().find(|x| x.0 == m) {
                Some(x) => x.1 = x.1.min(l),
                None => goals.push((m, l)),
            }
        }
        for &(m, lm) in &goals {
            let mut at_m: Option<(f64, Vec<usize>)> = None;
            for &(a, la) in s {
                let Some(paths) = kept.iter().find(|p| p.source() == a) else {
                    continue;
                };
                let Some(path) = paths.path_to(m) else {
                    continue;
                };
                let d = path
                    .windows(2)
                    .fold(la, |acc, e| acc + edge_weight(adj, e[0], e[1]));
                if at_m.as_ref().is_none_or(|(b, _)| d < *b) {
                    at_m = Some((d, path));
                }
            }
            if let Some((d, path)) = at_m {
                let total = d + lm;
                if best
                    .as_ref()
                    .is_none_or(|(b, bm, _)| total < *b || (total == *b && m < *bm))
                {
                    best = Some((total, m, path));
                }
            }
        }
        best.map(|(total, _, path)| (path, total))
    }

    /// Shortest roadmap path from any start attachment to any goal attachment; (node path,
    /// length). A* with the distance to the goal as heuristic: edge weights are motion lengths in
    /// the same metric, so by the triangle inequality it is consistent and the path optimal.
    /// Witness queries run every bin, so on big roadmaps this is the planner's hottest search:
    /// attachments in different components are rejected without searching, and the buffers are
    /// reused across queries. The reference the kept searches are tested against.
    #[cfg(test)]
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

#[cfg(test)]
mod tests {
    use crate::planners::{self, Params, RunConfig};
    use crate::record::MemoryRecorder;
    use crate::Problem;
    use planscope_schemas::Event;

    /// Every round of every run below compares the kept searches' answer with the A* search
    /// (the assertion in `try_queries` under test): solved, path and length alike.
    #[test]
    fn kept_searches_answer_as_a_full_search_does() {
        let mut solved_rounds = 0;
        let mut rounds = 0;
        for (planner, problem, nodes) in [
            ("basic-prm", "planar-point", 800),
            ("basic-prm", "rigid-windows", 500),
            ("basic-prm", "planar-box", 500),
            ("rrt-connect", "planar-box", 500),
            ("rrt-connect", "rigid-windows", 500),
            ("est", "planar-point", 400),
        ] {
            let p = Problem::open(problem).unwrap();
            let info = planners::planner(planner).unwrap();
            let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
            for seed in 1..=6 {
                let cfg = RunConfig {
                    seed,
                    max_nodes: Some(nodes),
                    query_every: 10,
                    ..RunConfig::default()
                };
                let mut rec = MemoryRecorder::default();
                let end = crate::session::run(info, &params, &p, &cfg, &mut rec).unwrap();
                rounds += end.counts.queries;
                solved_rounds += rec
                    .events
                    .iter()
                    .filter(|e| matches!(e, Event::Query(q) if q.solved))
                    .count();
            }
        }
        assert!(rounds > 500, "only {rounds} query rounds");
        assert!(solved_rounds > 200, "only {solved_rounds} solved rounds");
    }
}
