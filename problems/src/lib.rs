//! What both sides of planscope share.
//!
//! Always built: configuration spaces and their metric ([`cspace`]), exact nearest neighbours in
//! that metric ([`nn`]), union-find over node ids ([`union_find`]) and shortest paths kept as
//! a graph grows ([`growing_paths`]): the analyzer's region metrics need the first two, both
//! sides count components with the third, and witness queries and certified diameters keep
//! their distances with the last.
//!
//! With the default `geometry` feature: problem files (TOML and OMPL.app `.cfg`, [`problem`]),
//! meshes ([`mesh`], [`collada`]), collision checking with parry3d-f64 ([`collision`]), rigid
//! motions ([`rigid_motion`]) and the straight-line local planner ([`local_planner`]). The
//! analyzer turns it on only for offline tests (its `offline` feature), so an analyzer built
//! without them compiles no geometry at all.

#![deny(missing_docs)]

pub mod cspace;
pub mod error;
pub mod files;
pub mod growing_paths;
pub mod nn;
pub mod union_find;

#[cfg(feature = "geometry")]
pub mod collision;
#[cfg(feature = "geometry")]
pub mod local_planner;
#[cfg(feature = "geometry")]
pub mod mesh;
#[cfg(feature = "geometry")]
pub mod problem;
#[cfg(feature = "geometry")]
pub mod rigid_motion;
#[cfg(feature = "geometry")]
mod trig;
#[cfg(feature = "geometry")]
pub mod validity;
#[cfg(feature = "geometry")]
pub mod wavefront;

pub use error::{Error, Result};
#[cfg(feature = "geometry")]
pub use problem::Problem;
