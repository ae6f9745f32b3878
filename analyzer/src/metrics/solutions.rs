//! Progress towards solving the problem: the witness queries the planner logged (the node
//! count at which each was first solved) and the first node of the start tree, or of a
//! roadmap, inside the goal region (seed Table X).

use crate::fold::{Findings, Fold, Model, Step, StepKind};
use crate::report::{Bin, GoalReached, GoalRegionSummary};
use std::collections::BTreeMap;

/// Witness queries and the goal region.
#[derive(Debug, Default)]
pub struct Solutions {
    first_solved: BTreeMap<String, Option<u64>>,
    goal: Option<(Vec<f64>, f64)>,
    samples: u64,
    reached: Option<GoalReached>,
}

impl Solutions {
    /// For a problem with the goal region `goal` (centre, radius), if any.
    pub fn new(goal: Option<(Vec<f64>, f64)>) -> Self {
        Solutions {
            goal,
            ..Solutions::default()
        }
    }
}

impl Fold for Solutions {
    fn steps(&self) -> &'static [StepKind] {
        &[StepKind::Sample, StepKind::Node, StepKind::Query]
    }

    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        match step {
            Step::Sample(_) => self.samples += 1,
            Step::Node { id, event } => {
                // Trees other than the start tree (RRT-Connect's goal tree) start in the goal
                // region: only the start tree, or a roadmap, reaching it counts.
                let from_start = event.tree.is_none_or(|t| t == 0);
                let Some((center, radius)) = &self.goal else {
                    return;
                };
                if self.reached.is_some() || !from_start {
                    return;
                }
                let d2: f64 = center
                    .iter()
                    .zip(&event.config)
                    .map(|(c, x)| (c - x) * (c - x))
                    .sum();
                if d2 <= radius * radius {
                    self.reached = Some(GoalReached {
                        samples: self.samples,
                        nodes: id as u64 + 1,
                        log_time: model.log_time,
                    });
                }
            }
            Step::Query(q) => {
                let e = self.first_solved.entry(q.name.clone()).or_insert(None);
                if q.solved && e.is_none() {
                    *e = Some(q.nodes);
                }
            }
            _ => {}
        }
    }

    fn close_bin(&mut self, _: &mut Model, bin: &mut Bin, _: bool) {
        bin.queries_solved = self.first_solved.values().filter(|v| v.is_some()).count() as u64;
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        out.queries_first_solved = std::mem::take(&mut self.first_solved);
        out.goal_region = self.goal.take().map(|(center, radius)| GoalRegionSummary {
            center,
            radius,
            reached: self.reached.take(),
        });
    }
}
