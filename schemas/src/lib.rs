//! The planscope log contract.
//!
//! Every message a planscope log carries is a serde type in this crate, and every type has one
//! JSON Schema file (draft 2020-12) under `schemas/schemas/`, embedded here with
//! [`schema_for`]. The recorder writes these types, the analyzer reads them; neither knows the
//! other. A change to a message is a change to its type, its schema, [`SCHEMA_VERSION`] and the
//! tests, together.

#![deny(missing_docs)]

mod messages;

pub use messages::*;

/// Version of the log contract, `MAJOR.MINOR.PATCH`. Readers accept any log whose major version
/// is not newer than [`SCHEMA_MAJOR`]; minor versions only add optional fields.
pub const SCHEMA_VERSION: &str = "1.0.0";

/// Major part of [`SCHEMA_VERSION`].
pub const SCHEMA_MAJOR: u64 = 1;

/// MCAP profile name written in the file header.
pub const PROFILE: &str = "planscope";

/// Name of the MCAP metadata record that holds run information.
pub const METADATA_NAME: &str = "planscope";

/// Prefix of the names of attachments that hold the problem definition (problem file, meshes).
pub const PROBLEM_ATTACHMENT_PREFIX: &str = "problem/";

/// Topic names, one per message type.
pub mod topics {
    /// [`crate::RunStart`], the first message of every log.
    pub const RUN_START: &str = "/run/start";
    /// [`crate::Sample`]: every configuration the planner drew or derived and checked.
    pub const SAMPLES: &str = "/samples";
    /// [`crate::NodeAdded`]: every roadmap or tree node.
    pub const NODES: &str = "/nodes";
    /// [`crate::EdgeAttempt`]: every local-planner call.
    pub const EDGES: &str = "/edges";
    /// [`crate::GrowthAttempt`]: every tree growth attempt.
    pub const GROWTH: &str = "/growth";
    /// [`crate::Query`]: every witness-query attempt.
    pub const QUERIES: &str = "/queries";
    /// [`crate::RunEnd`], the last message of every complete log.
    pub const RUN_END: &str = "/run/end";
}

/// One message type of the contract: its topic, its schema name and its JSON Schema text.
#[derive(Debug, Clone, Copy)]
pub struct MessageSchema {
    /// MCAP topic the message is written on.
    pub topic: &'static str,
    /// Schema name in the MCAP schema record, `planscope.<Type>`.
    pub name: &'static str,
    /// File name under `schemas/schemas/`.
    pub file: &'static str,
    /// The JSON Schema (draft 2020-12) text.
    pub text: &'static str,
}

macro_rules! schema {
    ($topic:expr, $ty:literal) => {
        MessageSchema {
            topic: $topic,
            name: concat!("planscope.", $ty),
            file: concat!($ty, ".json"),
            text: include_str!(concat!("../schemas/", $ty, ".json")),
        }
    };
}

/// Every message type of the contract, in the order channels are created.
pub const MESSAGE_SCHEMAS: [MessageSchema; 7] = [
    schema!(topics::RUN_START, "RunStart"),
    schema!(topics::SAMPLES, "Sample"),
    schema!(topics::NODES, "NodeAdded"),
    schema!(topics::EDGES, "EdgeAttempt"),
    schema!(topics::GROWTH, "GrowthAttempt"),
    schema!(topics::QUERIES, "Query"),
    schema!(topics::RUN_END, "RunEnd"),
];

/// The schema of the messages on `topic`, if it is a planscope topic.
pub fn schema_for(topic: &str) -> Option<&'static MessageSchema> {
    MESSAGE_SCHEMAS.iter().find(|s| s.topic == topic)
}

/// Parses the major part of a `MAJOR.MINOR.PATCH` version string.
pub fn major_version(version: &str) -> Option<u64> {
    version.split('.').next()?.parse().ok()
}
