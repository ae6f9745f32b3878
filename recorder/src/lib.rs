//! planscope's recording side: problems and their C-spaces, collision checking with
//! parry3d-f64, the straight-line local planner, the instrumented planners, and the
//! [`record::Recorder`] hook with its MCAP sink.

#![deny(missing_docs)]

pub mod collada;
pub mod collision;
pub mod cspace;
pub mod error;
pub mod local;
pub mod mesh;
pub mod problem;
pub mod record;

pub use error::{Error, Result};
pub use problem::Problem;
pub mod nn;
pub mod planners;
pub mod session;
pub mod steps;
pub mod sweep;
mod trig;
