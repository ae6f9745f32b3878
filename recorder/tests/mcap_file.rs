//! The recorder's own MCAP writer (`record/mcap_file.rs`) read back by the mcap crate, for every
//! compression: the same messages in order, a summary whose statistics, chunk indexes, message
//! indexes, attachment and metadata indexes point at what they name, and CRCs that check.

use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::record::{Compression, McapOptions};
use planscope_recorder::{session, Problem};
use planscope_schemas::{topics, Clock, RunEnd};
use std::collections::BTreeMap;

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// A short Basic-PRM run recorded with `compression`; the log's bytes and the events' JSON.
fn record(compression: Compression, dir: &std::path::Path) -> (Vec<u8>, Vec<(String, Vec<u8>)>) {
    let problem = Problem::open("planar-box").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let cfg = RunConfig {
        max_nodes: Some(300),
        // No wall times in /run/end: the same run gives the same messages.
        timing: false,
        ..RunConfig::default()
    };
    let path = dir.join(format!("{compression:?}.mcap"));
    let options = McapOptions::new()
        .clock(Clock::Logical)
        .compression(compression)
        // Small chunks, so the log has many.
        .chunk_messages(500);
    session::record_with(&problem, info, &params, &cfg, options, Some(&path)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let messages = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.data.into_owned())
        })
        .collect();
    (bytes, messages)
}

#[test]
fn every_compression_writes_the_same_messages_and_a_summary_that_points_at_them() {
    let dir = tempfile::tempdir().unwrap();
    let (_, reference) = record(Compression::None, dir.path());
    assert!(reference.len() > 2_000, "{} messages", reference.len());
    assert_eq!(reference[0].0, topics::RUN_START);
    assert_eq!(reference.last().unwrap().0, topics::RUN_END);
    let end: RunEnd = serde_json::from_slice(&reference.last().unwrap().1).unwrap();
    assert_eq!(end.counts.nodes, 300);
    for compression in [Compression::None, Compression::Lz4, Compression::Zstd(1)] {
        let (bytes, messages) = record(compression, dir.path());
        assert!(messages == reference, "{compression:?}: other messages");

        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        let stats = summary.stats.as_ref().unwrap();
        assert_eq!(stats.message_count, reference.len() as u64);
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 4, "{compression:?}");
        assert_eq!(stats.attachment_count, 1);
        assert_eq!(summary.attachment_indexes.len(), 1);
        let mut per_topic: BTreeMap<&str, u64> = BTreeMap::new();
        for (t, _) in &reference {
            *per_topic.entry(t).or_default() += 1;
        }
        for (id, n) in &stats.channel_message_counts {
            assert_eq!(per_topic[summary.channels[id].topic.as_str()], *n);
        }
        assert_eq!(
            stats.channel_message_counts.values().sum::<u64>(),
            reference.len() as u64
        );

        // Every message index entry seeks to a message of its channel, at its time, in the
        // order the log holds them.
        let mut seen = 0;
        for chunk in &summary.chunk_indexes {
            let expect = match compression {
                Compression::None => "",
                Compression::Lz4 => "lz4",
                Compression::Zstd(_) => "zstd",
            };
            assert_eq!(chunk.compression, expect);
            let indexes = summary.read_message_indexes(&bytes, chunk).unwrap();
            for (channel, entries) in &indexes {
                for e in entries {
                    let m = summary.seek_message(&bytes, chunk, e).unwrap();
                    assert_eq!(m.channel.id, channel.id);
                    assert_eq!(m.log_time, e.log_time);
                    assert!(chunk.message_start_time <= e.log_time);
                    assert!(e.log_time <= chunk.message_end_time);
                    seen += 1;
                }
            }
        }
        assert_eq!(seen, reference.len(), "{compression:?}");

        let a = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(a.name, "problem/planar-box.toml");
        assert_eq!(a.data.len() as u64, summary.attachment_indexes[0].data_size);
        assert_eq!(summary.metadata_indexes.len(), 1);
        let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
        assert_eq!(meta.name, planscope_schemas::METADATA_NAME);

        // The footer's summary CRC covers the summary and the footer up to the CRC; the data
        // end's CRC everything before it.
        let footer = bytes.len() - 8 - 29;
        assert_eq!(bytes[footer], 0x02);
        let summary_start = u64_at(&bytes, footer + 9) as usize;
        assert_eq!(
            u32_at(&bytes, footer + 25),
            crc32fast::hash(&bytes[summary_start..footer + 25])
        );
        let data_end = summary_start - 13;
        assert_eq!(bytes[data_end], 0x0F);
        assert_eq!(
            u32_at(&bytes, data_end + 9),
            crc32fast::hash(&bytes[..data_end])
        );
    }
}

#[test]
fn the_same_run_gives_the_same_bytes() {
    let (d1, d2) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let a = record(Compression::Lz4, d1.path()).0;
    let b = record(Compression::Lz4, d2.path()).0;
    assert!(a == b, "two logical-clock recordings of one run differ");
}
