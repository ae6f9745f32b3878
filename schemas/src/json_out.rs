//! The four events that are nearly all of a log (samples, nodes, edge attempts, growth attempts)
//! written as JSON by hand, byte for byte what `serde_json` writes for them.
//!
//! `serde_json` escapes every key at run time and goes through its serializer's state machine
//! for every field; for these small flat messages that was half of the recorder's writer
//! thread. The keys here are constants, integers go through `itoa` and floats through `zmij`,
//! the formatter `serde_json` itself uses, so the text is the same (tested against
//! `serde_json` on random messages, non-finite floats and escaped strings included).

use crate::messages::{EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Sample};

/// Appends JSON text to a buffer.
struct Out<'a>(&'a mut Vec<u8>);

impl Out<'_> {
    fn raw(&mut self, s: &[u8]) -> &mut Self {
        self.0.extend_from_slice(s);
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.0
            .extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
        self
    }
    fn opt_u64(&mut self, v: Option<u64>) -> &mut Self {
        match v {
            Some(v) => self.u64(v),
            None => self.raw(b"null"),
        }
    }
    fn bool(&mut self, v: bool) -> &mut Self {
        self.raw(if v { b"true" } else { b"false" })
    }
    /// `serde_json` writes non-finite numbers as `null`.
    fn f64(&mut self, v: f64) -> &mut Self {
        if v.is_finite() {
            self.0
                .extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
            self
        } else {
            self.raw(b"null")
        }
    }
    fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.0.push(b'[');
        for (i, &x) in v.iter().enumerate() {
            if i > 0 {
                self.0.push(b',');
            }
            self.f64(x);
        }
        self.raw(b"]")
    }
    fn str(&mut self, s: &str) -> &mut Self {
        if s.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\') {
            self.0.push(b'"');
            self.0.extend_from_slice(s.as_bytes());
            self.0.push(b'"');
        } else {
            // Rare (planner-chosen purposes are plain words): serde_json's own escaping.
            serde_json::to_writer(&mut *self.0, s).expect("a string serialises");
        }
        self
    }
}

pub(crate) fn sample(m: &Sample, out: &mut Vec<u8>) {
    Out(out)
        .raw(b"{\"id\":")
        .u64(m.id)
        .raw(b",\"iteration\":")
        .u64(m.iteration)
        .raw(b",\"config\":")
        .f64s(&m.config)
        .raw(b",\"valid\":")
        .bool(m.valid)
        .raw(b",\"purpose\":")
        .str(&m.purpose)
        .raw(b",\"checks\":")
        .u64(m.checks)
        .raw(b"}");
}

pub(crate) fn node(m: &NodeAdded, out: &mut Vec<u8>) {
    let mut o = Out(out);
    o.raw(b"{\"node\":")
        .u64(m.node)
        .raw(b",\"sample\":")
        .opt_u64(m.sample)
        .raw(b",\"iteration\":")
        .u64(m.iteration)
        .raw(b",\"config\":")
        .f64s(&m.config)
        .raw(b",\"tree\":");
    o.opt_u64(m.tree.map(u64::from))
        .raw(b",\"parent\":")
        .opt_u64(m.parent)
        .raw(b"}");
}

pub(crate) fn edge(m: &EdgeAttempt, out: &mut Vec<u8>) {
    let mut o = Out(out);
    o.raw(b"{\"from\":")
        .u64(m.from)
        .raw(b",\"to\":")
        .opt_u64(m.to)
        .raw(b",\"target\":");
    match &m.target {
        Some(t) => o.f64s(t),
        None => o.raw(b"null"),
    };
    o.raw(b",\"success\":")
        .bool(m.success)
        .raw(b",\"added\":")
        .bool(m.added)
        .raw(b",\"checks\":")
        .u64(m.checks)
        .raw(b",\"length\":")
        .f64(m.length)
        .raw(b",\"iteration\":")
        .u64(m.iteration)
        .raw(b",\"purpose\":")
        .str(&m.purpose);
    if m.unchecked {
        o.raw(b",\"unchecked\":true");
    }
    o.raw(b"}");
}

pub(crate) fn growth(m: &GrowthAttempt, out: &mut Vec<u8>) {
    let mut o = Out(out);
    o.raw(b"{\"site\":")
        .u64(m.site)
        .raw(b",\"tree\":")
        .opt_u64(m.tree.map(u64::from))
        .raw(b",\"target\":")
        .f64s(&m.target)
        .raw(match m.outcome {
            GrowthOutcome::Reached => b",\"outcome\":\"reached\"",
            GrowthOutcome::Advanced => b",\"outcome\":\"advanced\"",
            GrowthOutcome::Trapped => b",\"outcome\":\"trapped\"",
        })
        .raw(b",\"new_node\":")
        .opt_u64(m.new_node)
        .raw(b",\"step\":")
        .f64(m.step)
        .raw(b",\"iteration\":")
        .u64(m.iteration)
        .raw(b"}");
}
