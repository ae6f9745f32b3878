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

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator, so the test needs no RNG crate.
    struct Gen(u64);
    impl Gen {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn f64(&mut self) -> f64 {
            match self.next() % 8 {
                0 => f64::from_bits(self.next()),
                1 => [
                    f64::NAN,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    -0.0,
                    0.0,
                    1.0,
                    1e300,
                    5e-324,
                ][(self.next() % 8) as usize],
                2 => (self.next() % 1000) as f64,
                _ => (self.next() as f64 / u64::MAX as f64 - 0.5) * 40.0,
            }
        }
        fn config(&mut self) -> Vec<f64> {
            (0..self.next() % 8).map(|_| self.f64()).collect()
        }
        fn opt(&mut self) -> Option<u64> {
            (!self.next().is_multiple_of(3)).then(|| self.next() >> (self.next() % 64))
        }
        fn text(&mut self) -> String {
            [
                "node",
                "connect",
                "",
                "a\"b",
                "back\\slash",
                "tab\there",
                "\u{1}x",
                "é",
            ][(self.next() % 8) as usize]
                .to_string()
        }
    }

    #[test]
    fn the_hand_written_json_is_serde_jsons() {
        let mut g = Gen(0x9E37_79B9_7F4A_7C15);
        let mut ours = Vec::new();
        for _ in 0..20_000 {
            let s = Sample {
                id: g.next(),
                iteration: g.next() % 100_000,
                config: g.config(),
                valid: g.next().is_multiple_of(2),
                purpose: g.text(),
                checks: g.next() % 50,
            };
            let n = NodeAdded {
                node: g.next() % 1_000_000,
                sample: g.opt(),
                iteration: g.next(),
                config: g.config(),
                tree: g.opt().map(|t| t as u32),
                parent: g.opt(),
            };
            let e = EdgeAttempt {
                from: g.next(),
                to: g.opt(),
                target: (g.next().is_multiple_of(2)).then(|| g.config()),
                success: g.next().is_multiple_of(2),
                added: g.next().is_multiple_of(2),
                checks: g.next() % 100,
                length: g.f64(),
                iteration: g.next(),
                purpose: g.text(),
                unchecked: g.next().is_multiple_of(4),
            };
            ours.clear();
            sample(&s, &mut ours);
            assert_eq!(ours, serde_json::to_vec(&s).unwrap(), "{s:?}");
            ours.clear();
            node(&n, &mut ours);
            assert_eq!(ours, serde_json::to_vec(&n).unwrap(), "{n:?}");
            ours.clear();
            edge(&e, &mut ours);
            assert_eq!(ours, serde_json::to_vec(&e).unwrap(), "{e:?}");
            let outcomes = [
                GrowthOutcome::Reached,
                GrowthOutcome::Advanced,
                GrowthOutcome::Trapped,
            ];
            let gr = GrowthAttempt {
                site: g.next(),
                tree: g.opt().map(|t| t as u32),
                target: g.config(),
                outcome: outcomes[(g.next() % 3) as usize],
                new_node: g.opt(),
                step: g.f64(),
                iteration: g.next(),
            };
            ours.clear();
            growth(&gr, &mut ours);
            assert_eq!(ours, serde_json::to_vec(&gr).unwrap(), "{gr:?}");
        }
    }
}
