//! The analysis' rows and totals: one row type per output file (`bins.csv`, `nodes.csv`,
//! `regions.csv`, `phases.csv`) and the summary's parts. They sit below the folds, the columns
//! and the report, which fill and write them; this module imports none of those.

use crate::config::Config;
use planscope_schemas::{NodeClass, PerClass, RunEnd, Stage};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A bin's stage by its name, empty while unlabelled.
fn stage_or_empty<S: serde::Serializer>(s: &Option<Stage>, ser: S) -> Result<S::Ok, S::Error> {
    ser.serialize_str(s.map_or("", Stage::name))
}

/// One row of `bins.csv`; counts are cumulative unless named `new_`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Bin {
    /// Bin index from 0.
    pub bin: u64,
    /// Nodes at the end of the bin.
    pub nodes: u64,
    /// Samples drawn.
    pub samples: u64,
    /// Valid samples.
    pub valid_samples: u64,
    /// Collision checks (samples and motions).
    pub checks: u64,
    /// Local-planner calls.
    pub edges_tried: u64,
    /// Edges in the graph.
    pub edges_added: u64,
    /// Log time at the end of the bin.
    pub log_time: u64,
    /// Seconds since the run started, under the wall clock.
    pub time_s: Option<f64>,
    /// Connected components.
    pub components: u64,
    /// Nodes of the largest component.
    pub largest_component: u64,
    /// Diameter of the largest component.
    pub max_diameter: f64,
    /// Sum of all components' diameters.
    pub sum_diameter: f64,
    /// Proven upper bound of `max_diameter` (equal to it where exact).
    pub max_diameter_upper: f64,
    /// Proven upper bound of `sum_diameter`.
    pub sum_diameter_upper: f64,
    /// Bin whose end the diameters were measured at (`global.diameter_every`).
    pub diameter_bin: u64,
    /// Rate of change of `max_diameter` (equation 6.1).
    pub delta_max_diameter: f64,
    /// Rate of change of `sum_diameter`.
    pub delta_sum_diameter: f64,
    /// Learning stage, by `stages.rule` (`None` until the run's end labels the bins).
    #[serde(serialize_with = "stage_or_empty")]
    pub stage: Option<Stage>,
    /// Learning stage by the first-fall rule.
    #[serde(serialize_with = "stage_or_empty")]
    pub stage_first_fall: Option<Stage>,
    /// Learning stage by the stay-below rule.
    #[serde(serialize_with = "stage_or_empty")]
    pub stage_stay_below: Option<Stage>,
    /// Every component's diameter at this bin is proven exact (false: some are lower bounds).
    pub diameter_exact: bool,
    /// New nodes of each class in this bin (create, merge, expand, oversample).
    pub new_nodes: PerClass<u64>,
    /// Nodes of each class so far.
    pub classified: PerClass<u64>,
    /// Nodes used as growth sites so far.
    pub growth_sites: u64,
    /// Growth sites with V_g in [0,1/3), [1/3,2/3), [2/3,1].
    pub visibility: [u64; 3],
    /// Witness queries solved at least once.
    pub queries_solved: u64,
    /// Coverage regions and growth sites (when coverage regions are computed).
    pub coverage: Option<(u64, u64)>,
    /// The cells of the columns users' folds add ([`ExtraColumn`], from
    /// [`crate::fold::Fold::columns`]), in the order the folds were added; empty without them.
    #[serde(skip)]
    pub extra: Vec<f64>,
}

/// One row of `nodes.csv`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct NodeRow {
    /// Node id.
    pub node: u64,
    /// Bin it arrived in.
    pub bin: u64,
    /// Planner iteration.
    pub iteration: u64,
    /// Tree, for tree planners.
    pub tree: Option<u32>,
    /// Class.
    pub class: Option<NodeClass>,
    /// E(v).
    pub expansion: f64,
    /// Name (smallest node id) of its component once its attempts were in.
    pub component: u32,
    /// Growth attempts at it (a_g).
    pub growth_attempts: u32,
    /// Successful ones (s_g).
    pub growth_successes: u32,
    /// V_g = s_g / a_g; none if never a growth site.
    pub visibility: Option<f64>,
    /// Neighbour pairs tested offline for its class (p > 0).
    pub offline_tests: u32,
    /// Final region memberships: feature group, coverage regions (`;`-separated), gap box,
    /// gain box.
    pub regions: [String; 4],
}

/// One class's totals.
#[derive(Debug, Clone, Serialize)]
pub struct ClassTotal {
    /// Nodes of the class.
    pub count: u64,
    /// Their share of all nodes.
    pub proportion: f64,
}

/// Growth-site visibility totals (seed Table I).
#[derive(Debug, Clone, Serialize)]
pub struct VisibilityTotal {
    /// Shares of all nodes, as the seed's Table I gives them: growth sites with V_g in
    /// [0, 1/3), [1/3, 2/3) and [2/3, 1], and nodes never used as a growth site.
    pub of_nodes: VisibilityOfNodes,
    /// Nodes used as growth sites.
    pub growth_sites: u64,
    /// Their share of all nodes.
    pub growth_site_fraction: f64,
    /// Share of growth sites with V_g in [0, 1/3).
    pub low: f64,
    /// ... in [1/3, 2/3).
    pub mid: f64,
    /// ... in [2/3, 1].
    pub high: f64,
}

/// Table I's visibility shares: of all nodes.
#[derive(Debug, Clone, Serialize)]
pub struct VisibilityOfNodes {
    /// Growth sites with V_g in [0, 1/3), over all nodes.
    pub low: f64,
    /// ... in [1/3, 2/3).
    pub mid: f64,
    /// ... in [2/3, 1].
    pub high: f64,
    /// Nodes never used as a growth site.
    pub not_sites: f64,
}

/// A learning-stage transition.
#[derive(Debug, Clone, Serialize)]
pub struct Crossing {
    /// The threshold on both diameters' rates of change.
    pub threshold: f64,
    /// The bin the stage starts at by the rule of the list (null: never).
    pub bin: Option<u64>,
    /// Nodes at the end of that bin: the node at which the rule fired (the bin's rates of change
    /// are known only once it closes).
    pub nodes: Option<u64>,
}

/// The `regions` section of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RegionsSummary {
    /// Coverage radius used (null: no coverage regions, the log's C-space is not one planscope knows).
    pub coverage_radius: Option<f64>,
    /// Coverage regions at the end.
    pub coverage_regions: u64,
    /// Coverage regions / growth sites at the end.
    pub coverage_rate: f64,
    /// Final axis-aligned boxes per split family.
    pub boxes: BTreeMap<&'static str, Vec<String>>,
    /// Every region's statistics at the last bin (all families).
    pub last_bin: Vec<RegionRow>,
}

/// The goal region of the problem and when the roadmap first reached it (seed Table X).
#[derive(Debug, Clone, Serialize)]
pub struct GoalRegionSummary {
    /// Centre (translation coordinates).
    pub center: Vec<f64>,
    /// Radius.
    pub radius: f64,
    /// The first node inside it (null: never).
    pub reached: Option<GoalReached>,
}

/// The first node whose translation lies in the goal region.
#[derive(Debug, Clone, Serialize)]
pub struct GoalReached {
    /// Samples drawn up to and including the node's.
    pub samples: u64,
    /// Nodes then (the node included).
    pub nodes: u64,
    /// Log time of the node.
    pub log_time: u64,
}

/// The first moment every witness query of the run had been solved (the end of the first query
/// round in which each was solved at least once), as OMPL's benchmarks report it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FirstSolution {
    /// Nodes then.
    pub nodes: u64,
    /// Samples drawn until then.
    pub samples: u64,
    /// Collision checks made until then (samples, motions and query attachments).
    pub checks: u64,
    /// Log time of that round's last query.
    pub log_time: u64,
    /// Seconds from the start of the run (wall-clock logs only).
    pub seconds: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The log file.
    pub log: String,
    /// SHA-256 of the log file, to tie the analysis to its input.
    pub log_sha256: String,
    /// The configuration used (re-run with it for the same result).
    pub config: Config,
    /// planscope version that analyzed.
    pub analyzer_version: String,
    /// Planner name.
    pub planner: String,
    /// The planner's parameters as recorded (runs are grouped on them).
    pub params: BTreeMap<String, serde_json::Value>,
    /// Problem name.
    pub problem: String,
    /// Seed of the run.
    pub seed: u64,
    /// When the run started (RFC 3339; null under the logical clock).
    pub started_at: Option<String>,
    /// SHA-256 of the embedded problem file.
    pub problem_sha256: String,
    /// How the log's times were stamped (modeling times need `wall`).
    pub clock: planscope_schemas::Clock,
    /// The log ended without its footer or `/run/end`.
    pub truncated: bool,
    /// Nodes.
    pub nodes: u64,
    /// Edges in the graph.
    pub edges: u64,
    /// Connected components.
    pub components: u64,
    /// Nodes of the largest component.
    pub largest_component: u64,
    /// Diameter of the largest component.
    pub max_diameter: f64,
    /// Sum of component diameters.
    pub sum_diameter: f64,
    /// Node classes.
    pub classes: BTreeMap<&'static str, ClassTotal>,
    /// Growth-site visibility.
    pub visibility: VisibilityTotal,
    /// Transitions for t_hg, t_md, t_lw, by `stages.rule`.
    pub stages: Vec<Crossing>,
    /// The same by the first-fall rule: the first bin i >= k where both rates are below.
    pub stages_first_fall: Vec<Crossing>,
    /// The same by the stay-below rule: the first bin after which both stay below.
    pub stages_stay_below: Vec<Crossing>,
    /// Goal region reached (null: the problem has none, or is not embedded).
    pub goal_region: Option<GoalRegionSummary>,
    /// Node count at which each witness query was first solved (null: never).
    pub queries_first_solved: BTreeMap<String, Option<u64>>,
    /// When every witness query had first been solved (null: never, or no queries).
    pub first_solution: Option<FirstSolution>,
    /// Length of the first witness query's last path found (its final solution; null: never
    /// solved).
    pub solution_length: Option<f64>,
    /// Local-planner calls made offline for node classes (p > 0), and their collision checks.
    pub offline_tests: Option<(u64, u64)>,
    /// Component diameters computed during the replay.
    pub diameter_computations: u64,
    /// Of those, the ones not proven exact: certified intervals wider than a point (`auto`), or
    /// the sweep's lower bounds where its budget ran out (`sweep`).
    pub diameter_lower_bounds: u64,
    /// Full traversals the certified diameters spent (sources set up, one-off eccentricities):
    /// their cost beyond the per-edge updates.
    pub diameter_traversals: u64,
    /// Times a component's sources were chosen again (re-centred).
    pub diameter_recentred: u64,
    /// Region-level metrics (null when disabled).
    pub regions: Option<RegionsSummary>,
    /// What `record --stop-at` decided while planning (the log's `planscope.stop-at` record:
    /// stage, threshold, rule, bin, nodes, config), if it did; `stages` holds the same
    /// crossing, found again after the fact.
    pub stop_at: Option<BTreeMap<String, String>>,
    /// Per-phase metrics (`phases.csv`): one row per planner of a `record --switch-at` run,
    /// one for a run of one planner.
    pub phases: Vec<PhaseRow>,
    /// The run's `/run/end`, if present.
    pub run_end: Option<RunEnd>,
}

/// One row of `regions.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionRow {
    /// Bin.
    pub bin: u64,
    /// Family.
    pub family: &'static str,
    /// Region name.
    pub region: String,
    /// Nodes in it.
    pub nodes: u64,
    /// Their share of all nodes.
    pub share: f64,
    /// Classes of its nodes (create, merge, expand, oversample).
    pub classes: PerClass<u64>,
    /// Samples in it (spatial families; 0 otherwise).
    pub samples: u64,
    /// Valid / invalid entropy of those samples (bits).
    pub entropy: f64,
    /// Components of the roadmap restricted to the region.
    pub components: u64,
    /// Diameter (hops) of its largest component.
    pub max_diameter: f64,
    /// Sum of its components' diameters.
    pub sum_diameter: f64,
    /// Bin the three subgraph figures are from (they are re-walked on `subgraph_every`).
    pub subgraph_bin: Option<u64>,
    /// Standard deviation per coordinate.
    pub dof_std: Vec<f64>,
    /// Coordinates from the most constrained (smallest spread relative to its bounds) on.
    pub constrained: Coordinates,
    /// Nodes that joined in this bin.
    pub recent_nodes: u64,
    /// Their classes (as known at the bin's end).
    pub recent_classes: PerClass<u64>,
    /// Samples located in it in this bin.
    pub recent_samples: u64,
    /// Their valid / invalid entropy.
    pub recent_entropy: f64,
}

/// One row of `phases.csv` (and of `summary.json`'s `phases`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PhaseRow {
    /// Index from 0.
    pub phase: u32,
    /// The phase's planner.
    pub planner: String,
    /// Its first node's id (nodes before it are earlier phases').
    pub first_node: u64,
    /// The bin its first node fell in; its stage crossings are over bins from here on.
    pub first_bin: u64,
    /// Nodes it added.
    pub nodes: u64,
    /// Samples it drew.
    pub samples: u64,
    /// Of those, valid.
    pub valid_samples: u64,
    /// Collision checks it made (samples and motions).
    pub checks: u64,
    /// Local-planner calls it made.
    pub edges_tried: u64,
    /// Edges it added.
    pub edges_added: u64,
    /// Classes of the nodes it added (cc-create, cc-merge, cc-expand, cc-oversample).
    pub new_nodes: PerClass<u64>,
    /// Connected components when it ended.
    pub components: u64,
    /// Witness queries solved (at least once) when it ended.
    pub queries_solved: u64,
    /// Seconds it ran (wall-clock logs only).
    pub time_s: Option<f64>,
    /// What ended it: the stage whose start switched to the next phase, or the run's stop
    /// reason for the last.
    pub ended_by: String,
    /// First bin of each stage (t_hg, t_md, t_lw) by the first-fall rule over the phase's own
    /// bins, up to its end (none: not within the phase).
    pub crossings: [Option<u64>; 3],
}

/// `a / b`, or 0 when `b` is 0 (shares of empty totals).
pub fn share(a: u64, b: u64) -> f64 {
    if b == 0 {
        0.0
    } else {
        a as f64 / b as f64
    }
}

/// Names of the three stage thresholds of `stages.thresholds`, in order.
pub const STAGE_NAMES: [&str; 3] = ["t_hg", "t_md", "t_lw"];

/// What the classifier decided about one node.
#[derive(Debug, Clone, PartialEq)]
pub struct Classified {
    /// The node.
    pub node: u32,
    /// Its class.
    pub class: NodeClass,
    /// E(v).
    pub expansion: f64,
    /// Name (smallest node id) of its component once its attempts were in.
    pub component: u32,
    /// Neighbour pairs tested offline for it.
    pub offline_tests: u32,
}

/// Whether node `node` (ids count up from 0) closes a bin of `bin_size` nodes: the node after
/// a bin's last one does, so a bin's row is final once every event of its nodes is in. A live
/// analysis waits for the folds at the same node.
pub fn closes_bin(node: u64, bin_size: u64) -> bool {
    node > 0 && node.is_multiple_of(bin_size.max(1))
}

/// The bin node `node` falls in (a switching run's phase counts its crossings from the bin of
/// its first node).
pub fn bin_of(node: u64, bin_size: u64) -> u64 {
    node / bin_size.max(1)
}

/// A column a fold of a user's adds to `bins.csv`, after planscope's own: the fold declares it
/// in [`crate::fold::Fold::columns`] and writes its cell of each bin into [`Bin::extra`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExtraColumn {
    /// Name in the CSV header (must not be one of planscope's).
    pub name: String,
    /// Unit, or how the value reads.
    pub unit: String,
    /// What it means.
    pub meaning: String,
}

/// Coordinates in an order (indices into the C-space's coordinates, with their names): the
/// names are shared by every row, so a region row costs no copy of them. Serialised as the
/// list of names.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinates {
    names: Arc<[String]>,
    order: Vec<usize>,
}

impl Coordinates {
    /// `order` over `names`; every index must name one of `names`.
    pub fn new(names: Arc<[String]>, order: Vec<usize>) -> Self {
        debug_assert!(order.iter().all(|&i| i < names.len()));
        Coordinates { names, order }
    }

    /// The coordinate indices, in order.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// The coordinate names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> + '_ {
        self.order.iter().map(|&i| self.names[i].as_str())
    }

    /// The name at `rank` (0: first).
    pub fn get(&self, rank: usize) -> Option<&str> {
        self.order.get(rank).map(|&i| self.names[i].as_str())
    }
}

impl Serialize for Coordinates {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.names())
    }
}
