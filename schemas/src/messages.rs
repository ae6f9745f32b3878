//! Serde types of the log messages: the one source of truth of the contract. The JSON Schema
//! files under `schemas/schemas/` are generated from these types (their doc comments become the
//! `description`s), and a test fails when a file is not what the types generate.
//!
//! Readers are lenient: unknown fields are ignored (no `deny_unknown_fields`), so a reader of
//! version 2.0 reads a 2.1 log whose messages carry fields added since. Writers are strict: the
//! writer-side tests validate every message against the schema closed to its own fields.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// First message of every log: what ran, on what, with which settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunStart {
    /// [`crate::SCHEMA_VERSION`] of the writer.
    pub schema_version: String,
    /// The planner and its effective parameters.
    pub planner: PlannerInfo,
    /// The problem planned on.
    pub problem: ProblemInfo,
    /// Seed of the run's one ChaCha RNG.
    pub seed: u64,
    /// The local planner used for every edge attempt.
    pub local_planner: LocalPlannerInfo,
    /// The distance metric used for neighbours and edge lengths.
    pub distance: DistanceInfo,
    /// The program that wrote the log.
    pub software: Software,
    /// How `log_time` was stamped.
    pub clock: Clock,
    /// Wall-clock start, RFC 3339 UTC; null under the logical clock.
    pub started_at: Option<String>,
    /// The problem's goal region (seed Table X: samples until the roadmap reaches it), if it has
    /// one. Added in 2.0; a 1.x log has none here and its readers look in the embedded problem.
    #[serde(default)]
    pub goal_region: Option<GoalRegion>,
    /// `record --switch-at STAGE --then ...` (the seed's IMG change of strategy): the stage
    /// that ends each phase but the last, and every phase's planner in order (the first is the
    /// one that starts; `planner` then names them all, `a>b>c`). Null for a one-planner run.
    /// Since 2.3.
    #[serde(default)]
    pub switch: Option<Switch>,
}

/// The phases of a run that switches planners at a learning stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Switch {
    /// The stage whose start (first crossing, over the phase's own bins) ends a phase.
    pub at: String,
    /// Each phase's planner, in order.
    pub phases: Vec<PlannerInfo>,
}

/// A phase of a switching run began: every event after it, up to the next, is its planner's.
/// Written at the start of each phase (phase 0 before the first sample). Since 2.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PhaseStarted {
    /// Index into `RunStart.switch.phases`.
    pub phase: u32,
    /// The phase's planner.
    pub planner: String,
    /// Nodes already in the roadmap: the phase's first node has this id.
    pub nodes: u64,
    /// Samples already drawn.
    pub samples: u64,
    /// Planner iterations so far.
    pub iteration: u64,
    /// The stage whose start ended the phase before (null for phase 0).
    pub after_stage: Option<String>,
    /// The bin of that stage's crossing, over the previous phase's bins (`analyze`'s
    /// `phases.csv` reports the same).
    pub after_bin: Option<u64>,
}

/// A ball in C-space around a goal configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GoalRegion {
    /// Centre configuration.
    pub center: Vec<f64>,
    /// Radius in the run's distance metric.
    pub radius: f64,
}

/// Planner identity and parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlannerInfo {
    /// Command-line name of the planner, e.g. `basic-prm`.
    pub name: String,
    /// Every parameter with the value used (defaults included), sorted by name.
    pub params: BTreeMap<String, Value>,
    /// Expansion step of tree planners (their `q`), if the planner has one.
    pub expansion_step: Option<f64>,
}

/// Problem identity and C-space description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ProblemInfo {
    /// Problem name.
    pub name: String,
    /// SHA-256 (hex) of the problem file as embedded in the attachment `attachment`.
    pub sha256: String,
    /// Name of the attachment that holds the problem file.
    pub attachment: String,
    /// Degrees of freedom (a unit quaternion is 3 DOF over 4 coordinates).
    pub dof: u32,
    /// One name per coordinate of a configuration vector, e.g. `x`, `y`, `qx`, `j1`.
    pub dof_names: Vec<String>,
    /// `[low, high]` per coordinate.
    pub bounds: Vec<[f64; 2]>,
    /// Per-coordinate weight of the distance metric.
    pub weights: Vec<f64>,
}

/// Local planner settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LocalPlannerInfo {
    /// Local planner name, e.g. `straight-line`.
    pub name: String,
    /// Largest workspace displacement between two checked configurations.
    pub resolution: f64,
}

/// Distance metric settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DistanceInfo {
    /// `scaled-euclidean` or `euclidean`.
    pub metric: String,
    /// Weight of the translational part.
    pub translation_weight: f64,
    /// Weight of the rotational part.
    pub rotation_weight: f64,
}

/// The writing program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Software {
    /// Program name.
    pub name: String,
    /// Program version.
    pub version: String,
}

/// How `log_time` is stamped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Clock {
    /// Nanoseconds since the run started.
    Wall,
    /// `log_time` equals the message sequence; no wall time anywhere in the file.
    Logical,
}

/// Why a planner drew a sample, tried a motion or took something out: a word of its own
/// choosing. Borrowed where it can be (a planner's literal; a decoded word that is one of
/// [`PURPOSES`]), so neither a planner nor a reader allocates one per message.
pub type Purpose = Cow<'static, str>;

/// The purposes planscope's own planners log, the most frequent first.
pub const PURPOSES: &[&str] = &[
    "connect",
    "node",
    "extend",
    "rrt-target",
    "rrt-expand",
    "query",
    "path",
    "start",
    "goal",
    "root",
    "parent",
    "connector",
    "gauss-pair",
    "bridge-end",
    "bridge-mid",
    "obprm-seed",
    "obprm-push",
    "maprm-seed",
    "maprm-retract",
    "maprm-push",
    "hard-region",
    "walk",
    "visibility",
];

/// `word` as a [`Purpose`]: borrowed from [`PURPOSES`] when it is one of them, else a copy.
pub fn purpose(word: &str) -> Purpose {
    match PURPOSES.iter().find(|p| **p == word) {
        Some(p) => Cow::Borrowed(p),
        None => Cow::Owned(word.to_owned()),
    }
}

/// A configuration the planner drew or derived, and whether it is valid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Sample {
    /// Unique in the run.
    pub id: u64,
    /// Planner iteration that drew it.
    pub iteration: u64,
    /// The configuration.
    pub config: Vec<f64>,
    /// Collision-free and within bounds.
    pub valid: bool,
    /// What the planner drew it for, e.g. `node`, `obprm-seed`, `gauss-pair`.
    pub purpose: Purpose,
    /// Collision checks spent on it.
    pub checks: u64,
}

/// A node added to the roadmap or to a tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NodeAdded {
    /// Node id, unique in the run.
    pub node: u64,
    /// Sample it came from; null when the node was made by a motion (a tree extension).
    pub sample: Option<u64>,
    /// Planner iteration.
    pub iteration: u64,
    /// The configuration.
    pub config: Vec<f64>,
    /// Tree index for tree planners, else null.
    pub tree: Option<u32>,
    /// Parent node in its tree, null for roots and roadmap nodes.
    pub parent: Option<u64>,
}

/// One local-planner call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EdgeAttempt {
    /// Node the motion starts from.
    pub from: u64,
    /// Node the motion goes to, or null when it goes to `target`.
    pub to: Option<u64>,
    /// Target configuration when `to` is null.
    pub target: Option<Vec<f64>>,
    /// The local planner found the motion collision-free.
    pub success: bool,
    /// An edge was placed in the graph.
    pub added: bool,
    /// Collision checks spent.
    pub checks: u64,
    /// Length of the motion in the distance metric (the edge's weight when it is added).
    pub length: f64,
    /// Planner iteration.
    pub iteration: u64,
    /// Why it was tried: `connect`, `extend`, `merge-trees`, `query`, ...
    pub purpose: Purpose,
    /// The edge was placed without checking the motion (a lazy planner's): `success` is then
    /// true and `checks` 0, and an `/edges/checked` message may later check it (and take it
    /// out). Absent (false) before 2.4.
    #[serde(default, skip_serializing_if = "is_false")]
    pub unchecked: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A lazy planner's check of an edge it placed unchecked (`EdgeAttempt.unchecked`): the
/// motion is valid and the edge stays, or it is not and the edge leaves the graph. Since 2.4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EdgeChecked {
    /// One end of the edge.
    pub from: u64,
    /// The other end.
    pub to: u64,
    /// The local planner found the motion collision-free; false: the edge was removed.
    pub valid: bool,
    /// Collision checks spent.
    pub checks: u64,
    /// Planner iteration.
    pub iteration: u64,
    /// Why it was checked: `path` (it lay on a candidate path), ...
    pub purpose: Purpose,
}

/// A node taken out of the graph with every edge it still has (a lazy planner's node found
/// invalid, say); its id is not reused. Since 2.4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NodeRemoved {
    /// The node.
    pub node: u64,
    /// Collision checks spent deciding it.
    pub checks: u64,
    /// Planner iteration.
    pub iteration: u64,
    /// Why: `invalid`, ...
    pub purpose: Purpose,
}

/// Outcome of a tree growth attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum GrowthOutcome {
    /// The target was reached.
    Reached,
    /// Moved towards the target but stopped short.
    Advanced,
    /// No progress.
    Trapped,
}

/// One tree growth attempt from a growth site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GrowthAttempt {
    /// The growth site.
    pub site: u64,
    /// Tree of the site.
    pub tree: Option<u32>,
    /// Configuration grown towards.
    pub target: Vec<f64>,
    /// What happened.
    pub outcome: GrowthOutcome,
    /// Node created, if any.
    pub new_node: Option<u64>,
    /// Step size used.
    pub step: f64,
    /// Planner iteration.
    pub iteration: u64,
}

/// One witness-query attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Query {
    /// Query name from the problem file.
    pub name: String,
    /// Start configuration.
    pub start: Vec<f64>,
    /// Goal configuration.
    pub goal: Vec<f64>,
    /// A path was found.
    pub solved: bool,
    /// Node ids of the path, empty when unsolved.
    pub path: Vec<u64>,
    /// Path length, null when unsolved.
    pub length: Option<f64>,
    /// Planner iteration.
    pub iteration: u64,
    /// Roadmap node count when tried.
    pub nodes: u64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum StopReason {
    /// Reached the node limit.
    Nodes,
    /// Reached the iteration limit.
    Iterations,
    /// Reached the time limit.
    Time,
    /// Every witness query was solved.
    Solved,
    /// Interrupted by the user (Ctrl-C, SIGTERM, SIGHUP).
    Interrupted,
    /// The planner's own stop rule (visibility-PRM: `max_failures` free samples in a row that
    /// added neither a guard nor a connector). Since 2.1.
    Planner,
    /// `record --stop-at`: the learning stage named there started (the first bin at which both
    /// diameters' rates of change fall below its threshold), as the analysis folds fed live
    /// found; the `planscope.stop-at` metadata record says which stage, bin and configuration.
    /// Since 2.2.
    Stage,
    /// A reason this reader does not know (a newer minor version's); never written. Since 2.1.
    #[serde(other)]
    Other,
}

/// Totals of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Counts {
    /// Planner iterations.
    pub iterations: u64,
    /// `/samples` messages.
    pub samples: u64,
    /// `/nodes` messages.
    pub nodes: u64,
    /// `/edges` messages (attempts).
    pub edges: u64,
    /// Edges added to the graph.
    pub edges_added: u64,
    /// `/growth` messages.
    pub growth: u64,
    /// `/queries` messages.
    pub queries: u64,
    /// Collision checks.
    pub checks: u64,
}

/// Time per phase in nanoseconds; every field null under the logical clock.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Timing {
    /// Drawing and checking samples.
    pub sampling_ns: Option<u64>,
    /// Local planning.
    pub connection_ns: Option<u64>,
    /// Nearest-neighbour search.
    pub neighbour_ns: Option<u64>,
    /// Whole run.
    pub total_ns: Option<u64>,
}

/// Last message of every complete log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunEnd {
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Totals.
    pub counts: Counts,
    /// Time per phase.
    pub time: Timing,
}

/// Any message between `/run/start` and `/run/end`.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// On `/samples`.
    Sample(Sample),
    /// On `/nodes`.
    Node(NodeAdded),
    /// On `/edges`.
    Edge(EdgeAttempt),
    /// On `/growth`.
    Growth(GrowthAttempt),
    /// On `/queries`.
    Query(Query),
    /// On `/run/phase` (since 2.3).
    Phase(PhaseStarted),
    /// On `/edges/checked` (since 2.4).
    EdgeChecked(EdgeChecked),
    /// On `/nodes/removed` (since 2.4).
    NodeRemoved(NodeRemoved),
}

impl Event {
    /// The topic the event is written on.
    pub fn topic(&self) -> &'static str {
        use crate::topics::*;
        match self {
            Event::Sample(_) => SAMPLES,
            Event::Node(_) => NODES,
            Event::Edge(_) => EDGES,
            Event::Growth(_) => GROWTH,
            Event::Query(_) => QUERIES,
            Event::Phase(_) => RUN_PHASE,
            Event::EdgeChecked(_) => EDGES_CHECKED,
            Event::NodeRemoved(_) => NODES_REMOVED,
        }
    }

    /// Serializes the event's message (without the enum wrapper) as JSON into `out`.
    pub fn write_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        match self {
            Event::Sample(m) => {
                crate::json_out::sample(m, out);
                Ok(())
            }
            Event::Node(m) => {
                crate::json_out::node(m, out);
                Ok(())
            }
            Event::Edge(m) => {
                crate::json_out::edge(m, out);
                Ok(())
            }
            Event::Growth(m) => {
                crate::json_out::growth(m, out);
                Ok(())
            }
            Event::Query(m) => serde_json::to_writer(out, m),
            Event::Phase(m) => serde_json::to_writer(out, m),
            Event::EdgeChecked(m) => serde_json::to_writer(out, m),
            Event::NodeRemoved(m) => serde_json::to_writer(out, m),
        }
    }

    /// How the recorder writes the event: its topic's [`crate::MessageSchema::encoding`]
    /// (protobuf for samples, nodes, edge and growth attempts, JSON for the rest).
    pub fn encoding(&self) -> crate::Encoding {
        crate::schema_for(self.topic()).map_or(crate::Encoding::Json, |s| s.encoding)
    }

    /// Serializes the event's message in [`Event::encoding`] into `out` (the four protobuf
    /// kinds matched directly: this runs once per message on the writer thread).
    pub fn write(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        match self {
            Event::Sample(m) => crate::proto_out::sample(m, out),
            Event::Node(m) => crate::proto_out::node(m, out),
            Event::Edge(m) => crate::proto_out::edge(m, out),
            Event::Growth(m) => crate::proto_out::growth(m, out),
            _ => return self.write_json(out),
        }
        Ok(())
    }

    /// Parses a message of `topic` written in `encoding` (its channel's); `None` when `topic`
    /// carries no event. JSON is read on every topic, protobuf on the four topics the recorder
    /// writes in it; the size caps of [`Event::from_json`] apply to both.
    pub fn decode(
        topic: &str,
        encoding: crate::Encoding,
        data: &[u8],
    ) -> Option<Result<Event, String>> {
        use crate::topics::*;
        if encoding == crate::Encoding::Json {
            return Event::from_json(topic, data).map(|r| r.map_err(|e| e.to_string()));
        }
        if data.len() > MAX_EVENT_BYTES {
            return Some(Err(format!(
                "{} bytes, over the {MAX_EVENT_BYTES} bytes a {topic} message may have",
                data.len()
            )));
        }
        Some(match topic {
            SAMPLES => crate::proto_in::sample(data).map(Event::Sample),
            NODES => crate::proto_in::node(data).map(Event::Node),
            EDGES => crate::proto_in::edge(data).map(Event::Edge),
            GROWTH => crate::proto_in::growth(data).map(Event::Growth),
            QUERIES | RUN_PHASE | EDGES_CHECKED | NODES_REMOVED => Err(format!(
                "protobuf on {topic}, which planscope writes and reads as JSON only"
            )),
            _ => return None,
        })
    }

    /// Parses a message of `topic` from JSON; `None` when `topic` carries no event. A message
    /// longer than its topic's cap ([`MAX_EVENT_BYTES`], [`MAX_QUERY_BYTES`]) is refused before
    /// it is decoded, so a forged array cannot make the decoder allocate gigabytes.
    pub fn from_json(topic: &str, data: &[u8]) -> Option<serde_json::Result<Event>> {
        use crate::topics::*;
        let cap = if topic == QUERIES {
            MAX_QUERY_BYTES
        } else {
            MAX_EVENT_BYTES
        };
        if data.len() > cap {
            return Some(Err(serde::de::Error::custom(format!(
                "{} bytes, over the {cap} bytes a {topic} message may have",
                data.len()
            ))));
        }
        Some(match topic {
            // The writer's own layout first; anything else is serde_json's (json_in.rs).
            SAMPLES => fast_or_serde(data, crate::json_in::sample).map(Event::Sample),
            NODES => fast_or_serde(data, crate::json_in::node).map(Event::Node),
            EDGES => fast_or_serde(data, crate::json_in::edge).map(Event::Edge),
            GROWTH => fast_or_serde(data, crate::json_in::growth).map(Event::Growth),
            QUERIES => serde_json::from_slice(data).map(Event::Query),
            RUN_PHASE => serde_json::from_slice(data).map(Event::Phase),
            EDGES_CHECKED => serde_json::from_slice(data).map(Event::EdgeChecked),
            NODES_REMOVED => serde_json::from_slice(data).map(Event::NodeRemoved),
            _ => return None,
        })
    }
}

fn fast_or_serde<T: serde::de::DeserializeOwned>(
    data: &[u8],
    fast: fn(&[u8]) -> Option<T>,
) -> serde_json::Result<T> {
    match fast(data) {
        Some(v) => Ok(v),
        None => serde_json::from_slice(data),
    }
}

/// The largest `/samples`, `/nodes`, `/edges`, `/growth` or `/run/phase` message a reader
/// decodes: a configuration of 4096 coordinates, each at its longest (24 bytes), is under
/// 100 KiB, so this leaves the rest of the message 16 times room.
pub const MAX_EVENT_BYTES: usize = 1 << 20;

/// The largest `/queries` message a reader decodes: a path through 2,000,000 nodes of
/// 8-digit ids with its two configurations.
pub const MAX_QUERY_BYTES: usize = 20 << 20;
