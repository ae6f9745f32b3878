//! The [`Planner`] trait, the registry of the eleven instrumented planners, and the run loop they
//! share.
//!
//! Roadmap planners (incremental PRM framework) generate one node per iteration and connect it
//! to its `k` nearest nodes; tree planners select a growth site per iteration and grow from it.
//! Every sample, node, local-planner call, growth attempt and witness query goes to the
//! [`Recorder`] through the [`Ctx`] calls that both act and record.
//!
//! # Adding a planner
//! One file with a type that implements [`Planner`] (its [`PlannerInfo`], how it reads its
//! [`Params`], and its loop), and one line in the `registry!` below; `planscope planners`,
//! `record --planner`, sweeps and parameter checks pick it up from there. A planner outside this
//! crate implements the same trait and runs with [`crate::session::run_planner`] or
//! [`crate::session::record_planner`] (see `examples/custom_planner.rs`).

pub mod adaptive_prm;
mod basic_prm;
mod bridge_test;
mod est;
mod gauss_prm;
mod lazy_edges;
mod lazy_prm;
mod maprm;
mod obprm;
pub mod params;
pub mod phases;
mod roadmap;
mod rpp;
mod rrt_connect;
mod rrt_expand;
mod run_context;
mod stop_rules;
mod tree;
mod visibility_prm;
mod witness_queries;

pub use params::{ParamSpec, Params};
pub use phases::{check_phases, run_phases, PhasePlan};
pub use run_context::{Ctx, Phase};
pub use stop_rules::{
    check_time_limit, FirstSolution, RunConfig, ITERATIONS_PER_NODE, MAX_TIME_S, MIN_ITERATION_CAP,
};

use crate::error::{Error, Result};
use crate::record::Recorder;
use crate::Problem;
use planscope_schemas::{RunEnd, RunStart, StopReason};

/// What planscope knows of a planner before it runs: its name, meaning and parameters.
#[derive(Debug, Clone, Copy)]
pub struct PlannerInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One-line description.
    pub about: &'static str,
    /// Parameters.
    pub params: &'static [ParamSpec],
    /// Parameter holding the expansion step of tree planners (a fraction of the workspace
    /// diagonal), recorded in `/run/start` as `expansion_step`.
    pub step_param: Option<&'static str>,
    /// Needs the problem's goal.
    pub needs_goal: bool,
    /// Grows trees from the start (and needs one).
    pub grows_trees: bool,
    /// Plans on what the live analysis finds ([`Ctx::view`], [`Ctx::stage`]): `record` and sweeps
    /// then run it with the analysis live (without it, it never adapts), and the planner's
    /// thread takes the folds' snapshot of the bin before at each bin's end, so what it reads,
    /// and so the run, is the same in every rerun. A planner that reads the analysis without
    /// saying so here reads whatever the folds' thread has reached, which depends on the
    /// machine's load, and a view without visibility lists or coverage (the folds build those
    /// only for a planner that says so).
    pub uses_live: bool,
}

/// A sampling-based planner that records what it does through a [`Ctx`].
///
/// The contract with the analyzer is kept by [`Ctx`]: add nodes with [`Ctx::add_node`] or
/// [`Ctx::extend_to`], try motions with [`Ctx::try_edge`] / [`Ctx::try_motion`], check
/// configurations with [`Ctx::sample`], and stop when [`Ctx::should_stop`] says so.
pub trait Planner {
    /// Name, description and parameters.
    const INFO: PlannerInfo;

    /// The planner with `params` (resolved against [`PlannerInfo::params`]: every one is
    /// there, in range).
    fn from_params(params: &Params) -> Result<Self>
    where
        Self: Sized;

    /// Plans until a stop rule holds ([`Ctx::should_stop`]) and returns it.
    fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason;
}

/// Something to do with a planner chosen by name: [`dispatch`] calls it with the registered
/// planner's type (the trait has a generic method, so planners are not trait objects).
pub trait WithPlanner {
    /// What it gives.
    type Output;
    /// Does it with planner `P`.
    fn with<P: Planner>(self) -> Result<Self::Output>;
}

macro_rules! registry {
    ($($ty:ty),* $(,)?) => {
        /// Every planner, in the order `planscope planners` lists them.
        pub const PLANNERS: &[PlannerInfo] = &[$(<$ty as Planner>::INFO),*];

        /// Calls `w` with the registered planner named `name`.
        pub fn dispatch<W: WithPlanner>(name: &str, w: W) -> Result<W::Output> {
            $(if name == <$ty as Planner>::INFO.name {
                return w.with::<$ty>();
            })*
            Err(unknown(name))
        }
    };
}

registry!(
    basic_prm::BasicPrm,
    obprm::Obprm,
    gauss_prm::GaussPrm,
    bridge_test::BridgeTest,
    maprm::Maprm,
    visibility_prm::VisibilityPrm,
    rrt_expand::RrtExpand,
    rrt_connect::RrtConnect,
    est::Est,
    rpp::Rpp,
    adaptive_prm::AdaptivePrm,
    lazy_prm::LazyPrm,
);

fn unknown(name: &str) -> Error {
    Error::Planner(format!(
        "unknown planner '{name}' (planners: {})",
        PLANNERS
            .iter()
            .map(|p| p.name)
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// The planner named `name`, or an error listing the valid names.
pub fn planner(name: &str) -> Result<&'static PlannerInfo> {
    PLANNERS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| unknown(name))
}

/// Checks that `info` can run on `problem`.
pub fn check_applicable(info: &PlannerInfo, problem: &Problem) -> Result<()> {
    if info.needs_goal && problem.goal.is_none() {
        return Err(Error::Planner(format!(
            "{} needs a goal, and problem '{}' has none",
            info.name, problem.name
        )));
    }
    if info.grows_trees && problem.start.is_none() {
        return Err(Error::Planner(format!(
            "{} needs a start, and problem '{}' has none",
            info.name, problem.name
        )));
    }
    Ok(())
}

/// Runs `planner` on `problem` from the `/run/start` already made ([`crate::session::run_start`]),
/// recording into `rec`; the run's totals. `rec` sees [`Recorder::begin`] with `start` first and
/// [`Recorder::end`] last.
pub fn run_started<P: Planner, R: Recorder>(
    planner: &mut P,
    problem: &Problem,
    cfg: &RunConfig,
    start: &RunStart,
    mut rec: R,
) -> Result<RunEnd> {
    check_applicable(&P::INFO, problem)?;
    rec.begin(start);
    let mut ctx = Ctx::new(problem, cfg, rec);
    let reason = planner.plan(&mut ctx);
    Ok(ctx.finish(reason))
}
