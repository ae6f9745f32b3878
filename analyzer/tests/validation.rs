//! A replay that validates: every event and the `/run/start` are checked against what came
//! before, and each violation is one error naming the file, the message, its topic and what is
//! wrong, never a panic or a silently different result.

mod common;

use common::{edge, node, sample};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use planscope_recorder::planners::{self, Params};
use planscope_recorder::record::{McapOptions, Recorder};
use planscope_recorder::{session, Problem};
use planscope_schemas::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn error_of(path: &Path) -> String {
    match analyze(path, &Config::default()) {
        Ok(_) => panic!("{} analyzed", path.display()),
        Err(e) => e.to_string(),
    }
}

fn expect(events: Vec<Event>, want: &[&str]) {
    let l = common::log(events, true);
    let e = error_of(&l.path);
    assert!(e.contains(l.path.to_str().unwrap()), "{e}");
    for w in want {
        assert!(e.contains(w), "wanted '{w}' in: {e}");
    }
}

#[test]
fn events_that_break_the_stream_are_errors() {
    let n = |id, q: Vec<f64>| {
        let Event::Node(mut x) = node(id, [0.0, 0.0]) else {
            unreachable!()
        };
        x.config = q;
        Event::Node(x)
    };
    expect(
        vec![n(0, vec![0.0, 0.0, 0.0])],
        &["message 1 on /nodes", "3 values for the 2 coordinates"],
    );
    // Protobuf carries a NaN as it is (JSON wrote null, which failed to parse): the replay
    // refuses it, in a file as on a live stream (below).
    expect(
        vec![sample(0, [f64::NAN, 1.0], true)],
        &[
            "message 1 on /samples",
            "non-finite value NaN at coordinate 0",
        ],
    );
    expect(
        vec![node(0, [0.0, 0.0]), edge(0, 5, true)],
        &["message 2 on /edges", "names node 5"],
    );
    expect(
        vec![node(1, [0.0, 0.0])],
        &["node 1 arrives where node 0 was expected"],
    );
    let Event::Edge(mut e) = edge(0, 1, true) else {
        unreachable!()
    };
    e.length = -1.0;
    expect(
        vec![node(0, [0.0, 0.0]), node(1, [1.0, 0.0]), Event::Edge(e)],
        &["message 3 on /edges", "edge length -1"],
    );
}

/// ... and on a live stream it is refused by the replay.
#[test]
fn a_live_stream_refuses_non_finite_configs() {
    use planscope_analyzer::stream::{Replay, Setup};
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    let config = Config::default();
    let mut replay = Replay::new(Setup {
        start: &start,
        config: &config,
        goal: None,
        offline: None,
        region_rows: true,
        classes: true,
    });
    replay.push(1, 1, &node(0, [0.0, 0.0])).unwrap();
    let e = replay
        .push(2, 2, &sample(0, [f64::NAN, 1.0], true))
        .unwrap_err();
    assert_eq!(e.sequence, 2);
    assert_eq!(e.topic, "/samples");
    assert!(
        e.to_string()
            .contains("non-finite value NaN at coordinate 0"),
        "{e}"
    );
}

/// A log of planar-point's run start changed by `edit`, with `attachments`.
fn log_with(
    dir: &Path,
    name: &str,
    edit: impl Fn(&mut RunStart),
    attachments: impl Fn(
        Vec<planscope_recorder::record::Attachment>,
    ) -> Vec<planscope_recorder::record::Attachment>,
) -> PathBuf {
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let mut start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    edit(&mut start);
    let path = dir.join(name);
    let mut rec = McapOptions::new()
        .clock(Clock::Logical)
        .create(
            &path,
            &start,
            &attachments(session::attachments(&problem)),
            BTreeMap::new(),
        )
        .unwrap();
    rec.record(node(0, [0.1, 0.1]));
    drop(rec);
    path
}

#[test]
fn a_run_start_that_disagrees_with_itself_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let same = |a| a;
    type Edit = Box<dyn Fn(&mut RunStart)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "bounds",
            Box::new(|s| s.problem.bounds.push([0.0, 1.0])),
            "problem.bounds has 3 entries for 2 coordinates",
        ),
        (
            "nan-bound",
            Box::new(|s| s.problem.bounds[0][1] = f64::NAN),
            "/run/start does not parse",
        ),
        (
            "huge-bounds",
            Box::new(|s| s.problem.bounds[0] = [-1e308, 1e308]),
            "problem.bounds[0]",
        ),
        (
            "dof",
            Box::new(|s| s.problem.dof = 10_000_000),
            "problem.dof = 10000000",
        ),
        (
            "resolution",
            Box::new(|s| s.local_planner.resolution = 0.0),
            "local_planner.resolution = 0",
        ),
    ];
    for (name, edit, want) in cases {
        let p = log_with(dir.path(), &format!("{name}.mcap"), edit, same);
        let e = error_of(&p);
        assert!(e.contains(want), "{name}: wanted '{want}' in: {e}");
    }
}

#[test]
fn another_problem_embedded_is_an_error_naming_both_hashes() {
    let dir = tempfile::tempdir().unwrap();
    let p = log_with(
        dir.path(),
        "swapped.mcap",
        |_| {},
        |mut a| {
            a[0].data = b"name = \"another problem\"\n".to_vec();
            a
        },
    );
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    let e = error_of(&p);
    assert!(e.contains(&start.problem.sha256), "{e}");
    assert!(
        e.contains("another problem than the one it was recorded on"),
        "{e}"
    );
}

/// A raw log: `/run/start` of planar-point, then `(topic, json)` messages in order.
fn raw_log(path: &Path, messages: &[(&str, String)]) {
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("planscope")
        .create(f)
        .unwrap();
    let mut ids = BTreeMap::new();
    let all = [(topics::RUN_START, serde_json::to_string(&start).unwrap())];
    for (seq, (topic, json)) in all
        .iter()
        .map(|(t, j)| (*t, j.clone()))
        .chain(messages.iter().cloned())
        .enumerate()
    {
        let id = *ids.entry(topic).or_insert_with(|| {
            let s = w.add_schema(topic, "jsonschema", b"{}").unwrap();
            w.add_channel(s, topic, "json", &BTreeMap::new()).unwrap()
        });
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: seq as u32,
            log_time: seq as u64,
            publish_time: seq as u64,
        };
        w.write_to_known_channel(&header, json.as_bytes()).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn run_end_must_be_last_and_once() {
    let dir = tempfile::tempdir().unwrap();
    let end = r#"{"stop_reason":"nodes","counts":{"iterations":0,"samples":0,"nodes":0,"edges":0,"edges_added":0,"growth":0,"queries":0,"checks":0},"time":{}}"#;
    let nd = serde_json::to_string(&match node(0, [0.1, 0.1]) {
        Event::Node(n) => n,
        _ => unreachable!(),
    })
    .unwrap();
    let p = dir.path().join("twice.mcap");
    raw_log(
        &p,
        &[(topics::RUN_END, end.into()), (topics::RUN_END, end.into())],
    );
    assert!(error_of(&p).contains("after /run/end"), "{}", error_of(&p));
    let p = dir.path().join("mid.mcap");
    raw_log(
        &p,
        &[(topics::RUN_END, end.into()), (topics::NODES, nd.clone())],
    );
    let e = error_of(&p);
    assert!(
        e.contains("message 2 on /nodes comes after /run/end"),
        "{e}"
    );
    let p = dir.path().join("ok.mcap");
    raw_log(&p, &[(topics::NODES, nd), (topics::RUN_END, end.into())]);
    let r = analyze(&p, &Config::default()).unwrap();
    assert_eq!(r.summary.nodes, 1);
    assert!(!r.summary.truncated);
}

#[test]
fn counts_add_up_each_topic_over_its_channels() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("channels.mcap");
    let problem = Problem::open("planar-point").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &problem, &[]).unwrap();
    let start = session::run_start(&problem, info, &params, 1, Clock::Logical).unwrap();
    let f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("planscope")
        .create(f)
        .unwrap();
    let channel = |w: &mut mcap::Writer<_>, topic: &str, tag: &str| {
        let s = w.add_schema(topic, "jsonschema", b"{}").unwrap();
        let meta = BTreeMap::from([("tag".to_string(), tag.to_string())]);
        w.add_channel(s, topic, "json", &meta).unwrap()
    };
    let ids = [
        channel(&mut w, topics::RUN_START, "a"),
        channel(&mut w, topics::NODES, "a"),
        // A second channel of the same topic, and one of a topic planscope does not read.
        channel(&mut w, topics::NODES, "b"),
        channel(&mut w, "/extra", "a"),
    ];
    let node_json = |i: u64| {
        serde_json::to_string(&match node(i, [0.1 + 0.1 * i as f64, 0.1]) {
            Event::Node(n) => n,
            _ => unreachable!(),
        })
        .unwrap()
    };
    let messages = [
        (ids[0], serde_json::to_string(&start).unwrap()),
        (ids[1], node_json(0)),
        (ids[3], "{}".to_string()),
        (ids[2], node_json(1)),
        (ids[1], node_json(2)),
        (ids[3], "{}".to_string()),
    ];
    for (seq, (id, json)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: *id,
            sequence: seq as u32 + 1,
            log_time: seq as u64,
            publish_time: seq as u64,
        };
        w.write_to_known_channel(&header, json.as_bytes()).unwrap();
    }
    w.finish().unwrap();
    let mut r = planscope_analyzer::reader::LogReader::open(&path).unwrap();
    while r.next_item().unwrap().is_some() {}
    let want = BTreeMap::from([
        ("/extra".to_string(), 2),
        (topics::NODES.to_string(), 3),
        (topics::RUN_START.to_string(), 1),
    ]);
    assert_eq!(r.counts(), want);
}
