//! The log's own counts per bin: samples (valid ones), collision checks, local-planner calls,
//! nodes, and the bin's time.

use crate::fold::{Fold, Model, Step, StepKind};
use crate::rows::Bin;

/// Counts what the log says it did.
#[derive(Debug, Default)]
pub struct Counts {
    wall: bool,
    nodes: u64,
    samples: u64,
    valid_samples: u64,
    checks: u64,
    edges_tried: u64,
}

impl Counts {
    /// Counts; `wall`: the log's times are wall-clock nanoseconds (bins then get seconds).
    pub fn new(wall: bool) -> Self {
        Counts {
            wall,
            ..Counts::default()
        }
    }
}

impl Fold for Counts {
    fn steps(&self) -> &'static [StepKind] {
        &[
            StepKind::Sample,
            StepKind::Node,
            StepKind::Edge,
            StepKind::EdgeChecked,
            StepKind::NodeRemoved,
        ]
    }

    fn step(&mut self, _: &mut Model, step: Step<'_>) {
        match step {
            Step::Sample(s) => {
                self.samples += 1;
                self.valid_samples += s.valid as u64;
                self.checks += s.checks;
            }
            Step::Node { .. } => self.nodes += 1,
            Step::Edge { event, .. } => {
                self.edges_tried += 1;
                self.checks += event.checks;
            }
            Step::EdgeChecked { event, .. } => self.checks += event.checks,
            Step::NodeRemoved { event, .. } => self.checks += event.checks,
            _ => {}
        }
    }

    fn close_bin(&mut self, model: &mut Model, bin: &mut Bin, _: bool) {
        bin.nodes = self.nodes;
        bin.samples = self.samples;
        bin.valid_samples = self.valid_samples;
        bin.checks = self.checks;
        bin.edges_tried = self.edges_tried;
        bin.log_time = model.log_time;
        bin.time_s = self.wall.then_some(model.log_time as f64 * 1e-9);
    }
}
