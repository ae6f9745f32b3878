//! The four events that are nearly all of a log read back from the exact text
//! [`crate::json_out`] writes, without `serde_json`'s general machinery.
//!
//! `serde_json` matches every key against the field names, validates every string as UTF-8 and
//! visits every number through its deserializer; for these small flat messages that was a
//! sixth of an analysis. A message here is taken only when it is byte for byte in the writer's
//! layout (keys in order, no spaces, plain strings, numbers in JSON's grammar); anything else
//! (another writer's spacing or key order, fields of a newer minor version, escapes, numbers out
//! of range) returns `None` and goes to `serde_json`, so what is accepted, refused and decoded
//! is `serde_json`'s (tested on random messages and on random edits of them).

use crate::messages::{EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Sample};

/// A cursor over one message's bytes.
struct In<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> In<'a> {
    fn new(b: &'a [u8]) -> Self {
        In { b, i: 0 }
    }

    fn lit(&mut self, s: &[u8]) -> Option<()> {
        let end = self.i.checked_add(s.len())?;
        (self.b.get(self.i..end)? == s).then(|| self.i = end)
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    fn end(&self) -> Option<()> {
        (self.i == self.b.len()).then_some(())
    }

    fn digits(&mut self) -> usize {
        let start = self.i;
        while matches!(self.peek(), Some(b'0'..=b'9')) {
            self.i += 1;
        }
        self.i - start
    }

    /// A JSON integer without sign or leading zeros that fits a `u64`.
    fn u64(&mut self) -> Option<u64> {
        let start = self.i;
        let n = self.digits();
        if n == 0 || n > 20 || (n > 1 && self.b[start] == b'0') {
            return None;
        }
        let mut v: u64 = 0;
        for &d in &self.b[start..self.i] {
            v = v.checked_mul(10)?.checked_add(u64::from(d - b'0'))?;
        }
        Some(v)
    }

    fn opt_u64(&mut self) -> Option<Option<u64>> {
        if self.lit(b"null").is_some() {
            return Some(None);
        }
        self.u64().map(Some)
    }

    fn opt_u32(&mut self) -> Option<Option<u32>> {
        match self.opt_u64()? {
            Some(v) => u32::try_from(v).ok().map(Some),
            None => Some(None),
        }
    }

    fn bool(&mut self) -> Option<bool> {
        if self.lit(b"true").is_some() {
            Some(true)
        } else {
            self.lit(b"false").map(|()| false)
        }
    }

    /// A number in JSON's grammar with a fraction or an exponent (what the writer gives every
    /// finite float), finite and not flushed to zero; `str::parse` rounds correctly, as
    /// `serde_json` with `float_roundtrip` does, so the two give the same bits.
    fn f64(&mut self) -> Option<f64> {
        let start = self.i;
        self.lit(b"-");
        let int_start = self.i;
        let n = self.digits();
        if n == 0 || (n > 1 && self.b[int_start] == b'0') {
            return None;
        }
        let mut nonzero = self.b[int_start..self.i].iter().any(|&d| d != b'0');
        let mut float = false;
        if self.lit(b".").is_some() {
            let f = self.i;
            if self.digits() == 0 {
                return None;
            }
            nonzero |= self.b[f..self.i].iter().any(|&d| d != b'0');
            float = true;
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.i += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.i += 1;
            }
            if self.digits() == 0 {
                return None;
            }
            float = true;
        }
        if !float {
            return None;
        }
        let text = std::str::from_utf8(&self.b[start..self.i]).ok()?;
        let v: f64 = text.parse().ok()?;
        (v.is_finite() && (v != 0.0 || !nonzero)).then_some(v)
    }

    fn f64s(&mut self) -> Option<Vec<f64>> {
        self.lit(b"[")?;
        let mut v = Vec::with_capacity(8);
        if self.lit(b"]").is_some() {
            return Some(v);
        }
        loop {
            v.push(self.f64()?);
            if self.lit(b"]").is_some() {
                return Some(v);
            }
            self.lit(b",")?;
        }
    }

    fn opt_f64s(&mut self) -> Option<Option<Vec<f64>>> {
        if self.lit(b"null").is_some() {
            return Some(None);
        }
        self.f64s().map(Some)
    }

    /// A string of printable ASCII without escapes (planner-chosen purposes are plain words).
    fn str(&mut self) -> Option<&'a str> {
        self.lit(b"\"")?;
        let start = self.i;
        loop {
            match self.peek()? {
                b'"' => break,
                0x20..=0x7e if self.b[self.i] != b'\\' => self.i += 1,
                _ => return None,
            }
        }
        let s = std::str::from_utf8(&self.b[start..self.i]).ok()?;
        self.i += 1;
        Some(s)
    }
}

pub(crate) fn sample(data: &[u8]) -> Option<Sample> {
    let mut p = In::new(data);
    p.lit(b"{\"id\":")?;
    let id = p.u64()?;
    p.lit(b",\"iteration\":")?;
    let iteration = p.u64()?;
    p.lit(b",\"config\":")?;
    let config = p.f64s()?;
    p.lit(b",\"valid\":")?;
    let valid = p.bool()?;
    p.lit(b",\"purpose\":")?;
    let purpose = crate::messages::purpose(p.str()?);
    p.lit(b",\"checks\":")?;
    let checks = p.u64()?;
    p.lit(b"}")?;
    p.end()?;
    Some(Sample {
        id,
        iteration,
        config,
        valid,
        purpose,
        checks,
    })
}

pub(crate) fn node(data: &[u8]) -> Option<NodeAdded> {
    let mut p = In::new(data);
    p.lit(b"{\"node\":")?;
    let node = p.u64()?;
    p.lit(b",\"sample\":")?;
    let sample = p.opt_u64()?;
    p.lit(b",\"iteration\":")?;
    let iteration = p.u64()?;
    p.lit(b",\"config\":")?;
    let config = p.f64s()?;
    p.lit(b",\"tree\":")?;
    let tree = p.opt_u32()?;
    p.lit(b",\"parent\":")?;
    let parent = p.opt_u64()?;
    p.lit(b"}")?;
    p.end()?;
    Some(NodeAdded {
        node,
        sample,
        iteration,
        config,
        tree,
        parent,
    })
}

pub(crate) fn edge(data: &[u8]) -> Option<EdgeAttempt> {
    let mut p = In::new(data);
    p.lit(b"{\"from\":")?;
    let from = p.u64()?;
    p.lit(b",\"to\":")?;
    let to = p.opt_u64()?;
    p.lit(b",\"target\":")?;
    let target = p.opt_f64s()?;
    p.lit(b",\"success\":")?;
    let success = p.bool()?;
    p.lit(b",\"added\":")?;
    let added = p.bool()?;
    p.lit(b",\"checks\":")?;
    let checks = p.u64()?;
    p.lit(b",\"length\":")?;
    let length = p.f64()?;
    p.lit(b",\"iteration\":")?;
    let iteration = p.u64()?;
    p.lit(b",\"purpose\":")?;
    let purpose = crate::messages::purpose(p.str()?);
    let unchecked = p.lit(b",\"unchecked\":").is_some() && p.bool()?;
    p.lit(b"}")?;
    p.end()?;
    Some(EdgeAttempt {
        from,
        to,
        target,
        success,
        added,
        checks,
        length,
        iteration,
        purpose,
        unchecked,
    })
}

pub(crate) fn growth(data: &[u8]) -> Option<GrowthAttempt> {
    let mut p = In::new(data);
    p.lit(b"{\"site\":")?;
    let site = p.u64()?;
    p.lit(b",\"tree\":")?;
    let tree = p.opt_u32()?;
    p.lit(b",\"target\":")?;
    let target = p.f64s()?;
    p.lit(b",\"outcome\":\"")?;
    let outcome = if p.lit(b"reached\"").is_some() {
        GrowthOutcome::Reached
    } else if p.lit(b"advanced\"").is_some() {
        GrowthOutcome::Advanced
    } else {
        p.lit(b"trapped\"")?;
        GrowthOutcome::Trapped
    };
    p.lit(b",\"new_node\":")?;
    let new_node = p.opt_u64()?;
    p.lit(b",\"step\":")?;
    let step = p.f64()?;
    p.lit(b",\"iteration\":")?;
    let iteration = p.u64()?;
    p.lit(b"}")?;
    p.end()?;
    Some(GrowthAttempt {
        site,
        tree,
        target,
        outcome,
        new_node,
        step,
        iteration,
    })
}
