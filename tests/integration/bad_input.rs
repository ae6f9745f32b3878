//! Bad input: one clear message naming what and where, non-zero exit, no panic.

use super::{fails, record};
use planscope_schemas::{topics, MESSAGE_SCHEMAS};
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

#[test]
fn not_an_mcap() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.mcap");
    std::fs::write(&p, "hello, not a log").unwrap();
    fails(
        &["info", p.to_str().unwrap()],
        &["x.mcap", "not an MCAP file"],
    );
    fails(
        &["analyze", p.to_str().unwrap()],
        &["x.mcap", "not an MCAP file"],
    );
    fails(&["info", "/nonexistent/y.mcap"], &["y.mcap"]);
}

#[test]
fn truncated_log_is_read_up_to_its_last_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let log = record(dir.path(), "planar-point", "basic-prm", 300, &[]);
    let bytes = std::fs::read(&log).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let o = super::run(&["info", cut.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("truncated:  yes"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("truncated"));
    let o = super::run(&["analyze", cut.to_str().unwrap(), "--format", "json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["truncated"], true);
    let nodes = v["nodes"].as_u64().unwrap();
    assert!(nodes > 0 && nodes < 300, "{nodes}");
}

/// Writes a log whose messages are given as (topic, json) pairs.
fn write_log(path: &Path, messages: &[(&str, String)]) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = mcap::WriteOptions::new()
        .profile("planscope")
        .create(BufWriter::new(f))
        .unwrap();
    let mut ch = BTreeMap::new();
    for s in MESSAGE_SCHEMAS {
        let sid = w
            .add_schema(s.name, "jsonschema", s.text.as_bytes())
            .unwrap();
        ch.insert(
            s.topic,
            w.add_channel(sid, s.topic, "json", &BTreeMap::new())
                .unwrap(),
        );
    }
    for (i, (t, data)) in messages.iter().enumerate() {
        let h = mcap::records::MessageHeader {
            channel_id: ch[t],
            sequence: i as u32,
            log_time: i as u64,
            publish_time: i as u64,
        };
        w.write_to_known_channel(&h, data.as_bytes()).unwrap();
    }
    w.finish().unwrap();
}

fn start_json(dir: &Path) -> serde_json::Value {
    let log = record(dir, "planar-point", "basic-prm", 5, &[]);
    let o = super::run(&["analyze", log.to_str().unwrap(), "--format", "json"]);
    assert!(o.status.success());
    // A real /run/start, taken from a recorded log through the Python-free path: re-read it.
    let bytes = std::fs::read(&log).unwrap();
    let stream = mcap::MessageStream::new(&bytes).unwrap();
    for m in stream {
        let m = m.unwrap();
        if m.channel.topic == topics::RUN_START {
            return serde_json::from_slice(&m.data).unwrap();
        }
    }
    panic!("no /run/start");
}

#[test]
fn newer_schema_major_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = start_json(dir.path());
    let newer = format!("{}.0.0", planscope_schemas::SCHEMA_MAJOR + 1);
    s["schema_version"] = newer.clone().into();
    let p = dir.path().join("new.mcap");
    write_log(&p, &[(topics::RUN_START, s.to_string())]);
    fails(
        &["info", p.to_str().unwrap()],
        &["new.mcap", &newer, "upgrade planscope"],
    );
}

#[test]
fn missing_run_start_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nostart.mcap");
    write_log(&p, &[(topics::NODES, r#"{"node":0}"#.into())]);
    fails(
        &["analyze", p.to_str().unwrap()],
        &["nostart.mcap", "not /run/start"],
    );
    let p = dir.path().join("empty.mcap");
    write_log(&p, &[]);
    fails(
        &["info", p.to_str().unwrap()],
        &["empty.mcap", "no /run/start"],
    );
}

#[test]
fn unparsable_message_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = start_json(dir.path());
    let p = dir.path().join("bad.mcap");
    write_log(
        &p,
        &[
            (topics::RUN_START, s.to_string()),
            (topics::NODES, r#"{"node":"zero"}"#.into()),
        ],
    );
    fails(
        &["analyze", p.to_str().unwrap()],
        &["bad.mcap", "message 1 on /nodes does not parse"],
    );
    // Without regions the fold thread decodes part of the messages: same message.
    fails(
        &[
            "analyze",
            p.to_str().unwrap(),
            "--set",
            "regions.enabled=false",
        ],
        &["bad.mcap", "message 1 on /nodes does not parse"],
    );
}

#[test]
fn bad_record_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mcap");
    let o = out.to_str().unwrap();
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "rrt-star",
            "-o",
            o,
        ],
        &["unknown planner 'rrt-star'", "basic-prm", "rpp"],
    );
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
            "--set",
            "kk=3",
            "-o",
            o,
        ],
        &["no parameter 'kk'", "k, components"],
    );
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
            "--set",
            "k=0",
            "-o",
            o,
        ],
        &["k=0 is out of range"],
    );
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
            "--set",
            "k=abc",
            "-o",
            o,
        ],
        &["k=abc: not a number"],
    );
    fails(
        &[
            "record",
            "--problem",
            "nowhere",
            "--planner",
            "basic-prm",
            "-o",
            o,
        ],
        &["nowhere", "bundled: planar-point"],
    );
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
        ],
        &["-o FILE"],
    );
    fails(
        &[
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
            "--time=-1",
            "-o",
            o,
        ],
        &["--time"],
    );
    fails(
        &["analyze", "x.mcap", "--set", "bins=3"],
        &["analysis config", "bins"],
    );
}

#[test]
fn planner_that_needs_a_goal() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nogoal.toml");
    std::fs::write(&p, "name = \"ng\"\nworkspace = 2\nstart = [1.0, 1.0]\n[bounds]\nx = [0.0, 10.0]\ny = [0.0, 10.0]\n[[robot.links]]\nshapes = [{ sphere = 0.1 }]\n").unwrap();
    let out = dir.path().join("x.mcap");
    fails(
        &[
            "record",
            "--problem",
            p.to_str().unwrap(),
            "--planner",
            "rrt-connect",
            "-o",
            out.to_str().unwrap(),
        ],
        &["rrt-connect needs a goal"],
    );
}

/// `solid = true` on a mesh that is not closed: one line naming the obstacle and the mesh, exit
/// status 2, from `record` and from `check` alike.
#[test]
fn a_solid_mesh_must_be_closed() {
    let dir = tempfile::tempdir().unwrap();
    // A cube without its top face.
    let open = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
                f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
    std::fs::write(dir.path().join("lid-off.obj"), open).unwrap();
    let toml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/planar-point.toml"),
    )
    .unwrap();
    let at = toml
        .find("obstacles = [")
        .expect("planar-point.toml lists obstacles");
    let problem = format!(
        "{}obstacles = [\n  {{ mesh = \"lid-off.obj\", at = [5.0, 5.0, 0.0], solid = true }},\n{}",
        &toml[..at],
        &toml[at + "obstacles = [".len()..]
    );
    let file = dir.path().join("solid.toml");
    std::fs::write(&file, problem).unwrap();
    let f = file.to_str().unwrap();
    let states = dir.path().join("s.txt");
    std::fs::write(&states, "1 1\n").unwrap();
    let want = [
        "obstacles[0].solid",
        "'lid-off.obj' is not closed",
        "solid.toml",
    ];
    for args in [
        vec![
            "record",
            "--problem",
            f,
            "--planner",
            "basic-prm",
            "--no-record",
        ],
        vec![
            "check",
            "--problem",
            f,
            "--states",
            states.to_str().unwrap(),
        ],
    ] {
        let o = crate::run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = crate::fails(&args, &want);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

#[test]
fn huge_time_limits_and_seed_counts_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.mcap");
    let o = out.to_str().unwrap();
    for t in ["1e20", "inf", "-1", "0"] {
        let time = format!("--time={t}");
        fails(
            &[
                "record",
                "--problem",
                "planar-point",
                "--planner",
                "basic-prm",
                &time,
                "-o",
                o,
            ],
            &["--time", "positive number of seconds"],
        );
    }
    assert!(!out.exists());
    for (body, want) in [
        ("seeds = 4294967295\n", "seeds = 4294967295: at most 10000"),
        (
            "seeds = 2\n[stop]\ntime = 1e20\n",
            "stop.time = 100000000000000000000",
        ),
    ] {
        let m = dir.path().join("m.toml");
        std::fs::write(
            &m,
            format!("name = \"h\"\n{body}[[group]]\nproblems = [\"planar-point\"]\nplanners = [\"basic-prm\"]\n"),
        )
        .unwrap();
        let runs = dir.path().join("runs");
        fails(
            &[
                "sweep",
                m.to_str().unwrap(),
                "--out",
                runs.to_str().unwrap(),
                "--dry-run",
            ],
            &[want],
        );
    }
}

#[test]
fn oversized_messages_are_refused_before_they_are_decoded() {
    // Issue 29 case 8: a config array of 1.2e8 elements (a 252 KB compressed log) took 2.2 GB.
    let dir = tempfile::tempdir().unwrap();
    let s = start_json(dir.path());
    let zeros = vec!["0"; 1 << 20].join(",");
    let p = dir.path().join("big.mcap");
    write_log(
        &p,
        &[
            (topics::RUN_START, s.to_string()),
            (
                topics::SAMPLES,
                format!(r#"{{"config":[{zeros}],"valid":true,"checks":1}}"#),
            ),
        ],
    );
    fails(
        &["analyze", p.to_str().unwrap()],
        &[
            "big.mcap",
            "over the 1048576 bytes a /samples message may have",
        ],
    );
    let mut s = s;
    s["planner"]["params"]["pad"] = serde_json::Value::String("x".repeat(5 << 20));
    let p = dir.path().join("bigstart.mcap");
    write_log(&p, &[(topics::RUN_START, s.to_string())]);
    fails(
        &["info", p.to_str().unwrap()],
        &["bigstart.mcap", "/run/start is", "over the 4194304"],
    );
}

#[test]
fn zero_counts_are_refused_and_several_json_summaries_are_one_document() {
    // Issue 32, numbers and words: `--nodes 0` and friends were silently taken.
    let dir = tempfile::tempdir().unwrap();
    let log = record(dir.path(), "planar-point", "basic-prm", 30, &[]);
    let l = log.to_str().unwrap();
    let o = dir.path().join("z.mcap");
    let o = o.to_str().unwrap();
    for flag in ["--nodes", "--iterations", "--query-every"] {
        // Negative numbers too: they once read as unknown flags ("unexpected argument '-5'").
        for value in ["0", "-5"] {
            fails(
                &super::prm_args(&[flag, value, "-o", o]),
                &[flag, "must be at least 1"],
            );
        }
    }
    fails(
        &super::prm_args(&["--time", "-1", "-o", o]),
        &["--time -1", "positive number of seconds"],
    );
    fails(
        &["compare", l, "--jobs", "0"],
        &["--jobs", "must be at least 1"],
    );
    let text = super::ok(&["analyze", l, l, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&text).expect("one JSON document");
    assert_eq!(v.as_array().map(Vec::len), Some(2), "{text}");
}
