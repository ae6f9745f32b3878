//! Per-phase metrics of a run that switched planners at a learning stage (`record
//! --switch-at`, the seed's IMG change of strategy): what each phase's planner added, what it
//! cost, and the stage crossings over the phase's own bins, beside the whole run's. A run of one
//! planner has one phase.

use crate::fold::{Findings, Fold, Model, Step, StepKind};
use crate::metrics::rate_of_change::first_fall;
use planscope_schemas::{PhaseStarted, RunStart};
use std::collections::BTreeSet;

pub use crate::rows::PhaseRow;

/// The per-phase fold.
#[derive(Debug)]
pub struct Phases {
    wall: bool,
    bin_size: u64,
    window: usize,
    thresholds: [f64; 3],
    rows: Vec<PhaseRow>,
    /// Phase of each node, by id.
    phase_of: Vec<u32>,
    solved: BTreeSet<String>,
    started_at: u64,
}

impl Phases {
    /// The fold for a run started with `start`, its bins `bin_size` nodes, stages at
    /// `thresholds` over `window` bins.
    pub fn new(start: &RunStart, bin_size: u64, window: usize, thresholds: [f64; 3]) -> Self {
        let first = start
            .switch
            .as_ref()
            .and_then(|s| s.phases.first())
            .map_or(&start.planner.name, |p| &p.name);
        Phases {
            wall: start.clock == planscope_schemas::Clock::Wall,
            bin_size,
            window,
            thresholds,
            rows: vec![PhaseRow {
                planner: first.clone(),
                ..PhaseRow::default()
            }],
            phase_of: Vec::new(),
            solved: BTreeSet::new(),
            started_at: 0,
        }
    }

    fn current(&mut self) -> &mut PhaseRow {
        let last = self.rows.len() - 1;
        &mut self.rows[last]
    }

    /// The open phase ends at log time `t`.
    fn end_phase(&mut self, model: &Model, t: u64) {
        let (wall, solved, started) = (self.wall, self.solved.len() as u64, self.started_at);
        let row = self.current();
        row.components = model.roadmap.components();
        row.queries_solved = solved;
        row.time_s = wall.then(|| t.saturating_sub(started) as f64 * 1e-9);
    }

    fn phase(&mut self, model: &Model, p: &PhaseStarted) {
        if p.phase == 0 {
            // Phase 0's event opens the log: it names the planner the row already has.
            self.current().planner = p.planner.clone();
            return;
        }
        self.end_phase(model, model.log_time);
        self.current().ended_by = p.after_stage.clone().unwrap_or_default();
        self.started_at = model.log_time;
        self.rows.push(PhaseRow {
            phase: p.phase,
            planner: p.planner.clone(),
            first_node: p.nodes,
            first_bin: crate::rows::bin_of(p.nodes, self.bin_size),
            ..PhaseRow::default()
        });
    }
}

impl Fold for Phases {
    fn steps(&self) -> &'static [StepKind] {
        &[
            StepKind::Sample,
            StepKind::Node,
            StepKind::Edge,
            StepKind::EdgeAdded,
            StepKind::Query,
            StepKind::Classified,
            StepKind::Phase,
        ]
    }

    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        match step {
            Step::Sample(s) => {
                let row = self.current();
                row.samples += 1;
                row.valid_samples += s.valid as u64;
                row.checks += s.checks;
            }
            Step::Node { .. } => {
                let phase = self.current().phase;
                self.phase_of.push(phase);
                self.current().nodes += 1;
            }
            Step::Edge { event, .. } => {
                let row = self.current();
                row.edges_tried += 1;
                row.checks += event.checks;
            }
            Step::EdgeAdded { .. } => self.current().edges_added += 1,
            Step::Query(q) if q.solved => {
                self.solved.insert(q.name.clone());
            }
            Step::Classified(c) => {
                if let Some(&p) = self.phase_of.get(c.node as usize) {
                    if let Some(row) = self.rows.get_mut(p as usize) {
                        row.new_nodes[c.class] += 1;
                    }
                }
            }
            Step::Phase(p) => self.phase(model, p),
            _ => {}
        }
    }

    fn finish(&mut self, model: &mut Model, out: &mut Findings) {
        self.end_phase(model, model.log_time);
        self.current().ended_by = match &out.run_end {
            Some(end) => serde_json::to_value(end.stop_reason)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            None => "truncated".into(),
        };
        let a: Vec<f64> = out.bins.iter().map(|b| b.delta_max_diameter).collect();
        let b: Vec<f64> = out.bins.iter().map(|b| b.delta_sum_diameter).collect();
        let ends: Vec<usize> = self
            .rows
            .iter()
            .skip(1)
            .map(|r| r.first_bin as usize)
            .chain([a.len()])
            .collect();
        for (row, end) in self.rows.iter_mut().zip(ends) {
            let from = (row.first_bin as usize).min(end);
            let c = first_fall(&a[from..end], &b[from..end], self.window, &self.thresholds);
            row.crossings = c.map(|i| i.map(|i| (i + from) as u64));
        }
        out.phases = std::mem::take(&mut self.rows);
    }
}
