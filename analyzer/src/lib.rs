//! planscope's analysis side: a streaming reader of planscope MCAP logs and the metrics computed
//! from them after the fact.
//!
//! [`reader`] streams a log; [`replay`] folds it through the node-level ([`metrics::node_class`],
//! [`metrics::visibility`]) and global-level ([`metrics::diameters`], [`metrics::rate_of_change`])
//! metrics and the region-level ones ([`regions`]) configured by [`config`], into a [`report`].

#![deny(missing_docs)]

pub mod columns;
pub mod config;
pub mod diameter_search;
pub mod error;
pub mod fold;
pub mod metrics;
pub mod reader;
pub mod regions;
pub mod replay;
pub mod report;
pub mod roadmap;
pub mod stream;

pub use error::{Error, Result};
