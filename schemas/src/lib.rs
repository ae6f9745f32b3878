//! The planscope log contract.
//!
//! Every message a planscope log carries is a serde type in this crate. The types are the one
//! source of truth: each has one JSON Schema file (draft 2020-12) under `schemas/schemas/`,
//! generated from the type by [`generate`] (schemars; doc comments become descriptions), checked
//! by a test to be exactly what the types generate, and embedded here with [`schema_for`]. The
//! recorder writes these types, the analyzer reads them; neither knows the other.
//!
//! # Versions
//! [`SCHEMA_VERSION`] is `MAJOR.MINOR.PATCH`:
//! - a **minor** version only adds optional fields or topics; readers ignore fields and topics
//!   they do not know, so a 2.0 reader reads a 2.1 log;
//! - a **major** version removes, renames or retypes a field, or changes what one means; readers
//!   refuse logs of a newer major and keep reading every older major they ever read;
//! - every version has logs and their expected analysis in `schemas/golden/<version>/`, read by
//!   the tests, so an old version stays readable.
//!
//! 2.0 (from 1.0): readers accept unknown fields; `Sample.node` (always null) and
//! `EdgeAttempt.weight` (always `length`) are gone; `RunStart.goal_region` is new.
//!
//! 2.1 (from 2.0): `RunEnd.stop_reason` gains `planner` (the planner's own stop rule). A minor
//! version may add values to `stop_reason`: readers from 2.1 on read one they do not know as
//! `other`; a 2.0 reader rejects only a log whose run ended for a new reason.
//!
//! 2.2 (from 2.1): `RunEnd.stop_reason` gains `stage` (`record --stop-at`).
//!
//! 2.3 (from 2.2): `RunStart.switch` and the `/run/phase` topic ([`PhaseStarted`]) for runs
//! that switch planners at a learning stage (`record --switch-at`).
//!
//! 2.4 (from 2.3): lazy planners. `EdgeAttempt.unchecked` (an edge placed without a motion
//! check), the `/edges/checked` topic ([`EdgeChecked`]: the later check of such an edge, which
//! takes it out of the graph when the motion is invalid) and the `/nodes/removed` topic
//! ([`NodeRemoved`]: a node taken out with its edges). Roadmaps may now lose edges and nodes;
//! a 2.3 reader ignores the new topics and reads the graph as if nothing were taken out.
//!
//! 3.0 (from 2.4): the recorder writes `/samples`, `/nodes`, `/edges` and `/growth` in
//! protobuf (`schemas/schemas/planscope.proto`; schema records hold its FileDescriptorSet,
//! [`PROTO_DESCRIPTOR`]) instead of JSON: no keys and no float formatting, so fewer bytes to
//! write, compress and read. The messages mean what they meant; a reader takes `json` or
//! `protobuf` on those four topics by the channel's message encoding ([`Encoding`]), so 2.x logs
//! and writers that keep JSON (the Python writer) still read. A 2.x reader refuses a 3.0 log by
//! its major version rather than misreading its binary messages. In protobuf, an absent
//! `EdgeAttempt.target` is the empty list, and non-finite floats keep their value (JSON writes
//! them as null).
//!
//! To regenerate the schema files after changing a type:
//! `PLANSCOPE_BLESS=1 cargo test -p planscope-schemas --test contract` (which also compiles
//! `planscope.proto` into `planscope.binpb`).

#![deny(missing_docs)]

mod json_in;
mod json_out;
#[cfg(test)]
mod json_tests;
mod messages;
mod node_class;
mod proto_in;
mod proto_out;
#[cfg(test)]
mod proto_tests;
pub mod sink;
mod stage;

pub use messages::*;
pub use node_class::{NodeClass, PerClass};
pub use stage::Stage;

/// Version of the log contract, `MAJOR.MINOR.PATCH`. Readers accept any log whose major version
/// is not newer than [`SCHEMA_MAJOR`]; minor versions only add optional fields.
pub const SCHEMA_VERSION: &str = "3.0.0";

/// Major part of [`SCHEMA_VERSION`].
pub const SCHEMA_MAJOR: u64 = 3;

/// `schemas/schemas/planscope.binpb`: the FileDescriptorSet of `planscope.proto`, the data of
/// the schema record of every protobuf channel (what Foxglove and protobuf's own readers decode
/// the messages by).
pub const PROTO_DESCRIPTOR: &[u8] = include_bytes!("../schemas/planscope.binpb");

/// How a channel's messages are encoded (its MCAP `message_encoding`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// `json`, described by the topic's JSON Schema (schema encoding `jsonschema`).
    Json,
    /// `protobuf`, described by [`PROTO_DESCRIPTOR`] (schema encoding `protobuf`); only on the
    /// four topics whose [`MessageSchema::encoding`] it is.
    Protobuf,
}

impl Encoding {
    /// The encoding named `s` in an MCAP channel record, if planscope reads it.
    pub fn parse(s: &str) -> Option<Encoding> {
        match s {
            "json" => Some(Encoding::Json),
            "protobuf" => Some(Encoding::Protobuf),
            _ => None,
        }
    }

    /// The MCAP message encoding name.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Encoding::Json => "json",
            Encoding::Protobuf => "protobuf",
        }
    }

    /// The MCAP schema encoding name that goes with it.
    pub fn schema_encoding(self) -> &'static str {
        match self {
            Encoding::Json => "jsonschema",
            Encoding::Protobuf => "protobuf",
        }
    }
}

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
    /// [`crate::PhaseStarted`]: a phase of a switching run began (since 2.3).
    pub const RUN_PHASE: &str = "/run/phase";
    /// [`crate::EdgeChecked`]: a lazy planner checked an edge it placed unchecked (since 2.4).
    pub const EDGES_CHECKED: &str = "/edges/checked";
    /// [`crate::NodeRemoved`]: a node left the graph with its edges (since 2.4).
    pub const NODES_REMOVED: &str = "/nodes/removed";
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
    /// How the recorder writes the topic; a reader also takes JSON where this is protobuf.
    pub encoding: Encoding,
}

impl MessageSchema {
    /// The schema record's data for [`MessageSchema::encoding`]: the JSON Schema text, or the
    /// FileDescriptorSet that defines the message named [`MessageSchema::name`].
    pub fn schema_data(&self) -> &'static [u8] {
        match self.encoding {
            Encoding::Json => self.text.as_bytes(),
            Encoding::Protobuf => PROTO_DESCRIPTOR,
        }
    }
}

macro_rules! schema {
    ($topic:expr, $ty:literal) => {
        schema!($topic, $ty, Json)
    };
    ($topic:expr, $ty:literal, $enc:ident) => {
        MessageSchema {
            topic: $topic,
            name: concat!("planscope.", $ty),
            file: concat!($ty, ".json"),
            text: include_str!(concat!("../schemas/", $ty, ".json")),
            encoding: Encoding::$enc,
        }
    };
}

/// Every message type of the contract, in the order channels are created.
pub const MESSAGE_SCHEMAS: [MessageSchema; 10] = [
    schema!(topics::RUN_START, "RunStart"),
    schema!(topics::SAMPLES, "Sample", Protobuf),
    schema!(topics::NODES, "NodeAdded", Protobuf),
    schema!(topics::EDGES, "EdgeAttempt", Protobuf),
    schema!(topics::GROWTH, "GrowthAttempt", Protobuf),
    schema!(topics::QUERIES, "Query"),
    schema!(topics::RUN_PHASE, "PhaseStarted"),
    schema!(topics::EDGES_CHECKED, "EdgeChecked"),
    schema!(topics::NODES_REMOVED, "NodeRemoved"),
    schema!(topics::RUN_END, "RunEnd"),
];

/// `schemas/contract.json`: what a writer in another language needs beside the message
/// schemas (version, MCAP profile, metadata and attachment names, topic -> schema file), so
/// it reads them from here rather than copying them by hand.
pub fn contract_json() -> serde_json::Value {
    serde_json::json!({
        "schema_version": SCHEMA_VERSION,
        "profile": PROFILE,
        "metadata_name": METADATA_NAME,
        "problem_attachment_prefix": PROBLEM_ATTACHMENT_PREFIX,
        "message_encoding": "json",
        "schema_encoding": "jsonschema",
        "protobuf_descriptor": "planscope.binpb",
        "topics": MESSAGE_SCHEMAS
            .iter()
            .map(|s| {
                let mut t = serde_json::json!({"topic": s.topic, "schema": s.name, "file": s.file});
                if s.encoding == Encoding::Protobuf {
                    // The recorder's encoding for the topic; `json` is read on it too.
                    t["recorder_encoding"] = "protobuf".into();
                }
                t
            })
            .collect::<Vec<_>>(),
    })
}

/// The schema of the messages on `topic`, if it is a planscope topic.
pub fn schema_for(topic: &str) -> Option<&'static MessageSchema> {
    MESSAGE_SCHEMAS.iter().find(|s| s.topic == topic)
}

/// The JSON Schema (draft 2020-12) that the type of message `name` (`RunStart`, `Sample`, ...)
/// generates, nested types inlined and titled `planscope.<name>`, as written to
/// `schemas/schemas/<name>.json`; `None` for a name that is not a message type.
pub fn generate(name: &str) -> Option<serde_json::Value> {
    fn of<T: schemars::JsonSchema>() -> serde_json::Value {
        let mut settings = schemars::generate::SchemaSettings::draft2020_12();
        // One self-contained object per message, as Python's and Foxglove's readers expect.
        settings.inline_subschemas = true;
        let mut v = settings
            .into_generator()
            .into_root_schema_for::<T>()
            .to_value();
        if let Some(title) = v.get_mut("title") {
            *title = format!("planscope.{}", T::schema_name()).into();
        }
        v
    }
    Some(match name {
        "RunStart" => of::<RunStart>(),
        "Sample" => of::<Sample>(),
        "NodeAdded" => of::<NodeAdded>(),
        "EdgeAttempt" => of::<EdgeAttempt>(),
        "GrowthAttempt" => of::<GrowthAttempt>(),
        "Query" => of::<Query>(),
        "PhaseStarted" => of::<PhaseStarted>(),
        "EdgeChecked" => of::<EdgeChecked>(),
        "NodeRemoved" => of::<NodeRemoved>(),
        "RunEnd" => of::<RunEnd>(),
        _ => return None,
    })
}

/// Parses the major part of a `MAJOR.MINOR.PATCH` version string.
pub fn major_version(version: &str) -> Option<u64> {
    version.split('.').next()?.parse().ok()
}
