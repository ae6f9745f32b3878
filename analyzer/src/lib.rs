//! planscope's analysis side: a streaming reader of planscope MCAP logs and the metrics computed
//! from them after the fact.
//!
//! [`reader`] streams a log; [`replay`] reads it into a [`stream::Replay`], which checks each
//! event and feeds it to one [`fold::Fold`] per metric family: node-level
//! ([`metrics::node_class`], [`metrics::visibility`]), global-level ([`metrics::diameters`],
//! [`metrics::rate_of_change`], [`metrics::solutions`]) and region-level ([`regions`]), as
//! configured by [`config`]; their findings make a [`report`], whose columns are declared once
//! in [`columns`]. A `Replay` fed by a recorder computes the same metrics while a planner runs.

#![deny(missing_docs)]

pub mod artefacts;
pub mod columns;
pub mod config;
pub mod diameter_certified;
pub mod diameter_search;
pub mod error;
mod fixed;
pub mod fold;
pub mod growth;
pub mod live;
pub mod metrics;
pub mod reader;
pub mod regions;
pub mod replay;
pub mod report;
mod report_text;
pub mod roadmap;
pub mod rows;
pub mod stream;
pub mod trace;

pub use error::{Error, Result};

/// A hash map keyed by small integers or cells: foldhash's fixed-seed hasher, a few
/// instructions a key where the standard SipHash is tens (the coverage grid looks up 27 cells
/// a query), and the same on every run.
pub(crate) type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;
