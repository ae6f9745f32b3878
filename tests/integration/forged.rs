//! Logs whose messages claim what the rest of the log contradicts (issue 29, cases 6, 7, 12): a
//! real log rewritten with one message changed or added, each refused with one clear line.

use super::{fails, record};
use planscope_schemas::topics;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Rewrites `src` into `dst` with `/run/start` passed through `edit_start` and `extra` messages
/// (topic, JSON) added after the last one; attachments and metadata are kept.
fn rewrite(
    src: &Path,
    dst: &Path,
    edit_start: impl Fn(&mut serde_json::Value),
    extra: &[(&str, String)],
) {
    let bytes = std::fs::read(src).unwrap();
    let f = std::fs::File::create(dst).unwrap();
    let mut w = mcap::WriteOptions::new()
        .profile("planscope")
        .create(std::io::BufWriter::new(f))
        .unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    for a in &summary.attachment_indexes {
        let att = mcap::read::attachment(&bytes, a).unwrap();
        w.attach(&att).unwrap();
    }
    let mut channels = BTreeMap::new();
    let mut seq = 0u32;
    let mut last_time = 0;
    let mut write = |w: &mut mcap::Writer<_>, ch: &mcap::Channel, data: &[u8], t: u64| {
        let id = *channels.entry(ch.topic.clone()).or_insert_with(|| {
            let s = ch.schema.as_ref().unwrap();
            let sid = w.add_schema(&s.name, &s.encoding, &s.data).unwrap();
            w.add_channel(sid, &ch.topic, &ch.message_encoding, &ch.metadata)
                .unwrap()
        });
        seq += 1;
        let h = mcap::records::MessageHeader {
            channel_id: id,
            sequence: seq,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&h, data).unwrap();
    };
    let mut by_topic = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let mut data = m.data.to_vec();
        if m.channel.topic == topics::RUN_START {
            let mut v: serde_json::Value = serde_json::from_slice(&data).unwrap();
            edit_start(&mut v);
            data = serde_json::to_vec(&v).unwrap();
        }
        if m.channel.topic == topics::RUN_END {
            // The extra messages go before the end.
            for (topic, json) in extra {
                let ch: &std::sync::Arc<mcap::Channel> = &by_topic[*topic];
                write(&mut w, ch, json.as_bytes(), last_time);
            }
        }
        by_topic.insert(m.channel.topic.clone(), m.channel.clone());
        last_time = m.log_time;
        write(&mut w, &m.channel, &data, m.log_time);
    }
    w.finish().unwrap();
}

fn tree_log(dir: &Path) -> PathBuf {
    record(
        dir,
        "rigid-walls",
        "rrt-connect",
        200,
        &["--clock", "logical"],
    )
}

#[test]
fn a_resolution_the_embedded_problem_cannot_take_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = tree_log(dir.path());
    let bad = dir.path().join("fine.mcap");
    rewrite(
        &log,
        &bad,
        |s| s["local_planner"]["resolution"] = 1e-300.into(),
        &[],
    );
    let b = bad.to_str().unwrap();
    let want = ["fine.mcap", "local_planner.resolution = 1e-300"];
    fails(
        &["analyze", b, "--set", "node.expansion_probability=1"],
        &want,
    );
    let out = dir.path().join("bench.log");
    fails(
        &[
            "export",
            "ompl-benchmark",
            b,
            "-o",
            out.to_str().unwrap(),
            "--set",
            "node.expansion_probability=1",
        ],
        &["fine.mcap", "1e-300"],
    );
}

#[test]
fn an_embedded_problem_of_another_cspace_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = tree_log(dir.path());
    let bad = dir.path().join("other.mcap");
    rewrite(
        &log,
        &bad,
        |s| {
            // One more coordinate everywhere /run/start lists them: consistent in itself, not
            // with the problem it embeds.
            let n = s["problem"]["dof_names"].as_array().unwrap().len();
            for v in s["problem"].as_object_mut().unwrap().values_mut() {
                if let Some(a) = v.as_array_mut().filter(|a| a.len() == n) {
                    let last = a[n - 1].clone();
                    a.push(if last.is_string() {
                        "extra".into()
                    } else {
                        last
                    });
                }
            }
            s["problem"]["dof"] = (s["problem"]["dof"].as_u64().unwrap() + 1).into();
        },
        &[],
    );
    fails(
        &[
            "analyze",
            bad.to_str().unwrap(),
            "--set",
            "node.expansion_probability=1",
        ],
        &["other.mcap", "coordinates, /run/start says 8"],
    );
}

#[test]
fn a_query_solved_through_nodes_the_log_lacks_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = record(
        dir.path(),
        "planar-point",
        "basic-prm",
        60,
        &["--clock", "logical"],
    );
    let query = |path: &str| {
        format!(
            r#"{{"name":"forged","start":[1.0,1.0],"goal":[9.0,9.0],"solved":true,"path":{path},"length":1.0,"iteration":1,"nodes":60}}"#
        )
    };
    let far = dir.path().join("far.mcap");
    rewrite(
        &log,
        &far,
        |_| {},
        &[(topics::QUERIES, query("[0, 99999]"))],
    );
    let f = far.to_str().unwrap();
    fails(&["info", f], &["far.mcap", "node 99999"]);
    fails(&["analyze", f], &["far.mcap", "node 99999"]);
    // Two nodes that exist but that no added edge joins.
    let bytes = std::fs::read(&log).unwrap();
    let mut joined = std::collections::BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == topics::EDGES {
            let enc = planscope_schemas::Encoding::parse(&m.channel.message_encoding).unwrap();
            let Some(Ok(planscope_schemas::Event::Edge(e))) =
                planscope_schemas::Event::decode(topics::EDGES, enc, &m.data)
            else {
                panic!("an edge attempt that does not decode")
            };
            if e.added {
                let to = e.to.unwrap();
                joined.insert(to.max(e.from) * 1000 + e.from.min(to));
            }
        }
    }
    let v = (1..60u64)
        .find(|v| !joined.contains(&(v * 1000)))
        .expect("node 0 joined to all");
    let unjoined = dir.path().join("unjoined.mcap");
    rewrite(
        &log,
        &unjoined,
        |_| {},
        &[(topics::QUERIES, query(&format!("[0, {v}]")))],
    );
    fails(
        &["analyze", unjoined.to_str().unwrap()],
        &["unjoined.mcap", "no added edge joins"],
    );
}
