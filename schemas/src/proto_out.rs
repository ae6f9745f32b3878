//! The four events that are nearly all of a log, written in protobuf's wire format
//! (`schemas/schemas/planscope.proto`) by hand.
//!
//! Fields go out in field-number order and a field holding its default (0, false, an empty
//! string or list, an absent `optional`) is left out, which is what protobuf's own encoders
//! write, so the bytes are theirs (tested against `prost-reflect` on random messages). Doubles
//! are their eight little-endian bytes: nothing to format, and NaN and the infinities travel
//! as they are, where JSON had to write them as null.

use crate::messages::{EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Sample};

const VARINT: u32 = 0;
const FIXED64: u32 = 1;
const LEN: u32 = 2;

/// Appends protobuf fields to a buffer.
struct Out<'a>(&'a mut Vec<u8>);

impl Out<'_> {
    fn varint(&mut self, mut v: u64) -> &mut Self {
        while v >= 0x80 {
            self.0.push(v as u8 | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
        self
    }
    fn key(&mut self, field: u32, wire: u32) -> &mut Self {
        self.varint(u64::from(field << 3 | wire))
    }
    fn u64(&mut self, field: u32, v: u64) -> &mut Self {
        if v != 0 {
            self.key(field, VARINT).varint(v);
        }
        self
    }
    /// An `optional` field: written whenever present, zero included.
    fn opt_u64(&mut self, field: u32, v: Option<u64>) -> &mut Self {
        if let Some(v) = v {
            self.key(field, VARINT).varint(v);
        }
        self
    }
    fn bool(&mut self, field: u32, v: bool) -> &mut Self {
        self.u64(field, u64::from(v))
    }
    /// Protobuf's default for a double is +0.0; -0.0 is written, so it reads back as -0.0.
    fn f64(&mut self, field: u32, v: f64) -> &mut Self {
        if v.to_bits() != 0 {
            self.key(field, FIXED64);
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        self
    }
    /// A packed `repeated double`.
    fn f64s(&mut self, field: u32, v: &[f64]) -> &mut Self {
        if !v.is_empty() {
            self.key(field, LEN).varint(8 * v.len() as u64);
            self.0.reserve(8 * v.len());
            for x in v {
                self.0.extend_from_slice(&x.to_le_bytes());
            }
        }
        self
    }
    fn str(&mut self, field: u32, s: &str) -> &mut Self {
        if !s.is_empty() {
            self.key(field, LEN).varint(s.len() as u64);
            self.0.extend_from_slice(s.as_bytes());
        }
        self
    }
}

pub(crate) fn sample(m: &Sample, out: &mut Vec<u8>) {
    Out(out)
        .u64(1, m.id)
        .u64(2, m.iteration)
        .f64s(3, &m.config)
        .bool(4, m.valid)
        .str(5, &m.purpose)
        .u64(6, m.checks);
}

pub(crate) fn node(m: &NodeAdded, out: &mut Vec<u8>) {
    Out(out)
        .u64(1, m.node)
        .opt_u64(2, m.sample)
        .u64(3, m.iteration)
        .f64s(4, &m.config)
        .opt_u64(5, m.tree.map(u64::from))
        .opt_u64(6, m.parent);
}

pub(crate) fn edge(m: &EdgeAttempt, out: &mut Vec<u8>) {
    Out(out)
        .u64(1, m.from)
        .opt_u64(2, m.to)
        .f64s(3, m.target.as_deref().unwrap_or(&[]))
        .bool(4, m.success)
        .bool(5, m.added)
        .u64(6, m.checks)
        .f64(7, m.length)
        .u64(8, m.iteration)
        .str(9, &m.purpose)
        .bool(10, m.unchecked);
}

/// `GrowthAttempt.outcome`'s enum values, by number (`planscope.proto`).
pub(crate) const OUTCOMES: [GrowthOutcome; 3] = [
    GrowthOutcome::Reached,
    GrowthOutcome::Advanced,
    GrowthOutcome::Trapped,
];

pub(crate) fn growth(m: &GrowthAttempt, out: &mut Vec<u8>) {
    let outcome = OUTCOMES
        .iter()
        .position(|&o| o == m.outcome)
        .expect("every outcome has a number") as u64;
    Out(out)
        .u64(1, m.site)
        .opt_u64(2, m.tree.map(u64::from))
        .f64s(3, &m.target)
        .u64(4, outcome)
        .opt_u64(5, m.new_node)
        .f64(6, m.step)
        .u64(7, m.iteration);
}
