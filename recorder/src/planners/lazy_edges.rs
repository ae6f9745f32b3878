//! Edges placed without a motion check and checked later (lazy planners, contract 2.4): each
//! is recorded as an `EdgeAttempt` with `unchecked` set when placed, and as an
//! `/edges/checked` message when checked; an invalid one leaves the log's graph then. The
//! context keeps them apart from its checked graph, so components, witness queries and
//! [`Ctx::neighbours`] never rest on a motion nobody checked.

use super::run_context::To;
use super::Ctx;
use crate::record::{EventKind, Recorder};
use planscope_schemas::{EdgeAttempt, EdgeChecked, Event};

impl<R: Recorder> Ctx<'_, R> {
    /// Places an edge between nodes `from` and `to` without checking its motion; its weight
    /// is their distance. `false` (nothing recorded) when one already joins them, checked or
    /// not, or when `from == to`.
    pub fn add_unchecked_edge(&mut self, from: usize, to: usize, purpose: &'static str) -> bool {
        let joined = |l: &[(usize, f64)]| l.iter().any(|&(x, _)| x == to);
        if from == to || joined(&self.lazy[from]) || joined(&self.adj[from]) {
            return false;
        }
        let length = self.problem.distance(&self.nodes[from], &self.nodes[to]);
        self.lazy[from].push((to, length));
        self.lazy[to].push((from, length));
        self.counts.edges += 1;
        // In the log's graph from now on, as `/run/end`'s count is of that graph.
        self.counts.edges_added += 1;
        let iteration = self.iteration;
        self.emit(EventKind::Edge, || {
            Event::Edge(EdgeAttempt {
                from: from as u64,
                to: Some(to as u64),
                target: None,
                success: true,
                added: true,
                checks: 0,
                length,
                iteration,
                purpose: purpose.into(),
                unchecked: true,
            })
        });
        true
    }

    /// The nodes joined to `n` by unchecked edges, with the edges' lengths.
    pub fn unchecked_neighbours(&self, n: usize) -> &[(usize, f64)] {
        &self.lazy[n]
    }

    /// Checks the unchecked edge between `from` and `to`: a valid motion joins the checked
    /// graph, an invalid one leaves the graph. Returns whether it was valid (`false` also when
    /// no unchecked edge joins them, and nothing is recorded then).
    pub fn check_unchecked_edge(&mut self, from: usize, to: usize, purpose: &'static str) -> bool {
        let Some(i) = self.lazy[from].iter().position(|&(x, _)| x == to) else {
            return false;
        };
        let m = self.motion(from, To::Node(to));
        self.lazy[from].swap_remove(i);
        if let Some(j) = self.lazy[to].iter().position(|&(x, _)| x == from) {
            self.lazy[to].swap_remove(j);
        }
        self.counts.checks += m.checks;
        // Counted when placed; `link` counts a valid one again.
        self.counts.edges_added -= 1;
        if m.success {
            self.link(from, to, m.length);
        }
        let iteration = self.iteration;
        self.emit(EventKind::EdgeChecked, || {
            Event::EdgeChecked(EdgeChecked {
                from: from as u64,
                to: to as u64,
                valid: m.success,
                checks: m.checks,
                iteration,
                purpose: purpose.into(),
            })
        });
        m.success
    }
}
