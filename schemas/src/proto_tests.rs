//! The hand-written protobuf of the four hot events against an independent implementation,
//! `prost-reflect` reading `planscope.binpb`: our bytes are its canonical encoding of the same
//! values, and our reader decodes whatever it decodes (reordered, unpacked, repeated and
//! unknown fields) to the same values, and refuses, never panics on, what it cannot read.

use crate::json_tests::Gen;
use crate::messages::{EdgeAttempt, GrowthAttempt, GrowthOutcome, NodeAdded, Sample};
use crate::{proto_in, proto_out, PROTO_DESCRIPTOR};
use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor, ReflectMessage, Value};

fn descriptor(name: &str) -> MessageDescriptor {
    static POOL: std::sync::OnceLock<DescriptorPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| DescriptorPool::decode(PROTO_DESCRIPTOR).unwrap())
        .get_message_by_name(name)
        .unwrap()
}

/// A message built field by field through `prost-reflect`, fields at their default left unset
/// as protobuf's encoders leave them.
struct Dyn(DynamicMessage);

impl Dyn {
    fn new(name: &str) -> Dyn {
        Dyn(DynamicMessage::new(descriptor(&format!(
            "planscope.{name}"
        ))))
    }
    fn set(&mut self, name: &str, v: Value) -> &mut Self {
        let unset = match &v {
            Value::U64(0) | Value::U32(0) | Value::Bool(false) | Value::EnumNumber(0) => true,
            Value::F64(x) => x.to_bits() == 0,
            Value::String(s) => s.is_empty(),
            Value::List(l) => l.is_empty(),
            _ => false,
        };
        if !unset {
            self.0.set_field_by_name(name, v);
        }
        self
    }
    fn opt(&mut self, name: &str, v: Option<Value>) -> &mut Self {
        if let Some(v) = v {
            self.0.set_field_by_name(name, v);
        }
        self
    }
    fn bytes(&self) -> Vec<u8> {
        self.0.encode_to_vec()
    }
}

fn list(v: &[f64]) -> Value {
    Value::List(v.iter().map(|&x| Value::F64(x)).collect())
}

fn theirs_sample(m: &Sample) -> Vec<u8> {
    Dyn::new("Sample")
        .set("id", Value::U64(m.id))
        .set("iteration", Value::U64(m.iteration))
        .set("config", list(&m.config))
        .set("valid", Value::Bool(m.valid))
        .set("purpose", Value::String(m.purpose.to_string()))
        .set("checks", Value::U64(m.checks))
        .bytes()
}

fn theirs_node(m: &NodeAdded) -> Vec<u8> {
    Dyn::new("NodeAdded")
        .set("node", Value::U64(m.node))
        .opt("sample", m.sample.map(Value::U64))
        .set("iteration", Value::U64(m.iteration))
        .set("config", list(&m.config))
        .opt("tree", m.tree.map(Value::U32))
        .opt("parent", m.parent.map(Value::U64))
        .bytes()
}

fn theirs_edge(m: &EdgeAttempt) -> Vec<u8> {
    Dyn::new("EdgeAttempt")
        .set("from", Value::U64(m.from))
        .opt("to", m.to.map(Value::U64))
        .set("target", list(m.target.as_deref().unwrap_or(&[])))
        .set("success", Value::Bool(m.success))
        .set("added", Value::Bool(m.added))
        .set("checks", Value::U64(m.checks))
        .set("length", Value::F64(m.length))
        .set("iteration", Value::U64(m.iteration))
        .set("purpose", Value::String(m.purpose.to_string()))
        .set("unchecked", Value::Bool(m.unchecked))
        .bytes()
}

fn theirs_growth(m: &GrowthAttempt) -> Vec<u8> {
    let outcome = match m.outcome {
        GrowthOutcome::Reached => 0,
        GrowthOutcome::Advanced => 1,
        GrowthOutcome::Trapped => 2,
    };
    Dyn::new("GrowthAttempt")
        .set("site", Value::U64(m.site))
        .opt("tree", m.tree.map(Value::U32))
        .set("target", list(&m.target))
        .set("outcome", Value::EnumNumber(outcome))
        .opt("new_node", m.new_node.map(Value::U64))
        .set("step", Value::F64(m.step))
        .set("iteration", Value::U64(m.iteration))
        .bytes()
}

fn ours<T>(m: &T, write: fn(&T, &mut Vec<u8>)) -> Vec<u8> {
    let mut out = Vec::new();
    write(m, &mut out);
    out
}

/// The four kinds, each as (message name, our writer of a decoded value, our reader).
type Kind = (
    &'static str,
    fn(&[u8]) -> Option<Vec<u8>>,
    fn(&[u8]) -> proto_in::Result<()>,
);

fn kinds() -> [Kind; 4] {
    fn re<T>(r: proto_in::Result<T>, w: fn(&T, &mut Vec<u8>)) -> Option<Vec<u8>> {
        r.ok().map(|m| ours(&m, w))
    }
    [
        (
            "Sample",
            |b| re(proto_in::sample(b), proto_out::sample),
            |b| proto_in::sample(b).map(drop),
        ),
        (
            "NodeAdded",
            |b| re(proto_in::node(b), proto_out::node),
            |b| proto_in::node(b).map(drop),
        ),
        (
            "EdgeAttempt",
            |b| re(proto_in::edge(b), proto_out::edge),
            |b| proto_in::edge(b).map(drop),
        ),
        (
            "GrowthAttempt",
            |b| re(proto_in::growth(b), proto_out::growth),
            |b| proto_in::growth(b).map(drop),
        ),
    ]
}

fn messages(g: &mut Gen) -> [Vec<u8>; 4] {
    [
        ours(&g.sample(), proto_out::sample),
        ours(&g.node(), proto_out::node),
        ours(&g.edge(), proto_out::edge),
        ours(&g.growth(), proto_out::growth),
    ]
}

#[test]
fn the_hand_written_protobuf_is_prosts() {
    let mut g = Gen(0x2545_F491_4F6C_DD1D);
    let neg_zero = |x: f64| x.to_bits() == (-0.0f64).to_bits();
    for _ in 0..20_000 {
        let (s, n, e, gr) = (g.sample(), g.node(), g.edge(), g.growth());
        assert_eq!(ours(&s, proto_out::sample), theirs_sample(&s), "{s:?}");
        assert_eq!(ours(&n, proto_out::node), theirs_node(&n), "{n:?}");
        // prost-reflect leaves out a scalar -0.0; we keep its sign, as C++ protobuf does.
        if !neg_zero(e.length) {
            assert_eq!(ours(&e, proto_out::edge), theirs_edge(&e), "{e:?}");
        }
        if !neg_zero(gr.step) {
            assert_eq!(ours(&gr, proto_out::growth), theirs_growth(&gr), "{gr:?}");
        }
        for ((name, rewrite, _), bytes) in kinds().iter().zip(messages(&mut g)) {
            // Read back to the bit, by us and by prost-reflect.
            assert_eq!(rewrite(&bytes).as_deref(), Some(bytes.as_slice()));
            let theirs =
                DynamicMessage::decode(descriptor(&format!("planscope.{name}")), bytes.as_slice())
                    .unwrap();
            assert_eq!(known(&theirs), bytes, "{name}");
        }
    }
}

#[test]
fn values_survive_exactly() {
    let n = NodeAdded {
        node: 0,
        sample: Some(0),
        iteration: u64::MAX,
        config: vec![-0.0, f64::NAN, f64::INFINITY, 5e-324],
        tree: Some(u32::MAX),
        parent: None,
    };
    let back = proto_in::node(&ours(&n, proto_out::node)).unwrap();
    assert_eq!(back.sample, Some(0), "a present zero stays present");
    assert_eq!(back.tree, Some(u32::MAX));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back.config), bits(&n.config));
    let e = EdgeAttempt {
        from: 1,
        to: Some(2),
        target: None,
        success: true,
        added: true,
        checks: 3,
        length: -0.0,
        iteration: 4,
        purpose: "connect".into(),
        unchecked: false,
    };
    let back = proto_in::edge(&ours(&e, proto_out::edge)).unwrap();
    assert_eq!(back.length.to_bits(), (-0.0f64).to_bits());
    assert_eq!(back, e);
}

/// Splits a message into its fields' bytes (key included).
fn split(data: &[u8]) -> Vec<(u64, Vec<u8>)> {
    let mut out = Vec::new();
    let mut at = 0;
    let varint = |at: &mut usize| {
        let mut v = 0u64;
        let mut shift = 0;
        loop {
            let b = data[*at];
            *at += 1;
            v |= u64::from(b & 0x7f) << shift;
            shift += 7;
            if b < 0x80 {
                return v;
            }
        }
    };
    while at < data.len() {
        let start = at;
        let key = varint(&mut at);
        match key & 7 {
            0 => {
                varint(&mut at);
            }
            1 => at += 8,
            2 => {
                let n = varint(&mut at) as usize;
                at += n;
            }
            _ => unreachable!("our writer uses three wire types"),
        }
        out.push((key >> 3, data[start..at].to_vec()));
    }
    out
}

#[test]
fn the_reader_takes_what_protobuf_parsers_take() {
    let mut g = Gen(0x1234_5678_9ABC_DEF1);
    for round in 0..5_000u64 {
        for ((name, rewrite, _), bytes) in kinds().iter().zip(messages(&mut g)) {
            // Fields reversed, doubles unpacked, scalars given twice, unknown fields added.
            let mut fields = split(&bytes);
            if g.next().is_multiple_of(2) {
                fields.reverse();
            }
            let doubles = |n: u64| if *name == "NodeAdded" { n == 4 } else { n == 3 };
            let mut edited: Vec<u8> = Vec::new();
            for (n, f) in fields {
                if doubles(n) && g.next().is_multiple_of(2) {
                    let body = split_len(&f);
                    for c in f[f.len() - body..].chunks_exact(8) {
                        edited.push((n << 3 | 1) as u8);
                        edited.extend_from_slice(c);
                    }
                    continue;
                }
                if f[0] & 7 == 0 && g.next().is_multiple_of(5) {
                    // An earlier value of the same field, which the later one overrides.
                    edited.extend_from_slice(&[f[0], 1]);
                }
                edited.extend_from_slice(&f);
            }
            if round % 3 == 0 {
                // Fields 99 (varint), 100 (fixed32) and 101 (length-delimited).
                edited.extend_from_slice(&[0x98, 6, 5, 0xa5, 6, 1, 2, 3, 4, 0xaa, 6, 2, 7, 7]);
            }
            let theirs =
                DynamicMessage::decode(descriptor(&format!("planscope.{name}")), edited.as_slice())
                    .unwrap_or_else(|e| panic!("{name}: prost-reflect refuses {edited:?}: {e}"));
            assert_eq!(rewrite(&edited), Some(known(&theirs)), "{name} {edited:?}");
        }
    }
}

/// What `prost-reflect` decoded, as our type, written by our writer: equal bytes are equal
/// values to the bit (`prost-reflect` writes back unknown fields and drops a -0.0, so its own
/// re-encoding is not the yardstick).
fn known(m: &DynamicMessage) -> Vec<u8> {
    let u64_of = |n: &str| m.get_field_by_name(n).unwrap().as_u64().unwrap();
    let opt = |n: &str| m.has_field_by_name(n).then(|| u64_of(n));
    let opt32 = |n: &str| {
        m.has_field_by_name(n)
            .then(|| m.get_field_by_name(n).unwrap().as_u32().unwrap())
    };
    let f64_of = |n: &str| m.get_field_by_name(n).unwrap().as_f64().unwrap();
    let bool_of = |n: &str| m.get_field_by_name(n).unwrap().as_bool().unwrap();
    let str_of = |n: &str| {
        m.get_field_by_name(n)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    };
    let list = |n: &str| -> Vec<f64> {
        let v = m.get_field_by_name(n).unwrap();
        v.as_list()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    match m.descriptor().name() {
        "Sample" => ours(
            &Sample {
                id: u64_of("id"),
                iteration: u64_of("iteration"),
                config: list("config"),
                valid: bool_of("valid"),
                purpose: str_of("purpose").into(),
                checks: u64_of("checks"),
            },
            proto_out::sample,
        ),
        "NodeAdded" => ours(
            &NodeAdded {
                node: u64_of("node"),
                sample: opt("sample"),
                iteration: u64_of("iteration"),
                config: list("config"),
                tree: opt32("tree"),
                parent: opt("parent"),
            },
            proto_out::node,
        ),
        "EdgeAttempt" => {
            let target = list("target");
            ours(
                &EdgeAttempt {
                    from: u64_of("from"),
                    to: opt("to"),
                    target: (!target.is_empty()).then_some(target),
                    success: bool_of("success"),
                    added: bool_of("added"),
                    checks: u64_of("checks"),
                    length: f64_of("length"),
                    iteration: u64_of("iteration"),
                    purpose: str_of("purpose").into(),
                    unchecked: bool_of("unchecked"),
                },
                proto_out::edge,
            )
        }
        _ => {
            let outcome = m
                .get_field_by_name("outcome")
                .unwrap()
                .as_enum_number()
                .unwrap();
            ours(
                &GrowthAttempt {
                    site: u64_of("site"),
                    tree: opt32("tree"),
                    target: list("target"),
                    outcome: [
                        GrowthOutcome::Reached,
                        GrowthOutcome::Advanced,
                        GrowthOutcome::Trapped,
                    ][usize::try_from(outcome).expect("a known outcome")],
                    new_node: opt("new_node"),
                    step: f64_of("step"),
                    iteration: u64_of("iteration"),
                },
                proto_out::growth,
            )
        }
    }
}

/// Length of a length-delimited field's body, from its key and length prefix.
fn split_len(f: &[u8]) -> usize {
    let mut at = 1;
    while f[at - 1] >= 0x80 {
        at += 1;
    }
    let mut n = 0usize;
    let mut shift = 0;
    loop {
        let b = f[at];
        at += 1;
        n |= usize::from(b & 0x7f) << shift;
        shift += 7;
        if b < 0x80 {
            break;
        }
    }
    assert_eq!(at + n, f.len());
    n
}

#[test]
fn damaged_messages_are_refused_or_read_as_prost_reads_them() {
    let mut g = Gen(0x0DDB_A11C_AFE0_F00D);
    let (mut refused, mut read) = (0, 0);
    for _ in 0..20_000 {
        for ((name, rewrite, parse), bytes) in kinds().iter().zip(messages(&mut g)) {
            let mut t = bytes.clone();
            for _ in 0..1 + g.next() % 3 {
                let at = (g.next() % (t.len() as u64 + 1)) as usize;
                let b = g.next() as u8;
                match g.next() % 3 {
                    0 if at < t.len() => t[at] = b,
                    1 if at < t.len() => {
                        t.remove(at);
                    }
                    _ => t.insert(at, b),
                }
            }
            match parse(&t) {
                Err(_) => refused += 1,
                Ok(()) => {
                    read += 1;
                    let theirs = DynamicMessage::decode(
                        descriptor(&format!("planscope.{name}")),
                        t.as_slice(),
                    )
                    .unwrap_or_else(|e| {
                        panic!("{name}: we read what prost-reflect refuses ({e}): {t:?}")
                    });
                    assert_eq!(rewrite(&t), Some(known(&theirs)), "{name} {t:?}");
                }
            }
        }
    }
    assert!(
        refused > 1_000 && read > 1_000,
        "{refused} refused, {read} read"
    );
}

#[test]
fn refusals_name_the_field() {
    // `tree` (field 5 of NodeAdded) as a double; an outcome past the known three; cut short.
    let mut m = vec![5 << 3 | 1];
    m.extend_from_slice(&1.0f64.to_le_bytes());
    assert_eq!(
        proto_in::node(&m).unwrap_err(),
        "field `tree` has the wrong wire type"
    );
    assert!(proto_in::growth(&[4 << 3, 3])
        .unwrap_err()
        .contains("`outcome` is 3"));
    assert!(proto_in::sample(&[3 << 3 | 2, 9, 0, 0]).is_err());
    assert!(proto_in::node(&[5 << 3, 0x80, 0x80, 0x80, 0x80, 0x10])
        .unwrap_err()
        .contains("over a uint32"));
    assert!(proto_in::sample(&[5 << 3 | 2, 1, 0xff])
        .unwrap_err()
        .contains("UTF-8"));
    assert!(proto_in::sample(&[3 << 3 | 2, 3, 0, 0, 0])
        .unwrap_err()
        .contains("whole doubles"));
}
