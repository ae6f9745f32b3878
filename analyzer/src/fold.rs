//! The seam between the replay and the metrics: a [`Fold`] sees the log's events one at a time
//! (as [`Step`]s the replay has validated), writes its columns of each [`Bin`] as the bin
//! closes, and its part of the report once the log ends. No fold needs the log up front, so the
//! same folds run on a live event stream ([`crate::stream::Replay`]).
//!
//! What several folds build on lives in the [`Model`], which the replay keeps: the roadmap, the
//! node configurations, each node's growth counts and, once decided, its class. Node classes are
//! such a shared fact (region statistics count members by class), so the replay decides them
//! once and hands each decision to every fold as [`Step::Classified`].

use crate::growth::Visibility;
use crate::roadmap::Roadmap;
use crate::rows::{
    Bin, Classified, ExtraColumn, GoalRegionSummary, NodeRow, PhaseRow, RegionRow, RegionsSummary,
};
use planscope_schemas::{
    EdgeAttempt, EdgeChecked, NodeAdded, NodeClass, NodeRemoved, PhaseStarted, Query, RunEnd,
    Sample,
};
use std::collections::BTreeMap;

/// What the log has built so far, shared by every fold.
#[derive(Debug, Default)]
pub struct Model {
    /// The roadmap from `/nodes` and the added `/edges`. Folds may use its `&mut` queries
    /// (`find` shortens paths); the global fold alone takes its set of changed components.
    pub roadmap: Roadmap,
    /// Node configurations, by id (empty unless a fold asked for them, see
    /// [`Fold::needs_configs`], or offline tests need them).
    pub configs: Vec<Vec<f64>>,
    /// Growth attempts and successes at each node (V_g).
    pub visibility: Visibility,
    /// Each node's class, once decided.
    pub class_of: Vec<Option<NodeClass>>,
    /// Each node's E(v), once decided.
    pub expansion_of: Vec<Option<f64>>,
    /// One row per node; folds fill their cells.
    pub nodes: Vec<NodeRow>,
    /// The bin now open.
    pub bin: u64,
    /// Log time of the latest event.
    pub log_time: u64,
}

/// One validated event (node ids are known ones), as the folds see it.
#[derive(Debug, Clone, Copy)]
pub enum Step<'a> {
    /// A sample was drawn.
    Sample(&'a Sample),
    /// A node was added; it is already in the model (roadmap, configs, its row).
    Node {
        /// Its id.
        id: u32,
        /// The logged event.
        event: &'a NodeAdded,
    },
    /// A local-planner call; an added edge is not yet in the roadmap.
    Edge {
        /// Its `from` node.
        from: u32,
        /// Its `to` node (none: the motion did not end at a node).
        to: Option<u32>,
        /// The logged event.
        event: &'a EdgeAttempt,
    },
    /// An added edge went into the roadmap.
    EdgeAdded {
        /// One end.
        from: u32,
        /// The other.
        to: u32,
    },
    /// A growth attempt at a node, already counted in [`Model::visibility`].
    Attempt {
        /// The growth site.
        node: u32,
        /// Whether it was the node's first.
        first: bool,
    },
    /// A witness query was tried.
    Query(&'a Query),
    /// A node's class was decided; [`Model::class_of`] already has it.
    Classified(&'a Classified),
    /// A phase of a switching run began.
    Phase(&'a PhaseStarted),
    /// A lazy planner checked an edge it had placed unchecked; an invalid one is already out
    /// of the roadmap (whose [`Roadmap::generation`] moved).
    EdgeChecked {
        /// One end.
        from: u32,
        /// The other.
        to: u32,
        /// The logged event.
        event: &'a EdgeChecked,
    },
    /// A node left the graph with its edges; it is already out of the roadmap.
    NodeRemoved {
        /// Its id.
        id: u32,
        /// The nodes it was joined to.
        former: &'a [u32],
        /// The logged event.
        event: &'a NodeRemoved,
    },
}

/// The kinds of [`Step`], for [`Fold::steps`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// [`Step::Sample`].
    Sample,
    /// [`Step::Node`].
    Node,
    /// [`Step::Edge`].
    Edge,
    /// [`Step::EdgeAdded`].
    EdgeAdded,
    /// [`Step::Attempt`].
    Attempt,
    /// [`Step::Query`].
    Query,
    /// [`Step::Classified`].
    Classified,
    /// [`Step::Phase`].
    Phase,
    /// [`Step::EdgeChecked`].
    EdgeChecked,
    /// [`Step::NodeRemoved`].
    NodeRemoved,
}

impl StepKind {
    /// Every kind.
    pub const ALL: [StepKind; 10] = [
        StepKind::Sample,
        StepKind::Node,
        StepKind::Edge,
        StepKind::EdgeAdded,
        StepKind::Attempt,
        StepKind::Query,
        StepKind::Classified,
        StepKind::Phase,
        StepKind::EdgeChecked,
        StepKind::NodeRemoved,
    ];
}

impl Step<'_> {
    /// Its kind.
    pub fn kind(&self) -> StepKind {
        match self {
            Step::Sample(_) => StepKind::Sample,
            Step::Node { .. } => StepKind::Node,
            Step::Edge { .. } => StepKind::Edge,
            Step::EdgeAdded { .. } => StepKind::EdgeAdded,
            Step::Attempt { .. } => StepKind::Attempt,
            Step::Query(_) => StepKind::Query,
            Step::Classified(_) => StepKind::Classified,
            Step::Phase(_) => StepKind::Phase,
            Step::EdgeChecked { .. } => StepKind::EdgeChecked,
            Step::NodeRemoved { .. } => StepKind::NodeRemoved,
        }
    }
}

/// What the folds leave at the end of the log, from which the report is made.
#[derive(Debug, Default)]
pub struct Findings {
    /// One row per bin.
    pub bins: Vec<Bin>,
    /// One row per node.
    pub nodes: Vec<NodeRow>,
    /// One row per region and bin.
    pub regions: Vec<RegionRow>,
    /// The region summary (none: regions were not computed).
    pub regions_summary: Option<RegionsSummary>,
    /// First bin of each stage threshold by `stages.rule` (none: not reached).
    pub crossings: [Option<usize>; 3],
    /// The same by the first-fall rule.
    pub crossings_first_fall: [Option<usize>; 3],
    /// The same by the stay-below rule.
    pub crossings_stay_below: [Option<usize>; 3],
    /// Node count at which each witness query was first solved.
    pub queries_first_solved: BTreeMap<String, Option<u64>>,
    /// When every witness query had first been solved.
    pub first_solution: Option<crate::rows::FirstSolution>,
    /// The first witness query's last path length.
    pub solution_length: Option<f64>,
    /// Offline tests and their collision checks (p > 0).
    pub offline_tests: Option<(u64, u64)>,
    /// Component diameters computed, and how many of those are not proven exact.
    pub diameter_work: (u64, u64),
    /// Certified diameters' full traversals (sources set up, one-off eccentricities) and
    /// re-centrings.
    pub diameter_traversals: (u64, u64),
    /// The goal region and when it was reached.
    pub goal_region: Option<GoalRegionSummary>,
    /// The run's `/run/end`.
    pub run_end: Option<RunEnd>,
    /// The log ended without its footer or `/run/end`.
    pub truncated: bool,
    /// One row per phase (one for a run of one planner).
    pub phases: Vec<PhaseRow>,
    /// The columns users' folds added to the bins, in the order of [`Bin::extra`].
    pub extra_columns: Vec<ExtraColumn>,
    /// What folds left besides rows (a [`crate::trace::Trace`], a user fold's own values).
    pub artefacts: crate::artefacts::Artefacts,
}

/// One metric family, folded over the event stream. Every method has a default that does
/// nothing, so a fold implements only what it uses.
pub trait Fold: Send {
    /// Whether the fold reads [`Model::configs`] (they are kept only if some fold does).
    fn needs_configs(&self) -> bool {
        false
    }

    /// The kinds of step [`Fold::step`] is called with (all by default): the replay calls a
    /// fold only for these, which keeps folds that read few kinds off the per-event path.
    fn steps(&self) -> &'static [StepKind] {
        &StepKind::ALL
    }

    /// One event, of a kind in [`Fold::steps`].
    fn step(&mut self, model: &mut Model, step: Step<'_>) {
        let _ = (model, step);
    }

    /// The columns of `bins.csv` this fold adds after planscope's (none by default; planscope's
    /// own folds declare theirs in `columns.rs`). At each [`Fold::close_bin`] the fold pushes
    /// one value per column onto [`Bin::extra`], in this order; a missing value is written as
    /// empty, extra ones are dropped.
    fn columns(&self) -> Vec<ExtraColumn> {
        Vec::new()
    }

    /// The open bin closes (`last`: at the end of the log): write this fold's columns of `bin`.
    fn close_bin(&mut self, model: &mut Model, bin: &mut Bin, last: bool) {
        let _ = (model, bin, last);
    }

    /// The log ended: write this fold's part of the findings (after every bin closed; the node
    /// rows are in `out.nodes`).
    fn finish(&mut self, model: &mut Model, out: &mut Findings) {
        let _ = (model, out);
    }
}
