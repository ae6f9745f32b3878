//! Reads the four hot events from protobuf's wire format (`schemas/schemas/planscope.proto`).
//!
//! What protobuf's own parsers accept is accepted: fields in any order, a repeated field's
//! values packed or one by one, a scalar given twice (the last wins), fields this version does
//! not know skipped (a newer minor version's). What is refused, with the field named: a field
//! of the wrong wire type, a message cut short, text that is not UTF-8, an outcome this
//! version does not know, a tree id over `u32`, and groups (never in proto3). Every loop
//! steps forward through the message, whose length the caller has capped.

use crate::messages::{
    purpose, EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Purpose, Sample,
};
use crate::proto_out::OUTCOMES;

/// A decoding failure, said as the field and what is wrong with it.
pub(crate) type Result<T> = std::result::Result<T, String>;

/// One field's value as the wire gives it.
enum Value<'a> {
    Varint(u64),
    Fixed64([u8; 8]),
    Len(&'a [u8]),
    Fixed32,
}

/// The fields of one message, in wire order.
struct Fields<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Fields<'a> {
    #[inline]
    fn varint(&mut self) -> Result<u64> {
        // Field keys, flags and small counts are one byte: the common case, answered first.
        match self.data.get(self.at) {
            Some(&b) if b < 0x80 => {
                self.at += 1;
                Ok(u64::from(b))
            }
            _ => self.long_varint(),
        }
    }

    fn long_varint(&mut self) -> Result<u64> {
        let rest = &self.data[self.at..];
        let mut v = 0u64;
        for (i, &b) in rest.iter().take(10).enumerate() {
            let shift = 7 * i;
            if shift == 63 && b > 1 {
                return Err("a number over 64 bits".into());
            }
            v |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                self.at += i + 1;
                return Ok(v);
            }
        }
        // Ten bytes with the continuation bit set end at the check above.
        Err("the message ends inside a number".into())
    }

    #[inline]
    fn take(&mut self, n: u64) -> Result<&'a [u8]> {
        let rest = self.data.len() - self.at;
        if n > rest as u64 {
            return Err(format!("a field of {n} bytes where {rest} are left"));
        }
        let s = &self.data[self.at..self.at + n as usize];
        self.at += n as usize;
        Ok(s)
    }

    /// The next field's number and value; `None` at the end of the message. Inlined into each
    /// message's loop, where its result need not go through memory.
    #[inline(always)]
    fn next(&mut self) -> Result<Option<(u64, Value<'a>)>> {
        if self.at == self.data.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let (field, wire) = (key >> 3, key & 7);
        if field == 0 || field >= 1 << 29 {
            return Err(format!(
                "field number {field}, outside protobuf's 1 to 2^29 - 1"
            ));
        }
        let value = match wire {
            0 => Value::Varint(self.varint()?),
            1 => Value::Fixed64(self.take(8)?.try_into().expect("eight bytes")),
            2 => {
                let n = self.varint()?;
                Value::Len(self.take(n)?)
            }
            5 => {
                self.take(4)?;
                Value::Fixed32
            }
            _ => {
                return Err(format!(
                    "field {field} has wire type {wire}, which proto3 never uses"
                ))
            }
        };
        Ok(Some((field, value)))
    }
}

fn fields(data: &[u8]) -> Fields<'_> {
    Fields { data, at: 0 }
}

fn wrong(name: &str) -> String {
    format!("field `{name}` has the wrong wire type")
}

fn u64_of(v: &Value, name: &str) -> Result<u64> {
    match v {
        Value::Varint(x) => Ok(*x),
        _ => Err(wrong(name)),
    }
}

fn u32_of(v: &Value, name: &str) -> Result<u32> {
    let x = u64_of(v, name)?;
    u32::try_from(x).map_err(|_| format!("field `{name}` is {x}, over a uint32"))
}

fn bool_of(v: &Value, name: &str) -> Result<bool> {
    u64_of(v, name).map(|x| x != 0)
}

fn f64_of(v: &Value, name: &str) -> Result<f64> {
    match v {
        Value::Fixed64(b) => Ok(f64::from_le_bytes(*b)),
        _ => Err(wrong(name)),
    }
}

/// The `purpose` field, borrowed from the known purposes where it is one.
fn purpose_of(v: &Value) -> Result<Purpose> {
    match v {
        Value::Len(b) => std::str::from_utf8(b)
            .map(purpose)
            .map_err(|_| "field `purpose` is not UTF-8".to_string()),
        _ => Err(wrong("purpose")),
    }
}

/// A `repeated double`: packed (one length-delimited run) or one value a field.
fn push_f64s(out: &mut Vec<f64>, v: &Value, name: &str) -> Result<()> {
    match v {
        Value::Len(b) => {
            if b.len() % 8 != 0 {
                return Err(format!(
                    "field `{name}` holds {} bytes, not whole doubles",
                    b.len()
                ));
            }
            out.extend(
                b.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("eight bytes"))),
            );
            Ok(())
        }
        Value::Fixed64(b) => {
            out.push(f64::from_le_bytes(*b));
            Ok(())
        }
        _ => Err(wrong(name)),
    }
}

pub(crate) fn sample(data: &[u8]) -> Result<Sample> {
    let mut m = Sample {
        id: 0,
        iteration: 0,
        config: Vec::new(),
        valid: false,
        purpose: Purpose::Borrowed(""),
        checks: 0,
    };
    let mut f = fields(data);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => m.id = u64_of(&v, "id")?,
            2 => m.iteration = u64_of(&v, "iteration")?,
            3 => push_f64s(&mut m.config, &v, "config")?,
            4 => m.valid = bool_of(&v, "valid")?,
            5 => m.purpose = purpose_of(&v)?,
            6 => m.checks = u64_of(&v, "checks")?,
            _ => {}
        }
    }
    Ok(m)
}

pub(crate) fn node(data: &[u8]) -> Result<NodeAdded> {
    let mut m = NodeAdded {
        node: 0,
        sample: None,
        iteration: 0,
        config: Vec::new(),
        tree: None,
        parent: None,
    };
    let mut f = fields(data);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => m.node = u64_of(&v, "node")?,
            2 => m.sample = Some(u64_of(&v, "sample")?),
            3 => m.iteration = u64_of(&v, "iteration")?,
            4 => push_f64s(&mut m.config, &v, "config")?,
            5 => m.tree = Some(u32_of(&v, "tree")?),
            6 => m.parent = Some(u64_of(&v, "parent")?),
            _ => {}
        }
    }
    Ok(m)
}

pub(crate) fn edge(data: &[u8]) -> Result<EdgeAttempt> {
    let mut m = EdgeAttempt {
        from: 0,
        to: None,
        target: None,
        success: false,
        added: false,
        checks: 0,
        length: 0.0,
        iteration: 0,
        purpose: Purpose::Borrowed(""),
        unchecked: false,
    };
    let mut target = Vec::new();
    let mut f = fields(data);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => m.from = u64_of(&v, "from")?,
            2 => m.to = Some(u64_of(&v, "to")?),
            3 => push_f64s(&mut target, &v, "target")?,
            4 => m.success = bool_of(&v, "success")?,
            5 => m.added = bool_of(&v, "added")?,
            6 => m.checks = u64_of(&v, "checks")?,
            7 => m.length = f64_of(&v, "length")?,
            8 => m.iteration = u64_of(&v, "iteration")?,
            9 => m.purpose = purpose_of(&v)?,
            10 => m.unchecked = bool_of(&v, "unchecked")?,
            _ => {}
        }
    }
    // A configuration has at least one coordinate: no target is the empty list.
    m.target = (!target.is_empty()).then_some(target);
    Ok(m)
}

pub(crate) fn growth(data: &[u8]) -> Result<GrowthAttempt> {
    let mut m = GrowthAttempt {
        site: 0,
        tree: None,
        target: Vec::new(),
        outcome: GrowthOutcome::Reached,
        new_node: None,
        step: 0.0,
        iteration: 0,
    };
    let mut f = fields(data);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => m.site = u64_of(&v, "site")?,
            2 => m.tree = Some(u32_of(&v, "tree")?),
            3 => push_f64s(&mut m.target, &v, "target")?,
            4 => {
                let x = u64_of(&v, "outcome")?;
                m.outcome = *usize::try_from(x)
                    .ok()
                    .and_then(|i| OUTCOMES.get(i))
                    .ok_or_else(|| {
                        format!("field `outcome` is {x}, not an outcome this version knows")
                    })?;
            }
            5 => m.new_node = Some(u64_of(&v, "new_node")?),
            6 => m.step = f64_of(&v, "step")?,
            7 => m.iteration = u64_of(&v, "iteration")?,
            _ => {}
        }
    }
    Ok(m)
}
