//! The hand-written JSON of the four hot events against `serde_json`: the writer's text must be
//! `serde_json`'s byte for byte, and the reader must decode what `serde_json` decodes, to the
//! bit, and leave everything else to it.

use crate::json_in;
use crate::json_out::{edge, growth, node, sample};
use crate::messages::{EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Sample};
use serde::{de::DeserializeOwned, Serialize};

/// A small deterministic generator, so the tests need no RNG crate.
pub(crate) struct Gen(pub(crate) u64);

impl Gen {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub(crate) fn f64(&mut self) -> f64 {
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
    pub(crate) fn config(&mut self) -> Vec<f64> {
        (0..self.next() % 8).map(|_| self.f64()).collect()
    }
    pub(crate) fn opt(&mut self) -> Option<u64> {
        (!self.next().is_multiple_of(3)).then(|| self.next() >> (self.next() % 64))
    }
    pub(crate) fn text(&mut self) -> String {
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

    pub(crate) fn sample(&mut self) -> Sample {
        Sample {
            id: self.next(),
            iteration: self.next() % 100_000,
            config: self.config(),
            valid: self.next().is_multiple_of(2),
            purpose: self.text().into(),
            checks: self.next() % 50,
        }
    }
    pub(crate) fn node(&mut self) -> NodeAdded {
        NodeAdded {
            node: self.next() % 1_000_000,
            sample: self.opt(),
            iteration: self.next(),
            config: self.config(),
            tree: self.opt().map(|t| t as u32),
            parent: self.opt(),
        }
    }
    pub(crate) fn edge(&mut self) -> EdgeAttempt {
        EdgeAttempt {
            from: self.next(),
            to: self.opt(),
            target: (self.next().is_multiple_of(2)).then(|| self.config()),
            success: self.next().is_multiple_of(2),
            added: self.next().is_multiple_of(2),
            checks: self.next() % 100,
            length: self.f64(),
            iteration: self.next(),
            purpose: self.text().into(),
            unchecked: self.next().is_multiple_of(4),
        }
    }
    pub(crate) fn growth(&mut self) -> GrowthAttempt {
        let outcomes = [
            GrowthOutcome::Reached,
            GrowthOutcome::Advanced,
            GrowthOutcome::Trapped,
        ];
        GrowthAttempt {
            site: self.next(),
            tree: self.opt().map(|t| t as u32),
            target: self.config(),
            outcome: outcomes[(self.next() % 3) as usize],
            new_node: self.opt(),
            step: self.f64(),
            iteration: self.next(),
        }
    }

    /// `text` with one to three random edits drawn from JSON's own characters, so that most
    /// edits stay near-valid JSON: spaces, reordered digits, other keys, escapes.
    pub(crate) fn edit(&mut self, text: &[u8]) -> Vec<u8> {
        const BYTES: &[u8] = b" 0123456789-+.eE,:[]{}\"\\nulltruefalse\x01\xc3\xa9x";
        let mut t = text.to_vec();
        for _ in 0..1 + self.next() % 3 {
            let at = (self.next() % (t.len() as u64 + 1)) as usize;
            let b = BYTES[(self.next() % BYTES.len() as u64) as usize];
            match self.next() % 3 {
                0 if at < t.len() => t[at] = b,
                1 if at < t.len() => {
                    t.remove(at);
                }
                _ => t.insert(at, b),
            }
        }
        t
    }
}

#[test]
fn the_hand_written_json_is_serde_jsons() {
    let mut g = Gen(0x9E37_79B9_7F4A_7C15);
    let mut ours = Vec::new();
    for _ in 0..20_000 {
        let (s, n, e, gr) = (g.sample(), g.node(), g.edge(), g.growth());
        ours.clear();
        sample(&s, &mut ours);
        assert_eq!(ours, serde_json::to_vec(&s).unwrap(), "{s:?}");
        ours.clear();
        node(&n, &mut ours);
        assert_eq!(ours, serde_json::to_vec(&n).unwrap(), "{n:?}");
        ours.clear();
        edge(&e, &mut ours);
        assert_eq!(ours, serde_json::to_vec(&e).unwrap(), "{e:?}");
        ours.clear();
        growth(&gr, &mut ours);
        assert_eq!(ours, serde_json::to_vec(&gr).unwrap(), "{gr:?}");
    }
}

/// What `fast` gives for `text` is what `serde_json` gives (compared as re-serialised text, so
/// -0.0 and 0.0 differ); returns whether the fast path took it.
fn agrees<T: Serialize + DeserializeOwned + std::fmt::Debug>(
    text: &[u8],
    fast: fn(&[u8]) -> Option<T>,
) -> bool {
    let Some(ours) = fast(text) else {
        return false;
    };
    let theirs: T = serde_json::from_slice(text).unwrap_or_else(|e| {
        panic!(
            "the fast path took {:?}, which serde_json refuses: {e}",
            String::from_utf8_lossy(text)
        )
    });
    assert_eq!(
        serde_json::to_vec(&ours).unwrap(),
        serde_json::to_vec(&theirs).unwrap(),
        "{:?}",
        String::from_utf8_lossy(text)
    );
    true
}

#[test]
fn the_hand_written_reader_decodes_what_serde_json_decodes() {
    let mut g = Gen(0x2545_F491_4F6C_DD1D);
    let mut text = Vec::new();
    let (mut plain, mut taken) = (0, 0);
    for _ in 0..20_000 {
        let (s, n, e, gr) = (g.sample(), g.node(), g.edge(), g.growth());
        let mut check = |took: bool| {
            plain += 1;
            taken += usize::from(took);
        };
        text.clear();
        sample(&s, &mut text);
        check(agrees(&text, json_in::sample));
        text.clear();
        node(&n, &mut text);
        check(agrees(&text, json_in::node));
        text.clear();
        edge(&e, &mut text);
        check(agrees(&text, json_in::edge));
        text.clear();
        growth(&gr, &mut text);
        check(agrees(&text, json_in::growth));
    }
    // Messages with only finite floats and plain purposes (most of the generator's) must take
    // the fast path, or it would be no faster.
    assert!(taken * 4 > plain, "{taken} of {plain} took the fast path");
}

#[test]
fn the_hand_written_reader_decodes_the_usual_messages_itself() {
    let s = Sample {
        id: 7,
        iteration: 3,
        config: vec![1.5, -0.25, 1e-7, 0.0, -0.0, 12.0],
        valid: true,
        purpose: "uniform".into(),
        checks: 1,
    };
    let text = serde_json::to_vec(&s).unwrap();
    assert_eq!(json_in::sample(&text), Some(s));
    let e = EdgeAttempt {
        from: 1,
        to: Some(2),
        target: None,
        success: true,
        added: true,
        checks: 9,
        length: 0.5,
        iteration: 4,
        purpose: "connect".into(),
        unchecked: true,
    };
    let text = serde_json::to_vec(&e).unwrap();
    assert_eq!(json_in::edge(&text), Some(e));
    // Another writer's spacing, a newer minor version's field: serde_json's to read.
    assert_eq!(
        json_in::sample(
            br#"{"id": 7,"iteration":3,"config":[],"valid":true,"purpose":"u","checks":1}"#
        ),
        None
    );
    assert_eq!(
        json_in::sample(
            br#"{"id":7,"iteration":3,"config":[],"valid":true,"purpose":"u","checks":1,"new":0}"#
        ),
        None
    );
    // A tree id over u32 and an integer written for a float are not the fast path's either.
    assert_eq!(json_in::node(br#"{"node":1,"sample":null,"iteration":0,"config":[],"tree":4294967296,"parent":null}"#), None);
    assert_eq!(
        json_in::sample(
            br#"{"id":7,"iteration":3,"config":[1],"valid":true,"purpose":"u","checks":1}"#
        ),
        None
    );
}

#[test]
fn edited_messages_are_decoded_as_serde_json_decodes_them() {
    let mut g = Gen(0xD1B5_4A32_D192_ED03);
    let mut text = Vec::new();
    let mut taken = 0;
    for _ in 0..50_000 {
        text.clear();
        match g.next() % 4 {
            0 => sample(&g.sample(), &mut text),
            1 => node(&g.node(), &mut text),
            2 => edge(&g.edge(), &mut text),
            _ => growth(&g.growth(), &mut text),
        }
        let edited = g.edit(&text);
        taken += usize::from(
            agrees(&edited, json_in::sample)
                | agrees(&edited, json_in::node)
                | agrees(&edited, json_in::edge)
                | agrees(&edited, json_in::growth),
        );
    }
    // Some edits keep the message valid (a digit changed, a number's sign): those are the fast
    // path's, and `agrees` checked them.
    assert!(
        taken > 1000,
        "only {taken} edited messages took the fast path"
    );
}
