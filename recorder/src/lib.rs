//! planscope's recording side: the [`record::Recorder`] hook and its sinks (null, memory, MCAP),
//! the [`planners::Planner`] trait with its registry and the ten instrumented planners, and the
//! run [`session`] that writes one log.
//!
//! Problems, C-spaces, collision and the local planner live in [`planscope_problems`], which the
//! analyzer shares; this crate does not depend on the analyzer.

#![deny(missing_docs)]

pub mod error;
pub mod planners;
pub mod record;
pub mod session;

pub use error::{Error, Result};
pub use planscope_problems as problems;
pub use planscope_problems::Problem;
