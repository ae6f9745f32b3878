//! `record --switch-at STAGE --then ...` (IMG's change of strategy): phases on one roadmap,
//! each phase's events after its `/run/phase` event, the per-phase metrics `analyze` reports,
//! and the bad inputs.

use super::{fails, ok, run};
use planscope_analyzer::reader::{Item, LogReader};
use planscope_schemas::Event;
use std::path::Path;

fn record_switch(log: &Path, then: &str, nodes: &str, extra: &[&str]) -> String {
    let l = log.to_str().unwrap();
    let mut args = vec![
        "record",
        "--problem",
        "rigid-maze",
        "--planner",
        "basic-prm",
        "--switch-at",
        "learning-decay",
        "--then",
        then,
        "--nodes",
        nodes,
        "--clock",
        "logical",
        "-o",
        l,
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

/// Per phase of the log: its event, and the sample purposes and node count of its events.
fn phases(log: &Path) -> Vec<(planscope_schemas::PhaseStarted, Vec<String>, u64)> {
    let mut r = LogReader::open(log).unwrap();
    let mut out: Vec<(planscope_schemas::PhaseStarted, Vec<String>, u64)> = Vec::new();
    while let Some(item) = r.next_item().unwrap() {
        let Item::Event { event, .. } = item else {
            continue;
        };
        match event {
            Event::Phase(p) => out.push((p, Vec::new(), 0)),
            Event::Sample(s) => {
                let last = out
                    .last_mut()
                    .expect("a phase event before the first sample");
                if !last.1.iter().any(|p| *p == s.purpose) {
                    last.1.push(s.purpose.into_owned());
                }
            }
            Event::Node(_) => out.last_mut().expect("phase before nodes").2 += 1,
            _ => {}
        }
    }
    out
}

/// `analyze LOG --out DIR/an`, and its `phases.csv`.
fn analyzed_phases(log: &Path, dir: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let out = dir.join("an");
    ok(&[
        "analyze",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    csv(&out.join("phases.csv"))
}

fn csv(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            head.iter()
                .zip(l.split(','))
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn each_phase_is_its_planners_and_analyze_finds_each_switch() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("img.mcap");
    let err = record_switch(&log, "obprm,gauss-prm", "1500", &[]);
    assert!(err.contains("basic-prm>obprm>gauss-prm"), "{err}");
    let got = phases(&log);
    let names: Vec<&str> = got.iter().map(|(p, ..)| p.planner.as_str()).collect();
    assert_eq!(names, ["basic-prm", "obprm", "gauss-prm"], "{err}");
    // Which planner made which event: each phase's samples are its planner's own kinds.
    assert_eq!(got[0].1, ["node"]);
    assert!(
        got[1].1.iter().all(|p| p.starts_with("obprm")),
        "{:?}",
        got[1].1
    );
    assert!(got[2].1.iter().all(|p| p == "gauss-pair"), "{:?}", got[2].1);
    let rows = analyzed_phases(&log, dir.path());
    assert_eq!(rows.len(), 3);
    let mut total = 0;
    for (k, ((p, _, nodes), row)) in got.iter().zip(&rows).enumerate() {
        assert_eq!(row["planner"], p.planner);
        assert_eq!(row["first_node"], p.nodes.to_string());
        assert_eq!(row["nodes"], nodes.to_string());
        total += nodes;
        // The switch decided live is the crossing `analyze` finds over the phase's bins.
        if let Some((next, ..)) = got.get(k + 1) {
            assert_eq!(next.after_stage.as_deref(), Some("learning-decay"));
            assert_eq!(row["ended_by"], "learning-decay");
            assert_eq!(
                row["t_lw_bin"],
                next.after_bin.unwrap().to_string(),
                "{row:?}"
            );
            // The phase ended in the bin after its crossing's: within a bin of nodes.
            let first_bin: u64 = row["first_bin"].parse().unwrap();
            assert!(next.after_bin.unwrap() >= first_bin + 4, "{row:?}");
        } else {
            assert_eq!(row["ended_by"], "nodes");
        }
    }
    assert_eq!(total, 1500);
    // Same seed, same run: byte for byte.
    let again = dir.path().join("again.mcap");
    record_switch(&again, "obprm,gauss-prm", "1500", &[]);
    assert_eq!(std::fs::read(&log).unwrap(), std::fs::read(&again).unwrap());
}

#[test]
fn a_switch_never_reached_ends_on_the_other_rule_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.mcap");
    let err = record_switch(&log, "obprm", "60", &[]);
    assert!(
        err.contains("switch-at learning-decay: not reached"),
        "{err}"
    );
    let got = phases(&log);
    assert_eq!(got.len(), 1, "only basic-prm planned");
    let rows = analyzed_phases(&log, dir.path());
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["ended_by"], "nodes");
}

#[test]
fn switch_then_stop_at_ends_the_last_phase_at_its_stage() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("stop.mcap");
    let err = record_switch(&log, "obprm", "6000", &["--stop-at", "learning-decay"]);
    let s: serde_json::Value =
        serde_json::from_str(&ok(&["analyze", log.to_str().unwrap(), "--format", "json"])).unwrap();
    assert_eq!(s["run_end"]["stop_reason"], "stage", "{err}");
    let phases = s["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 2);
    assert_eq!(phases[1]["planner"], "obprm");
    assert_eq!(s["stop_at"]["bin"], phases[1]["crossings"][2].to_string());
}

#[test]
fn bad_switches_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let l = dir.path().join("x.mcap");
    let l = l.to_str().unwrap();
    let base = [
        "record",
        "--problem",
        "rigid-maze",
        "--planner",
        "basic-prm",
        "-o",
        l,
    ];
    let with = |extra: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    fails(
        &with(&["--switch-at", "someday", "--then", "obprm"]),
        &["--switch-at someday", "learning-decay"],
    );
    fails(
        &with(&["--switch-at", "learning-decay", "--then", "obprm,nope"]),
        &["--then", "unknown planner 'nope'"],
    );
    fails(
        &with(&["--switch-at", "learning-decay", "--then", "rrt-connect"]),
        &["--then rrt-connect", "roadmap planner"],
    );
    fails(
        &with(&[
            "--switch-at",
            "learning-decay",
            "--then",
            "obprm",
            "--set",
            "q=0.1",
        ]),
        &["--set q", "none of the phases"],
    );
    // --then needs --switch-at, and the other way round (clap's usage errors, exit 2).
    let o = run(&with(&["--then", "obprm"]));
    assert_eq!(o.status.code(), Some(2));
    let o = run(&with(&["--switch-at", "learning-decay"]));
    assert_eq!(o.status.code(), Some(2));
    assert!(!Path::new(l).exists(), "no log for a refused run");
}

/// Nodes in the roadmap when each hard-region sample was drawn.
fn hard_region_samples(log: &Path) -> Vec<u64> {
    samples_with_nodes(log)
        .into_iter()
        .filter(|(_, s)| s.purpose == "hard-region")
        .map(|(nodes, _)| nodes)
        .collect()
}

#[test]
fn a_sweep_runs_adaptive_prm_with_the_analysis_live() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("sweep.toml");
    std::fs::write(
        &m,
        r#"
name = "adaptive"
seeds = 1
logical_clock = true
[stop]
nodes = 800
[[group]]
problems = ["rigid-maze"]
planners = [{ name = "adaptive-prm", set = { stall = 0 } }]
"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    ok(&["sweep", m.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let log = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("the sweep's log");
    // Without the live analysis the planner never adapts.
    assert!(!hard_region_samples(&log).is_empty());
}

#[test]
fn adaptive_prm_samples_near_hard_nodes_only_after_learning_decays() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("adaptive.mcap");
    let l = log.to_str().unwrap();
    record_adaptive(&log, &[]);
    let hard = hard_region_samples(&log);
    let out = dir.path().join("an");
    ok(&["analyze", l, "--out", out.to_str().unwrap()]);
    let bins = csv(&out.join("bins.csv"));
    let decay = bins
        .iter()
        .position(|b| b["stage_first_fall"] == "learning-decay")
        .expect("learning decay within 800 nodes") as u64;
    assert!(
        !hard.is_empty(),
        "no hard-region sample after learning decay"
    );
    // The live view changes when a bin closes, at the next bin's first node.
    assert!(
        hard[0] > (decay + 1) * 20,
        "first hard-region sample at {} nodes, learning decay at bin {decay}",
        hard[0]
    );
}

/// Records adaptive-prm on rigid-maze (800 nodes, logical clock, no stall stop) to `log`, with
/// `extra` arguments.
fn record_adaptive(log: &Path, extra: &[&str]) {
    let mut args = vec![
        "record",
        "--problem",
        "rigid-maze",
        "--planner",
        "adaptive-prm",
        "--set",
        "stall=0",
        "--nodes",
        "800",
        "--clock",
        "logical",
        "-o",
        log.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&args);
}

/// Each sample with the node count when it was drawn.
fn samples_with_nodes(log: &Path) -> Vec<(u64, planscope_schemas::Sample)> {
    let mut r = LogReader::open(log).unwrap();
    let (mut nodes, mut out) = (0u64, Vec::new());
    while let Some(item) = r.next_item().unwrap() {
        match item {
            Item::Event {
                event: Event::Node(_),
                ..
            } => nodes += 1,
            Item::Event {
                event: Event::Sample(s),
                ..
            } => out.push((nodes, s)),
            _ => {}
        }
    }
    out
}

#[test]
fn adaptive_prm_thins_easy_regions_only_once_it_adapts() {
    let dir = tempfile::tempdir().unwrap();
    let logs: Vec<_> = ["0", "1"]
        .iter()
        .map(|thin| {
            let log = dir.path().join(format!("thin-{thin}.mcap"));
            record_adaptive(&log, &["--set", &format!("thin={thin}")]);
            log
        })
        .collect();
    let out = dir.path().join("an");
    ok(&[
        "analyze",
        logs[0].to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let decay = csv(&out.join("bins.csv"))
        .iter()
        .position(|b| b["stage_first_fall"] == "learning-decay")
        .expect("learning decay within 800 nodes") as u64;
    let (plain, thinned) = (samples_with_nodes(&logs[0]), samples_with_nodes(&logs[1]));
    let first_difference = plain
        .iter()
        .zip(&thinned)
        .position(|(a, b)| a != b)
        .expect("thin=1 changed no sample");
    // The same draws until the view says the run adapts (a bin after the crossing), then some
    // uniform draws are dropped unchecked.
    assert!(
        plain[first_difference].0 > (decay + 1) * 20,
        "the runs part at {} nodes, learning decay at bin {decay}",
        plain[first_difference].0
    );
}
