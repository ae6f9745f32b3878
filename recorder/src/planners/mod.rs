//! The instrumented planners and the run loop they share.
//!
//! Roadmap planners (incremental PRM framework) generate one node per iteration and connect it
//! to its `k` nearest nodes; tree planners select a growth site per iteration and grow from it.
//! Every sample, node, local-planner call, growth attempt and witness query goes to the
//! [`Recorder`].

mod ctx;
pub mod params;
mod prm;
mod tree;

pub use ctx::{Ctx, RunConfig};
pub use params::{ParamSpec, Params};

use crate::error::{Error, Result};
use crate::record::Recorder;
use crate::Problem;
use planscope_schemas::RunEnd;

/// A planner known to planscope.
#[derive(Debug, Clone, Copy)]
pub struct PlannerInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One-line description.
    pub about: &'static str,
    /// Parameters.
    pub params: &'static [ParamSpec],
    /// Parameter holding the expansion step of tree planners.
    pub step_param: Option<&'static str>,
    /// Needs the problem's goal.
    pub needs_goal: bool,
}

macro_rules! p {
    ($name:literal, $default:expr, $min:expr, $max:expr, $int:expr, $help:literal) => {
        ParamSpec {
            name: $name,
            default: $default,
            min: $min,
            max: $max,
            integer: $int,
            help: $help,
        }
    };
}

const K: ParamSpec = p!(
    "k",
    20.0,
    1.0,
    1e6,
    true,
    "nearest nodes each new node is connected to"
);
const STRATEGY: ParamSpec = p!(
    "components",
    0.0,
    0.0,
    1.0,
    true,
    "1: only connect to nodes in other components (components strategy)"
);
const ATTEMPTS: ParamSpec = p!(
    "attempts",
    10.0,
    1.0,
    1e6,
    true,
    "node generation attempts per iteration"
);
const D: ParamSpec = p!(
    "d",
    1.0,
    1e-9,
    1e12,
    false,
    "distance for pairs (Gauss, Bridge) and pushes (OBPRM, MAPRM)"
);
const Q: ParamSpec = p!(
    "q",
    0.05,
    1e-9,
    1.0,
    false,
    "expansion step as a fraction of the workspace diagonal"
);

/// Every planner, in the order `planscope planners` lists them.
pub const PLANNERS: &[PlannerInfo] = &[
    PlannerInfo { name: "basic-prm", about: "uniform sampling PRM", params: &[K, STRATEGY, ATTEMPTS], step_param: None, needs_goal: false },
    PlannerInfo { name: "obprm", about: "obstacle-based PRM: samples pushed to the obstacle boundary", params: &[K, STRATEGY, ATTEMPTS, D], step_param: None, needs_goal: false },
    PlannerInfo { name: "gauss-prm", about: "Gaussian sampling: valid member of a valid/invalid pair at distance ~ d", params: &[K, STRATEGY, ATTEMPTS, D], step_param: None, needs_goal: false },
    PlannerInfo { name: "bridge-test", about: "bridge test: valid midpoint of an invalid pair at distance ~ d", params: &[K, STRATEGY, ATTEMPTS, D], step_param: None, needs_goal: false },
    PlannerInfo { name: "maprm", about: "approximate medial-axis PRM: samples retracted to locally maximal clearance", params: &[K, STRATEGY, ATTEMPTS, D,
        p!("retractions", 20.0, 1.0, 1e6, true, "clearance-ascent steps per sample")], step_param: None, needs_goal: false },
    PlannerInfo { name: "visibility-prm", about: "visibility PRM: keep guards (see no node) and connectors (join components)", params: &[ATTEMPTS], step_param: None, needs_goal: false },
    PlannerInfo { name: "rrt-expand", about: "RRT from the start, one step of q towards each random target", params: &[Q,
        p!("goal_bias", 0.05, 0.0, 1.0, false, "probability of growing towards the goal")], step_param: Some("q"), needs_goal: false },
    PlannerInfo { name: "rrt-connect", about: "two RRTs (start, goal), alternating, with connect attempts", params: &[Q], step_param: Some("q"), needs_goal: true },
    PlannerInfo { name: "est", about: "expansive-space tree: grow from sites of low density within radius q", params: &[Q,
        p!("k", 5.0, 1.0, 1e6, true, "neighbours counted for the density")], step_param: Some("q"), needs_goal: false },
    PlannerInfo { name: "rpp", about: "randomized path planner: descend the distance-to-goal potential, escape by Brownian motion", params: &[Q,
        p!("t", 20.0, 1.0, 1e6, true, "escape trials before a Brownian escape"),
        p!("walk", 10.0, 1.0, 1e6, true, "steps of a Brownian escape")], step_param: Some("q"), needs_goal: true },
];

/// The planner named `name`, or an error listing the valid names.
pub fn planner(name: &str) -> Result<&'static PlannerInfo> {
    PLANNERS.iter().find(|p| p.name == name).ok_or_else(|| {
        Error::Planner(format!(
            "unknown planner '{name}' (planners: {})",
            PLANNERS
                .iter()
                .map(|p| p.name)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// Checks that `info` can run on `problem`.
pub fn check_applicable(info: &PlannerInfo, problem: &Problem) -> Result<()> {
    if info.needs_goal && problem.goal.is_none() {
        return Err(Error::Planner(format!(
            "{} needs a goal, and problem '{}' has none",
            info.name, problem.name
        )));
    }
    // Tree planners grow from the start.
    if info.step_param.is_some() && problem.start.is_none() {
        return Err(Error::Planner(format!(
            "{} needs a start, and problem '{}' has none",
            info.name, problem.name
        )));
    }
    Ok(())
}

/// Runs planner `info` with `params` on `problem`, recording into `rec`.
pub fn run<R: Recorder>(
    info: &PlannerInfo,
    params: &Params,
    problem: &Problem,
    cfg: &RunConfig,
    rec: R,
) -> Result<RunEnd> {
    check_applicable(info, problem)?;
    let mut ctx = Ctx::new(problem, cfg, rec);
    let reason = match info.name {
        "basic-prm" | "obprm" | "gauss-prm" | "bridge-test" | "maprm" => {
            prm::run(info.name, params, &mut ctx)
        }
        "visibility-prm" => prm::run_visibility(params, &mut ctx),
        "rrt-expand" => tree::rrt_expand(params, &mut ctx),
        "rrt-connect" => tree::rrt_connect(params, &mut ctx),
        "est" => tree::est(params, &mut ctx),
        "rpp" => tree::rpp(params, &mut ctx),
        other => {
            return Err(Error::Planner(format!(
                "planner '{other}' has no implementation"
            )))
        }
    };
    Ok(ctx.finish(reason))
}
