//! The recording hook planners call ([`Recorder`], from the contract crate) and this crate's
//! sinks: the MCAP writer and the checking in-memory recorder.
//!
//! Recording errors never reach the planner loop: sinks keep the first error and report it from
//! their `finish`.
//!
//! # Invariants
//! What the analyzer relies on, kept by the planners' [`crate::planners::Ctx`] and checked by
//! [`MemoryRecorder`] (every planner is run through it in the tests):
//! - [`Recorder::begin`] comes first and [`Recorder::end`] last, once each;
//! - sample ids and node ids are dense from 0, in the order recorded;
//! - a node's `sample` is an earlier, valid sample; its `parent` an earlier node of the same
//!   tree, and only tree nodes have one;
//! - an edge attempt's `from` (and `to`, when set) are earlier nodes; an edge is `added` only if
//!   the motion was a `success`; a motion to a non-node names its `target` instead of `to`;
//! - a growth attempt's `site` and `new_node` are nodes of the attempt's `tree`.

mod mcap_file;
mod mcap_sink;
mod memory;

pub use mcap_file::Compression;
pub use mcap_sink::{Attachment, McapOptions, McapRecorder, RecordSummary};
pub use memory::MemoryRecorder;

/// The hook itself lives beside the events in the contract crate, so the analyzer's live
/// analysis implements it without knowing this crate; it is re-exported here, where planners
/// and sinks meet it.
pub use planscope_schemas::sink::{EventKind, Feedback, LiveView, NullRecorder, Recorder, Tee};
