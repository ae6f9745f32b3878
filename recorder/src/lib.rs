//! planscope's recording side: the [`record::Recorder`] hook and its sinks (null, memory, MCAP),
//! the [`planners::Planner`] trait with its registry and the eleven instrumented planners, and the
//! run [`session`] that writes one log.
//!
//! Problems, C-spaces, collision and the local planner live in [`planscope_problems`], which the
//! analyzer shares; this crate does not depend on the analyzer.
//!
//! # Your own planner
//!
//! A planner outside this crate implements [`planners::Planner`] and does everything through
//! [`planners::Ctx`]: `sample` checks and records a configuration, `add_node` and `try_edge`
//! change the roadmap and record it (failed attempts included), `should_stop` applies the stop
//! rules and runs the witness queries. [`session::record_planner`] then writes a log that
//! `planscope analyze` and `compare` read like any bundled planner's
//! (`examples/custom_planner.rs` records, analyzes and compares one):
//!
//! ```
//! use planscope_recorder::planners::{Ctx, Params, Planner, PlannerInfo, RunConfig};
//! use planscope_recorder::record::Recorder;
//! use planscope_recorder::{session, Problem};
//! use planscope_schemas::{Clock, StopReason};
//!
//! /// Connects every free sample to the nearest node.
//! struct Nearest1;
//!
//! impl Planner for Nearest1 {
//!     const INFO: PlannerInfo = PlannerInfo {
//!         name: "nearest-1",
//!         about: "PRM with one neighbour",
//!         params: &[],
//!         step_param: None,
//!         needs_goal: false,
//!         grows_trees: false,
//!         uses_live: false,
//!     };
//!     fn from_params(_: &Params) -> planscope_recorder::Result<Self> {
//!         Ok(Nearest1)
//!     }
//!     fn plan<R: Recorder>(&mut self, ctx: &mut Ctx<'_, R>) -> StopReason {
//!         loop {
//!             if let Some(reason) = ctx.should_stop() {
//!                 return reason;
//!             }
//!             ctx.iteration += 1;
//!             let q = ctx.problem.sample(&mut ctx.rng);
//!             let (sample, valid) = ctx.sample(&q, "node");
//!             if valid {
//!                 let near = ctx.k_nearest(&q, 1, |_| false);
//!                 let v = ctx.add_node(q, Some(sample), None, None);
//!                 for (u, _) in near {
//!                     ctx.try_edge(v, u, "connect", true);
//!                 }
//!             }
//!         }
//!     }
//! }
//!
//! let problem = Problem::open("planar-point").unwrap();
//! let params = Params::resolve("nearest-1", &[], &problem, &[]).unwrap();
//! let cfg = RunConfig { max_nodes: Some(30), ..RunConfig::default() };
//! let dir = tempfile::tempdir().unwrap();
//! let log = dir.path().join("n1.mcap");
//! let (end, _) =
//!     session::record_planner(&problem, &mut Nearest1, &params, &cfg, Clock::Logical, Some(&log))
//!         .unwrap();
//! assert_eq!(end.counts.nodes, 30);
//! assert!(std::fs::metadata(&log).unwrap().len() > 0);
//! ```

#![deny(missing_docs)]

pub mod error;
pub mod planners;
pub mod record;
pub mod session;

pub use error::{Error, Result};
pub use planscope_problems as problems;
pub use planscope_problems::Problem;
