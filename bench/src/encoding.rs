//! What a binary message encoding would save: every event of a log encoded as the contract's
//! JSON, as CBOR and as MessagePack (both self-describing, serde's names kept, MCAP's
//! registered `cbor` and `msgpack` encodings), then decoded back, and compressed in chunks of
//! 4096 messages with zstd level 1. A measurement for the contract decision; since contract 3.0
//! planscope writes the four hot topics in protobuf (`protobuf` here: the contract's mix,
//! protobuf where the recorder writes it and JSON elsewhere).

use planscope_analyzer::reader::{Item, LogReader};
use planscope_schemas::Event;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The log whose events are encoded (e.g. `planscope record --problem rigid-maze --planner
    /// basic-prm --nodes 3000 --clock logical -o m3k.mcap`).
    log: PathBuf,
    /// Rounds; the fastest is reported.
    #[arg(long, default_value_t = 5)]
    rounds: usize,
}

/// Encodes `e` with a serde format `f` applied to the message type inside the event.
macro_rules! each {
    ($e:expr, $m:ident => $body:expr) => {
        match $e {
            Event::Sample($m) => $body,
            Event::Node($m) => $body,
            Event::Edge($m) => $body,
            Event::Growth($m) => $body,
            Event::Query($m) => $body,
            Event::Phase($m) => $body,
            Event::EdgeChecked($m) => $body,
            Event::NodeRemoved($m) => $body,
        }
    };
}

fn encode(format: &str, e: &Event, out: &mut Vec<u8>) -> anyhow::Result<()> {
    match format {
        "json" => e.write_json(out)?,
        "protobuf" => e.write(out)?,
        "cbor" => each!(e, m => ciborium::into_writer(m, &mut *out)?),
        _ => each!(e, m => rmp_serde::encode::write_named(out, m)?),
    }
    Ok(())
}

fn decode(format: &str, like: &Event, data: &[u8]) -> anyhow::Result<Event> {
    fn de<T: serde::de::DeserializeOwned>(format: &str, data: &[u8]) -> anyhow::Result<T> {
        Ok(match format {
            "cbor" => ciborium::from_reader(data)?,
            _ => rmp_serde::from_slice(data)?,
        })
    }
    Ok(match (format, like) {
        ("json", e) => {
            Event::from_json(e.topic(), data).ok_or_else(|| anyhow::anyhow!("no event topic"))??
        }
        ("protobuf", e) => Event::decode(e.topic(), e.encoding(), data)
            .ok_or_else(|| anyhow::anyhow!("no event topic"))?
            .map_err(anyhow::Error::msg)?,
        (f, Event::Sample(_)) => Event::Sample(de(f, data)?),
        (f, Event::Node(_)) => Event::Node(de(f, data)?),
        (f, Event::Edge(_)) => Event::Edge(de(f, data)?),
        (f, Event::Growth(_)) => Event::Growth(de(f, data)?),
        (f, Event::Query(_)) => Event::Query(de(f, data)?),
        (f, Event::Phase(_)) => Event::Phase(de(f, data)?),
        (f, Event::EdgeChecked(_)) => Event::EdgeChecked(de(f, data)?),
        (f, Event::NodeRemoved(_)) => Event::NodeRemoved(de(f, data)?),
    })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut r = LogReader::open(&a.log)?;
    let mut events = Vec::new();
    while let Some(item) = r.next_item()? {
        if let Item::Event { event, .. } = item {
            events.push(event);
        }
    }
    println!(
        "## Message encodings, {} events of {} (fastest of {} rounds)\n",
        events.len(),
        a.log.display(),
        a.rounds
    );
    println!("| encoding | encode ms | decode ms | bytes | zstd 1 bytes | zstd 1 ms |");
    println!("|---|---|---|---|---|---|");
    for format in ["json", "protobuf", "cbor", "msgpack"] {
        let (mut enc, mut dec, mut zs) = (f64::MAX, f64::MAX, f64::MAX);
        let (mut bytes, mut packed) = (0, 0);
        for _ in 0..a.rounds.max(1) {
            let t = Instant::now();
            let mut msgs = Vec::with_capacity(events.len());
            for e in &events {
                let mut v = Vec::new();
                encode(format, e, &mut v)?;
                msgs.push(v);
            }
            enc = enc.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            for (m, e) in msgs.iter().zip(&events) {
                let back = decode(format, e, m)?;
                anyhow::ensure!(&back == e, "{format} does not read back what it wrote");
            }
            dec = dec.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            bytes = msgs.iter().map(Vec::len).sum();
            packed = 0;
            for chunk in msgs.chunks(4096) {
                let raw: Vec<u8> = chunk.concat();
                packed += zstd::bulk::compress(&raw, 1)?.len();
            }
            zs = zs.min(t.elapsed().as_secs_f64());
        }
        println!(
            "| {format} | {:.1} | {:.1} | {bytes} | {packed} | {:.1} |",
            enc * 1e3,
            dec * 1e3,
            zs * 1e3
        );
    }
    Ok(())
}
