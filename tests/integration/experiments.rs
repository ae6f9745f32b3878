//! Sweeps, comparisons and plots.

use super::{bin, fails, ok, run, succeeds};
use std::path::Path;

pub(crate) const MANIFEST: &str = r#"
name = "t"
seeds = 2
logical_clock = true
[stop]
nodes = 40
[[group]]
problems = ["planar-point"]
planners = ["basic-prm", { name = "rrt-expand", label = "big", set = { q = 0.2 } }]
"#;

pub(crate) fn manifest(dir: &Path, text: &str) -> String {
    let p = dir.join("sweep.toml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Runs, expects success, returns stderr (where sweep reports progress).
pub(crate) fn stderr_of(args: &[&str]) -> String {
    String::from_utf8_lossy(&succeeds(args).stderr).into_owned()
}

/// The figures drawn for a group; one log also gets `roadmap`.
const GROUP_FIGURES: [&str; 7] = [
    "node_types",
    "diameters",
    "delta",
    "components",
    "visibility_regions",
    "coverage",
    "visibility_histogram",
];

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn sweep_runs_resumes_shards_and_each_run_repeats_alone() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), MANIFEST);
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let err = stderr_of(&["sweep", &m, "--out", o, "--jobs", "2"]);
    assert!(
        err.contains("4 runs, 0 already complete, 4 to run"),
        "{err}"
    );
    let man = json(&out.join("manifest.json"));
    let runs = man["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert!(out.join(r["log"].as_str().unwrap()).exists(), "{r}");
    }
    assert_eq!(runs[2]["id"], "planar-point__rrt-expand-big__s00");
    assert_eq!(runs[2]["set"][0], "q=0.2");

    // Resume: complete logs are skipped; a missing one (with a stale .part) is redone, the same.
    let err = stderr_of(&["sweep", &m, "--out", o]);
    assert!(err.contains("4 already complete, 0 to run"), "{err}");
    let victim = out.join(runs[3]["log"].as_str().unwrap());
    let before = std::fs::read(&victim).unwrap();
    std::fs::remove_file(&victim).unwrap();
    std::fs::write(
        out.join(format!("{}.part", runs[3]["log"].as_str().unwrap())),
        b"junk",
    )
    .unwrap();
    let err = stderr_of(&["sweep", &m, "--out", o]);
    assert!(err.contains("3 already complete, 1 to run"), "{err}");
    assert_eq!(
        std::fs::read(&victim).unwrap(),
        before,
        "a rerun gives the same log"
    );

    // The command in manifest.json repeats a run alone, byte for byte.
    let cmd = runs[1]["command"]
        .as_str()
        .unwrap()
        .replace(o, dir.path().to_str().unwrap());
    let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    ok(&args);
    let alone = dir.path().join(runs[1]["log"].as_str().unwrap());
    assert_eq!(
        std::fs::read(alone).unwrap(),
        std::fs::read(out.join(runs[1]["log"].as_str().unwrap())).unwrap()
    );

    // Shards: every second run, from the flag or from Slurm's variables.
    let listed = ok(&["sweep", &m, "--out", o, "--shard", "1/2", "--dry-run"]);
    let idx: Vec<&str> = listed
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(idx, ["1", "3"], "{listed}");
    let out2 = bin()
        .args(["sweep", &m, "--out", o, "--shard", "--dry-run"])
        .env("SLURM_ARRAY_TASK_ID", "0")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    let listed = String::from_utf8_lossy(&out2.stdout);
    let idx: Vec<&str> = listed
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(idx, ["0", "3"], "{listed}");
    fails(
        &["sweep", &m, "--out", o, "--shard", "2/2"],
        &["--shard '2/2'"],
    );
    let o3 = bin()
        .args(["sweep", &m, "--out", o, "--shard"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(!o3.status.success());
    assert!(String::from_utf8_lossy(&o3.stderr).contains("SLURM_ARRAY_TASK_ID"));
}

#[test]
fn compare_groups_runs_and_reports_bad_logs() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &MANIFEST.replace("nodes = 40", "nodes = 300"));
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    stderr_of(&["sweep", &m, "--out", o]);
    // A corrupt log and a cut one sit among the good ones.
    std::fs::write(out.join("junk.mcap"), b"not a log").unwrap();
    let good = std::fs::read(out.join("planar-point__basic-prm__s00.mcap")).unwrap();
    std::fs::write(out.join("zcut.mcap"), &good[..good.len() * 2 / 3]).unwrap();
    // A looping link, in the folder and named on its own, is one more bad log, not the end.
    std::os::unix::fs::symlink("loop.mcap", out.join("loop.mcap")).unwrap();
    let cmp = dir.path().join("cmp");
    let looping = out.join("loop.mcap");
    let o2 = run(&[
        "compare",
        o,
        looping.to_str().unwrap(),
        "--out",
        cmp.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    // The good logs are compared and written; the exit says some were left out.
    assert_eq!(
        o2.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    assert!(String::from_utf8_lossy(&o2.stderr).contains("3 of 7 logs were left out"));
    let text = String::from_utf8_lossy(&o2.stdout);
    assert!(text.contains("4 logs in 2 groups, 3 skipped"), "{text}");
    assert!(
        text.contains("planar-point/basic-prm") && text.contains("planar-point/rrt-expand"),
        "{text}"
    );
    let err = String::from_utf8_lossy(&o2.stderr);
    assert!(
        err.contains("junk.mcap")
            && err.contains("zcut.mcap")
            && err.contains("truncated")
            && err.contains("loop.mcap"),
        "{err}"
    );

    // The group's final node-type shares are the means of the runs' own.
    let c = json(&cmp.join("compare.json"));
    let g = &c["groups"][0];
    assert_eq!(g["planner"], "basic-prm");
    assert_eq!(g["seeds"].as_array().unwrap().len(), 2);
    let mut shares = Vec::new();
    let mut low_of_nodes = Vec::new();
    for log in g["logs"].as_array().unwrap() {
        let s: serde_json::Value =
            serde_json::from_str(&ok(&["analyze", log.as_str().unwrap(), "--format", "json"]))
                .unwrap();
        shares.push(
            s["classes"]["cc-oversample"]["proportion"]
                .as_f64()
                .unwrap(),
        );
        low_of_nodes.push(s["visibility"]["of_nodes"]["low"].as_f64().unwrap());
    }
    let last = g["series"].as_array().unwrap().last().unwrap();
    assert_eq!(last["nodes"], 300);
    let mean = (shares[0] + shares[1]) / 2.0;
    let got = last["stats"][3]["mean"].as_f64().unwrap();
    assert!((got - mean).abs() < 1e-12, "{got} vs {mean}");
    let std = last["stats"][3]["std"].as_f64().unwrap();
    assert!((std - (shares[0] - shares[1]).abs() / 2.0).abs() < 1e-12);
    // Tables VIII-IX spread the visibility regions' shares of all nodes (the series' third
    // from last), not of growth sites.
    let stats = last["stats"].as_array().unwrap();
    let got = stats[stats.len() - 3]["mean"].as_f64().unwrap();
    let want = (low_of_nodes[0] + low_of_nodes[1]) / 2.0;
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    for f in [
        "series.csv",
        "std_thresholds.csv",
        "learning_decay.csv",
        "goal_region.csv",
    ] {
        let t = std::fs::read_to_string(cmp.join(f)).unwrap();
        assert_eq!(
            t.lines().next().unwrap().split(',').next(),
            Some("group"),
            "{f}"
        );
        assert!(t.lines().count() >= 3, "{f}: {t}");
    }
    // Goal region: PRM samples are at least its nodes; a node count, never before node 1.
    for g in c["groups"].as_array().unwrap() {
        let gs = &g["goal"];
        assert_eq!(gs["runs"], 2, "{g}");
        if gs["reached"].as_u64().unwrap() > 0 {
            assert!(
                gs["samples"]["mean"].as_f64().unwrap() >= gs["nodes"]["mean"].as_f64().unwrap()
            );
        }
    }
    fails(
        &["compare", dir.path().join("nothing").to_str().unwrap()],
        &["nothing"],
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    fails(&["compare", empty.to_str().unwrap()], &["no .mcap logs"]);
}

fn check_image(p: &Path) {
    let b = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    match p.extension().and_then(|e| e.to_str()) {
        Some("png") => assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", p.display()),
        Some("svg") => {
            let t = String::from_utf8_lossy(&b);
            assert!(t.contains("<svg") && t.contains("<text"), "{}", p.display());
        }
        _ => panic!("{}", p.display()),
    }
}

#[test]
fn plots_for_one_log_and_for_groups() {
    let dir = tempfile::tempdir().unwrap();
    let log = super::record(dir.path(), "planar-point", "basic-prm", 100, &[]);
    let out = dir.path().join("a");
    let l = log.to_str().unwrap();
    ok(&[
        "analyze",
        l,
        "--out",
        out.to_str().unwrap(),
        "--plots",
        "--plot-format",
        "both",
        "--log-x",
        "--color-by",
        "region",
    ]);
    for f in GROUP_FIGURES.iter().chain(&["roadmap"]) {
        check_image(&out.join("plots").join(format!("{f}.png")));
        check_image(&out.join("plots").join(format!("{f}.svg")));
    }
    let fresh = dir.path().join("never-written");
    fails(
        &[
            "analyze",
            l,
            "--out",
            fresh.to_str().unwrap(),
            "--plots",
            "--dofs",
            "0,5",
        ],
        &["--dofs 0,5", "2 coordinates"],
    );
    // Said before any work: no folder, no CSVs.
    assert!(!fresh.exists());
    fails(&["analyze", l, "--plots"], &["--plots needs --out"]);

    let m = manifest(dir.path(), MANIFEST);
    let sw = dir.path().join("sw");
    stderr_of(&["sweep", &m, "--out", sw.to_str().unwrap()]);
    let cmp = dir.path().join("cmp");
    ok(&[
        "compare",
        sw.to_str().unwrap(),
        "--out",
        cmp.to_str().unwrap(),
        "--plots",
        "--plot-format",
        "svg",
    ]);
    let g = cmp.join("plots/planar-point_basic-prm");
    for f in GROUP_FIGURES {
        check_image(&g.join(format!("{f}.svg")));
    }
    check_image(&cmp.join("plots/planar-point_coverage_rate.svg"));
    assert!(!g.join("node_types.png").exists(), "svg only");
}

#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_quietly() {
    use std::io::Read;
    use std::process::Stdio;
    // More lines than a pipe buffers, so the writer meets the closed pipe.
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("states.txt");
    std::fs::write(&states, "0.5 0.5\n".repeat(20000)).unwrap();
    let mut child = bin()
        .args(["check", "--problem", "planar-point", "--states"])
        .arg(&states)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte and hang up.
    let mut one = [0u8; 1];
    child.stdout.take().unwrap().read_exact(&mut one).unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        o.status.success() || o.status.code() == Some(0),
        "{:?}: {err}",
        o.status
    );
}

#[test]
fn a_failed_run_does_not_stop_the_sweep_and_interrupt_counts_are_true() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), MANIFEST);
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    // The first run cannot create its log: a folder sits where its file goes.
    std::fs::create_dir(out.join("planar-point__basic-prm__s00.mcap.part")).unwrap();
    let o = run(&["sweep", &m, "--out", out.to_str().unwrap(), "--jobs", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1 of 4 runs failed"), "{err}");
    assert!(err.contains("planar-point__basic-prm__s00"), "{err}");
    let logs = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
        .count();
    assert_eq!(logs, 3, "the other runs went on");

    // Interrupted while its runs are long: the count it gives is the logs it finished.
    let long = manifest(
        dir.path(),
        &MANIFEST.replace("nodes = 40", "nodes = 100000000"),
    );
    let out2 = dir.path().join("out2");
    let child = bin()
        .args([
            "sweep",
            &long,
            "--out",
            out2.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let sent = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("interrupted: 0 of 4 runs finished"), "{err}");
}

/// The benchmark answers agree wherever they are shown: `record`'s summary line, `info`,
/// `analyze`'s summary.json and `compare`'s benchmark.csv give the same first solution.
#[test]
fn first_solution_is_the_same_in_record_info_analyze_and_compare() {
    let dir = tempfile::tempdir().unwrap();
    let mut nodes = Vec::new();
    for seed in ["1", "2", "3"] {
        let log = dir.path().join(format!("s{seed}.mcap"));
        let o = crate::run(&[
            "record",
            "--problem",
            "planar-box",
            "--planner",
            "rrt-connect",
            "--until-solved",
            "--seed",
            seed,
            "-o",
            log.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        let n: u64 = err
            .split("first solution at ")
            .nth(1)
            .and_then(|s| s.split(", ").nth(1))
            .and_then(|s| s.strip_suffix(" nodes"))
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no first solution in: {err}"));
        let info = crate::ok(&["info", log.to_str().unwrap()]);
        assert!(
            info.contains("first solution at ") && info.contains(&format!(", {n} nodes,")),
            "{info}"
        );
        let out = dir.path().join(format!("a{seed}"));
        crate::ok(&[
            "analyze",
            log.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["first_solution"]["nodes"], n, "{summary}");
        assert!(summary["first_solution"]["seconds"].as_f64().unwrap() > 0.0);
        assert!(summary["solution_length"].as_f64().unwrap() > 0.0);
        nodes.push(n);
    }
    let out = dir.path().join("cmp");
    let logs: Vec<String> = (1..=3)
        .map(|s| dir.path().join(format!("s{s}.mcap")).display().to_string())
        .collect();
    let mut args = vec!["compare"];
    args.extend(logs.iter().map(String::as_str));
    args.extend(["--out", out.to_str().unwrap()]);
    crate::ok(&args);
    let csv = std::fs::read_to_string(out.join("benchmark.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("solved"), "3");
    assert_eq!(col("success_rate"), "1");
    nodes.sort_unstable();
    assert_eq!(col("nodes_median").parse::<f64>().unwrap(), nodes[1] as f64);
}

#[test]
fn compare_names_groups_by_label_or_integer_parameters_and_warns_on_shared_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let logs: Vec<String> = [("3", "a"), ("10", "b"), ("10", "c")]
        .iter()
        .map(|(k, sub)| {
            let sub = dir.path().join(sub);
            std::fs::create_dir(&sub).unwrap();
            let kk = format!("k={k}");
            let extra = ["--seed", "1", "--set", &kk];
            let log = super::record(&sub, "planar-point", "basic-prm", 30, &extra);
            log.to_str().unwrap().to_string()
        })
        .collect();
    let o = run(&["compare", &logs[0], &logs[1], &logs[2]]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("basic-prm[k=10]") && text.contains("basic-prm[k=3]"),
        "{text}"
    );
    assert!(!text.contains("k=10.0"), "{text}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("group planar-point/basic-prm[k=10]: several runs have seed 1"),
        "{err}"
    );
    assert!(!err.contains("basic-prm[k=3]"), "{err}");

    // A sweep's labels name its groups.
    let m = manifest(dir.path(), MANIFEST);
    let out = dir.path().join("out");
    stderr_of(&["sweep", &m, "--out", out.to_str().unwrap()]);
    let text = ok(&["compare", out.to_str().unwrap()]);
    assert!(text.contains("planar-point/rrt-expand[big]"), "{text}");
}

#[test]
fn ompl_benchmark_export_writes_one_experiment_per_problem_and_names_bad_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = |f: &str| dir.path().join(f).to_str().unwrap().to_string();
    let [a, b, c] = [
        ("planar-point", "basic-prm"),
        ("planar-point", "rrt-expand"),
        ("planar-box", "basic-prm"),
    ]
    .map(|(problem, planner)| {
        let log = super::record(dir.path(), problem, planner, 40, &[]);
        log.to_str().unwrap().to_string()
    });
    succeeds(&["export", "ompl-benchmark", &a, &b, "-o", &d("one.log")]);
    let one = std::fs::read_to_string(d("one.log")).unwrap();
    assert!(one.starts_with("planscope version "), "{one}");
    assert!(
        one.contains("\nExperiment planar-point\n") && one.contains("\n2 planners\n"),
        "{one}"
    );
    assert_eq!(one.matches("\n1 runs\n").count(), 2, "{one}");
    succeeds(&["export", "ompl-benchmark", &a, &c, "-o", &d("r.log")]);
    for p in ["planar-point", "planar-box"] {
        let t = std::fs::read_to_string(d(&format!("r.{p}.log"))).unwrap();
        assert!(t.contains(&format!("\nExperiment {p}\n")), "{t}");
    }
    fails(
        &[
            "export",
            "ompl-benchmark",
            &d("none.mcap"),
            "-o",
            &d("x.log"),
        ],
        &["none.mcap"],
    );
    std::fs::write(d("junk.mcap"), b"junk").unwrap();
    fails(
        &[
            "export",
            "ompl-benchmark",
            &d("junk.mcap"),
            "-o",
            &d("x.log"),
        ],
        &["junk.mcap"],
    );
}

#[test]
fn foxglove_export_writes_a_view_and_names_bad_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = |f: &str| dir.path().join(f).to_str().unwrap().to_string();
    let log = super::record(dir.path(), "planar-box", "rrt-connect", 60, &[]);
    let t = log.to_str().unwrap();
    let o = succeeds(&["export", "foxglove", t, "-o", &d("view.mcap")]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("wrote"));
    let bytes = std::fs::read(d("view.mcap")).unwrap();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"), "not an MCAP");
    assert!(!dir.path().join("view.mcap.partial").exists());
    fails(
        &["export", "foxglove", &d("none.mcap"), "-o", &d("v.mcap")],
        &["none.mcap"],
    );
    std::fs::write(d("junk.mcap"), b"junk").unwrap();
    fails(
        &["export", "foxglove", &d("junk.mcap"), "-o", &d("v.mcap")],
        &["junk.mcap"],
    );
    assert!(!dir.path().join("v.mcap").exists());
}
