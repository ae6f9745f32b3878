//! planscope's analysis side: a streaming reader of planscope MCAP logs and the metrics computed
//! from them after the fact.
//!
//! Implemented so far: the reader ([`reader`]) and the roadmap replay with per-bin traditional
//! metrics and component counts ([`replay`]). The node-, global- and region-level metrics of the
//! seed (node classes, visibility, diameters, learning stages, regions) are not yet implemented.

#![deny(missing_docs)]

pub mod error;
pub mod reader;
pub mod replay;

pub use error::{Error, Result};
