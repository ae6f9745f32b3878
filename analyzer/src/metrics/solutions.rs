//! Progress towards solving the problem: the witness queries the planner logged (the node
//! count at which each was first solved) and the first node of the start tree, or of a
//! roadmap, inside the goal region (seed Table X).

use crate::fold::{Findings, Fold, Model, Step, StepKind};
use crate::rows::{Bin, FirstSolution, GoalReached, GoalRegionSummary};
use planscope_schemas::Query;
use std::collections::BTreeMap;

/// Witness queries and the goal region.
#[derive(Debug, Default)]
pub struct Solutions {
    goal: Option<(Vec<f64>, f64)>,
    samples: u64,
    reached: Option<GoalReached>,
    /// Nodes of trees other than the start tree inside the goal region, one per component.
    inside_others: Vec<u32>,
    solved: Solved,
}

/// When the witness queries were solved, from the events in log order: also what `planscope
/// info` reads off a log without the rest of the analysis.
#[derive(Debug, Default)]
pub struct Solved {
    first_solved: BTreeMap<String, Option<u64>>,
    samples: u64,
    checks: u64,
    /// The query round in progress: its node count, and the state at its last query.
    round: Option<(u64, FirstSolution)>,
    first: Option<FirstSolution>,
    first_query: Option<String>,
    length: Option<f64>,
    wall: bool,
}

impl Solved {
    /// For a log whose times are nanoseconds of wall time (`wall`) or sequence numbers.
    pub fn new(wall: bool) -> Self {
        Solved {
            wall,
            ..Solved::default()
        }
    }

    /// A sample and its collision checks.
    pub fn sample(&mut self, checks: u64) {
        self.samples += 1;
        self.checks += checks;
    }

    /// A local-planner call's collision checks.
    pub fn motion(&mut self, checks: u64) {
        self.checks += checks;
    }

    /// A witness query's outcome, logged at `log_time`.
    pub fn query(&mut self, q: &Query, log_time: u64) {
        if self.round.as_ref().is_some_and(|(n, _)| *n != q.nodes) {
            self.close_round();
        }
        let e = self.first_solved.entry(q.name.clone()).or_insert(None);
        if q.solved && e.is_none() {
            *e = Some(q.nodes);
        }
        let first = self.first_query.get_or_insert_with(|| q.name.clone());
        if *first == q.name && q.solved {
            self.length = q.length;
        }
        let at = FirstSolution {
            nodes: q.nodes,
            samples: self.samples,
            checks: self.checks,
            log_time,
            seconds: self.wall.then_some(log_time as f64 * 1e-9),
        };
        self.round = Some((q.nodes, at));
    }

    /// A round of queries ended (every query is tried each round): the first after which all
    /// are solved is the first solution.
    fn close_round(&mut self) {
        if let Some((_, at)) = self.round.take() {
            let all =
                !self.first_solved.is_empty() && self.first_solved.values().all(|v| v.is_some());
            if all && self.first.is_none() {
                self.first = Some(at);
            }
        }
    }

    /// The first solution, the first query's last path length, and when each query was first
    /// solved (node count).
    pub fn finish(
        mut self,
    ) -> (
        Option<FirstSolution>,
        Option<f64>,
        BTreeMap<String, Option<u64>>,
    ) {
        self.close_round();
        (self.first, self.length, self.first_solved)
    }
}

impl Solutions {
    /// For a problem with the goal region `goal` (centre, radius), if any; `wall`: the log's
    /// times are nanoseconds of wall time.
    pub fn new(goal: Option<(Vec<f64>, f64)>, wall: bool) -> Self {
        Solutions {
            goal,
            solved: Solved::new(wall),
            ..Solutions::default()
        }
    }
}

impl Solutions {
    fn reach(&mut self, model: &Model, nodes: u64) {
        self.reached = Some(GoalReached {
            samples: self.samples,
            nodes,
            log_time: model.log_time,
        });
    }
}

impl Fold for Solutions {
    fn steps(&self) -> &'static [StepKind] {
        &[
            StepKind::Sample,
            StepKind::Node,
            StepKind::Edge,
            StepKind::EdgeAdded,
            StepKind::Query,
        ]
    }

    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        match step {
            Step::Sample(s) => {
                self.samples += 1;
                self.solved.sample(s.checks);
            }
            Step::Edge { event, .. } => self.solved.motion(event.checks),
            Step::Node { id, event } => {
                let Some((center, radius)) = &self.goal else {
                    return;
                };
                if self.reached.is_some() {
                    return;
                }
                let d2: f64 = center
                    .iter()
                    .zip(&event.config)
                    .map(|(c, x)| (c - x) * (c - x))
                    .sum();
                if d2 > radius * radius {
                    return;
                }
                // Trees other than the start tree (RRT-Connect's goal tree) may start in the
                // goal region: their nodes count once an edge joins them to the start tree.
                if event.tree.is_none_or(|t| t == 0) {
                    self.reach(model, id as u64 + 1);
                } else {
                    self.inside_others.push(id);
                }
            }
            Step::EdgeAdded { .. } if self.reached.is_none() && !self.inside_others.is_empty() => {
                let start = model.roadmap.find(0);
                for g in &mut self.inside_others {
                    *g = model.roadmap.find(*g);
                }
                if self.inside_others.contains(&start) {
                    self.reach(model, model.roadmap.len() as u64);
                }
                self.inside_others.sort_unstable();
                self.inside_others.dedup();
            }
            Step::Query(q) => self.solved.query(q, model.log_time),
            _ => {}
        }
    }

    fn close_bin(&mut self, _: &mut Model, bin: &mut Bin, _: bool) {
        let solved = self.solved.first_solved.values().filter(|v| v.is_some());
        bin.queries_solved = solved.count() as u64;
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        let solved = std::mem::take(&mut self.solved);
        (
            out.first_solution,
            out.solution_length,
            out.queries_first_solved,
        ) = solved.finish();
        out.goal_region = self.goal.take().map(|(center, radius)| GoalRegionSummary {
            center,
            radius,
            reached: self.reached.take(),
        });
    }
}
