//! The seed's learning decay (chapter VIII.D, Tables XI-XII, Figs 44-45) on the sweep manifest's
//! own roadmap runs of rigid-maze and rigid-hook, at the text's setting (IV.C: the metrics
//! "computed every twenty nodes", the defaults n = 20, k = 4): the qualitative findings the text
//! states there that these runs reproduce, each asserted with the text's words. They compare
//! planners with each other, which a crossing drawn at random would not settle; EXPERIMENTS.md
//! lists the findings these runs do not reproduce.

use super::ok;
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use planscope_study::sweep::{execute, Manifest};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const PROBLEMS: [&str; 2] = ["rigid-maze", "rigid-hook"];
const PLANNERS: [&str; 5] = ["basic-prm", "obprm", "gauss-prm", "maprm", "bridge-test"];

/// `planscope compare` of `logs` with `options`: `learning_decay.csv`'s row per (problem,
/// planner), column name to value.
fn decay(
    logs: &[String],
    options: &[&str],
    out: &Path,
) -> BTreeMap<(String, String), BTreeMap<String, String>> {
    let mut args = vec!["compare"];
    args.extend(logs.iter().map(String::as_str));
    args.extend(options);
    args.extend([
        "--set",
        "regions.enabled=false",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&args);
    let text = std::fs::read_to_string(out.join("learning_decay.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let row: BTreeMap<String, String> = head
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect();
            ((row["problem"].clone(), row["planner"].clone()), row)
        })
        .collect()
}

#[test]
#[cfg_attr(
    not(feature = "replication"),
    ignore = "replication-size, about 2 minutes: cargo test --features replication (.ci/run does)"
)]
fn learning_decay_finds_the_seeds_planner_differences_at_its_setting() {
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/sweeps/seed-replication.toml");
    let m = Manifest::load(&manifest).unwrap();
    let todo: Vec<_> = m
        .runs
        .iter()
        .filter(|r| {
            r.label.is_none()
                && PROBLEMS.contains(&r.problem.as_str())
                && PLANNERS.contains(&r.planner.as_str())
        })
        .cloned()
        .collect();
    assert_eq!(todo.len(), 4 * 10, "4 runs of 5 planners on 2 problems");
    let dir = tempfile::tempdir().unwrap();
    let (done, failures) = execute(
        &m,
        &todo,
        dir.path(),
        2,
        &Arc::new(AtomicBool::new(false)),
        &|_| {},
    );
    assert!(failures.is_empty() && done == todo.len(), "{failures:?}");
    let logs: Vec<String> = todo
        .iter()
        .map(|r| dir.path().join(r.log_name()).to_str().unwrap().to_string())
        .collect();

    // Certified diameters (within 0.1 %, the default) cross every threshold, by both rules, at
    // the bin exact diameters do, on every log, at the text's setting and at the largest bins
    // and windows it names (VI.B: n = 50, k = 8). Meanwhile: samples a node, per group.
    let large = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/seed-decay.toml");
    let mut samples_per_node: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for (log, run) in logs.iter().zip(&todo) {
        for file in [None, Some(large.as_path())] {
            let stages = |mode: &str| {
                let sets = vec![
                    format!("global.diameter={mode}"),
                    "regions.enabled=false".to_string(),
                ];
                let r = analyze(Path::new(log), &Config::load(file, &sets).unwrap()).unwrap();
                let bins = |v: &[planscope_analyzer::report::Crossing]| {
                    v.iter().map(|c| c.bin).collect::<Vec<_>>()
                };
                let last = r.bins.last().unwrap();
                let per_node = last.samples as f64 / last.nodes as f64;
                let s = r.summary;
                (
                    (bins(&s.stages_first_fall), bins(&s.stages_stay_below)),
                    per_node,
                )
            };
            let (auto, per_node) = stages("auto");
            assert_eq!(auto, stages("exact").0, "{log} with {file:?}");
            if file.is_none() {
                samples_per_node
                    .entry((run.problem.clone(), run.planner.clone()))
                    .or_default()
                    .push(per_node);
            }
        }
    }

    let at = decay(&logs, &[], &dir.path().join("n20k4"));
    let value = |prob: &str, planner: &str, col: &str| -> f64 {
        let row = &at[&(prob.to_string(), planner.to_string())];
        assert_eq!(
            row["reached"], "4",
            "{prob} {planner}: every run reaches decay"
        );
        row[col].parse().unwrap()
    };
    for prob in PROBLEMS {
        // VIII.D, Figs 44-45: "In the rigid-maze and in the rigid-hook problems, Basic-PRM
        // produces mostly cc-oversample nodes. In contrast, OBPRM produces many cc-expand
        // nodes." ... "Bridge-Test produces many cc-expand nodes".
        let basic = value(prob, "basic-prm", "cc_expand");
        assert!(
            value(prob, "basic-prm", "cc_oversample") > 0.5,
            "{prob}: Basic-PRM mostly cc-oversample"
        );
        let obprm = value(prob, "obprm", "cc_expand");
        assert!(
            obprm > 3.0 * basic,
            "{prob}: OBPRM {obprm} cc-expand against Basic-PRM's {basic}"
        );
        let bridge = value(prob, "bridge-test", "cc_expand");
        assert!(
            bridge > 0.3 && bridge > 10.0 * basic,
            "{prob}: Bridge-Test {bridge} cc-expand against Basic-PRM's {basic}"
        );
    }
    // "... but at a very high price (one order of magnitude as large as all the other
    // methods)": on rigid-maze Bridge-Test draws ten times the samples a node of any other.
    let mean = |k: (&str, &str)| {
        let v = &samples_per_node[&(k.0.to_string(), k.1.to_string())];
        v.iter().sum::<f64>() / v.len() as f64
    };
    let bridge = mean(("rigid-maze", "bridge-test"));
    for p in &PLANNERS[..4] {
        let other = mean(("rigid-maze", p));
        assert!(
            bridge > 10.0 * other,
            "rigid-maze: Bridge-Test {bridge} samples a node against {p}'s {other}"
        );
    }
}
