//! End-to-end tests of the `planscope` binary.

mod analysis;
mod bad_input;
mod crash;
mod decay;
mod experiments;
mod forged;
mod live;
mod manifests;
mod outputs;
mod planners;
mod resume;
mod switch;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_planscope"))
}

/// `planscope record` of Basic-PRM on rigid-maze (stop rule, output and the rest are the
/// caller's).
pub fn maze_prm() -> std::process::Command {
    let mut c = bin();
    c.args([
        "record",
        "--problem",
        "rigid-maze",
        "--planner",
        "basic-prm",
    ]);
    c
}

pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("planscope runs")
}

/// Runs and expects success.
pub fn succeeds(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs, expects success, returns stdout.
pub fn ok(args: &[&str]) -> String {
    String::from_utf8_lossy(&succeeds(args).stdout).into_owned()
}

/// Runs and expects failure with a one-line message containing every `want`, and no panic.
pub fn fails(args: &[&str], want: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: wanted '{w}' in: {err}");
    }
    err
}

/// `record --problem planar-point --planner basic-prm` followed by `extra`, as arguments.
pub fn prm_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "record",
        "--problem",
        "planar-point",
        "--planner",
        "basic-prm",
    ];
    args.extend_from_slice(extra);
    args
}

pub fn record(dir: &Path, problem: &str, planner: &str, nodes: u64, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!("{problem}-{planner}.mcap"));
    let n = nodes.to_string();
    let mut args = vec![
        "record",
        "--problem",
        problem,
        "--planner",
        planner,
        "--nodes",
        &n,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&args);
    out
}

#[test]
fn demo_records_and_analyzes() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(&["demo", "--out", dir.path().to_str().unwrap()]);
    assert!(out.contains("nodes 300"), "{out}");
    for f in ["bins.csv", "nodes.csv", "regions.csv", "summary.json"] {
        assert!(dir.path().join("analysis").join(f).exists(), "{f}");
    }
    // Its figures too, and it says where.
    for f in ["node_types.png", "diameters.png", "roadmap.png"] {
        assert!(dir.path().join("analysis/plots").join(f).exists(), "{f}");
    }
    assert!(out.contains("figures:  "), "{out}");
}

#[test]
fn record_info_analyze() {
    let dir = tempfile::tempdir().unwrap();
    let log = record(dir.path(), "planar-point", "basic-prm", 60, &[]);
    let info = ok(&["info", log.to_str().unwrap()]);
    assert!(
        info.contains("basic-prm")
            && info.contains("planar-point")
            && info.contains("truncated:  no"),
        "{info}"
    );
    assert!(info.contains("/nodes       60"), "{info}");
    assert!(info.contains("problem/planar-point.toml"), "{info}");
    let out = dir.path().join("a");
    let text = ok(&[
        "analyze",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(text.contains("nodes 60"), "{text}");
    let csv = std::fs::read_to_string(out.join("bins.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["nodes"], 60);
    let nodes = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
    assert_eq!(nodes.lines().count(), 1 + 60, "{nodes}");
    assert_eq!(json["log_sha256"].as_str().unwrap().len(), 64);
    // Same log analyzed twice: identical files.
    let out2 = dir.path().join("b");
    ok(&[
        "analyze",
        log.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    for f in ["bins.csv", "nodes.csv", "summary.json"] {
        let a = std::fs::read_to_string(out.join(f)).unwrap();
        let b = std::fs::read_to_string(out2.join(f))
            .unwrap()
            .replace("/b", "/a");
        assert_eq!(a, b, "{f}");
    }
}

#[test]
fn logical_clock_gives_byte_identical_logs() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    for i in 0..2 {
        let out = dir.path().join(format!("{i}.mcap"));
        ok(&[
            "record",
            "--problem",
            "planar-box",
            "--planner",
            "rrt-connect",
            "--nodes",
            "200",
            "--clock",
            "logical",
            "--seed",
            "7",
            "-o",
            out.to_str().unwrap(),
        ]);
        bytes.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(bytes[0], bytes[1]);
    let other = dir.path().join("other.mcap");
    ok(&[
        "record",
        "--problem",
        "planar-box",
        "--planner",
        "rrt-connect",
        "--nodes",
        "200",
        "--clock",
        "logical",
        "--seed",
        "8",
        "-o",
        other.to_str().unwrap(),
    ]);
    assert_ne!(
        std::fs::read(&other).unwrap(),
        bytes[0],
        "the seed changes the run"
    );
}

#[test]
fn no_record_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mcap");
    ok(&[
        "record",
        "--problem",
        "planar-point",
        "--planner",
        "basic-prm",
        "--nodes",
        "30",
        "--no-record",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!out.exists());
}

#[test]
fn check_states_and_segments() {
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("s.txt");
    std::fs::write(&states, "1 1\n4 1\n9 9\n").unwrap();
    let o = run(&[
        "check",
        "--problem",
        "planar-point",
        "--states",
        states.to_str().unwrap(),
        "--segments",
        "--format",
        "csv",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        out,
        "index,valid,segment_valid,link,obstacle,depth\n0,true,true,,,\n1,true,false,,,\n2,true,,,,\n"
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "a blocked segment fails the check"
    );
    // An empty states file (comments only) is an error, not a pass (issue 29, case 19).
    std::fs::write(&states, "# nothing\n\n").unwrap();
    fails(
        &[
            "check",
            "--problem",
            "planar-point",
            "--states",
            states.to_str().unwrap(),
        ],
        &["s.txt", "no states"],
    );
    std::fs::write(&states, "1 1\n4 1\n").unwrap();
    let out = ok(&[
        "check",
        "--problem",
        "planar-point",
        "--states",
        states.to_str().unwrap(),
        "--segments",
    ]);
    assert!(
        out.contains("state 0: valid  motion to next: valid"),
        "{out}"
    );
    std::fs::write(&states, "5 3\n").unwrap();
    let o = run(&[
        "check",
        "--problem",
        "planar-point",
        "--states",
        states.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    let row: Vec<&str> = out.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&row[..3], ["0", "false", "0"], "{out}");
    assert!(row[3].starts_with("obstacles["), "{out}");
    assert!(row[4].parse::<f64>().unwrap() > 0.0, "{out}");
    assert_eq!(o.status.code(), Some(1));
}

/// The hooks ship a solution each (`problems/NAME.path`, issue 31): `check --segments` passes
/// every state and motion, the path joins the problem's start to its goal, and the same states
/// without their turns (each at the start's orientation and joints) do not pass.
#[test]
fn bundled_hook_paths_solve_their_problems() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    for name in ["rigid-hook", "serial-hook-5"] {
        let path = root.join(format!("{name}.path"));
        let o = run(&[
            "check",
            "--problem",
            name,
            "--states",
            path.to_str().unwrap(),
            "--segments",
            "--format",
            "csv",
        ]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{name}: {out}");
        let rows: Vec<&str> = out.lines().skip(1).collect();
        assert!(rows.len() >= 4, "{name}: {out}");
        assert!(
            rows.iter()
                .all(|r| r.starts_with(|c: char| c.is_ascii_digit()) && r.contains(",true,")),
            "{out}"
        );
        let states: Vec<Vec<f64>> = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect();
        let p = planscope_problems::Problem::open(name).unwrap();
        let near = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        assert!(
            near(&states[0], p.start.as_ref().unwrap()),
            "{name} starts at its start"
        );
        assert!(
            near(states.last().unwrap(), p.goal.as_ref().unwrap()),
            "{name} ends at its goal"
        );
        let stiff: String = states
            .iter()
            .map(|s| {
                let mut s = s.clone();
                s[3..].copy_from_slice(&p.start.as_ref().unwrap()[3..]);
                s.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("stiff.path");
        std::fs::write(&f, stiff).unwrap();
        let o = run(&[
            "check",
            "--problem",
            name,
            "--states",
            f.to_str().unwrap(),
            "--segments",
        ]);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{name}: the path without turning passes"
        );
    }
}

/// `check` says what an invalid state touches and how deep, the clearance of valid ones with
/// `--distance`, accepts shallow contacts with `--tolerance`, and reports a start in collision
/// instead of refusing the problem.
#[test]
fn check_explains() {
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("s.txt");
    let args = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["check", "--problem", "planar-point", "--states"]
            .map(String::from)
            .into();
        v.push(states.to_str().unwrap().into());
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run_with = |extra: &[&str]| {
        let a = args(extra);
        run(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    std::fs::write(&states, "1 1\n5 3\n").unwrap();
    let o = run_with(&["--distance"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("state 0: valid  clearance "), "{out}");
    assert!(
        out.contains("state 1: INVALID (link 0 touches obstacles["),
        "{out}"
    );
    let depth: f64 = out
        .split("penetration ")
        .nth(1)
        .and_then(|s| s.split([')', ';']).next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no depth in {out}"));
    assert!(depth > 0.0, "{out}");
    let clearance: f64 = out
        .split("clearance ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!(clearance > 0.0, "{out}");
    // Contacts no deeper than the tolerance pass; a smaller tolerance does not.
    let big = format!("{}", depth * 1.01);
    let o = run_with(&["--tolerance", &big]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("valid within tolerance"));
    let small = format!("{}", depth * 0.99);
    assert_eq!(run_with(&["--tolerance", &small]).status.code(), Some(1));
    for bad in ["-1", "nan", "x"] {
        let o = run_with(&["--tolerance", bad]);
        assert_eq!(o.status.code(), Some(2), "--tolerance {bad}");
    }
    // A problem whose start is in collision is still checked, with a warning.
    let toml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/planar-point.toml"),
    )
    .unwrap();
    let start = toml
        .lines()
        .find(|l| l.trim_start().starts_with("start"))
        .expect("planar-point.toml has a start");
    let bad = toml.replace(start, "start = [5.0, 3.0]");
    let problem = dir.path().join("bad-start.toml");
    std::fs::write(&problem, bad).unwrap();
    let o = run(&[
        "check",
        "--problem",
        problem.to_str().unwrap(),
        "--states",
        states.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("start is in collision (checking the states anyway)"),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("state 0: valid"));
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn check_ompl_path_files() {
    let Some(d) = planscope_problems::problem::ompl_resources_or_skip(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        "check_ompl_path_files",
    ) else {
        return;
    };
    let d = d.join("3D");
    let out = ok(&[
        "check",
        "--problem",
        d.join("Easy.cfg").to_str().unwrap(),
        "--states",
        d.join("Easy.path").to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(
        out.lines()
            .skip(1)
            .all(|l| l.split(',').nth(1) == Some("true")),
        "{out}"
    );
}

#[test]
fn the_sample_log_is_what_its_command_records() {
    // The command docs/manual.md gives beside it, to a scratch file: byte for byte the same.
    let dir = tempfile::tempdir().unwrap();
    let fresh = dir.path().join("sample.mcap");
    ok(&[
        "record",
        "--problem",
        "rigid-windows",
        "--planner",
        "basic-prm",
        "--nodes",
        "200",
        "--seed",
        "1",
        "--clock",
        "logical",
        "-o",
        fresh.to_str().unwrap(),
    ]);
    let manual =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/manual.md"))
            .unwrap();
    assert!(manual.contains("`planscope record --problem rigid-windows --planner basic-prm --nodes 200 --seed 1 --clock logical -o samples/rigid-windows-basic-prm.mcap`"));
    let committed =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/rigid-windows-basic-prm.mcap");
    assert!(
        std::fs::read(&fresh).unwrap() == std::fs::read(&committed).unwrap(),
        "samples/rigid-windows-basic-prm.mcap is stale: regenerate it with the command in docs/manual.md"
    );
}

#[test]
fn progress_off_a_terminal_is_a_plain_line_every_few_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let run = |every: Option<&str>, name: &str| {
        let mut c = maze_prm();
        c.args(["--nodes", "1500", "-o"]).arg(dir.path().join(name));
        if let Some(e) = every {
            c.env("PLANSCOPE_PROGRESS_EVERY", e);
        }
        let o = c.output().unwrap();
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    // A run shorter than the default 10 s prints no progress; lines every 50 ms do show, in
    // words (no bar, no spinner), each naming the count reached.
    let quiet = run(None, "a.mcap");
    assert!(!quiet.contains("record: "), "{quiet}");
    let err = run(Some("0.05"), "b.mcap");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("record: ")).collect();
    assert!(!lines.is_empty(), "{err}");
    for l in &lines {
        assert!(l.contains(" of 1500 nodes after "), "{l}");
        assert!(l.is_ascii(), "{l}");
    }
    // The analysis of that log, whatever its size, the same way.
    let o = bin()
        .args(["analyze"])
        .arg(dir.path().join("b.mcap"))
        .env("PLANSCOPE_PROGRESS_EVERY", "0.01")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.lines()
            .any(|l| l.starts_with("analyze ") && l.contains(" read after ")),
        "{err}"
    );
}

#[test]
fn lists() {
    let p = ok(&["problems"]);
    for n in ["rigid-windows", "rigid-maze", "serial-spring-98"] {
        assert!(p.contains(n), "{p}");
    }
    // Each problem says what it is, under its row.
    assert!(p.contains("\n    98-link chain (103 DOF)"), "{p}");
    assert!(p.contains("\n    Translating unit cube"), "{p}");
    let p = ok(&["planners"]);
    for n in planscope_recorder::planners::PLANNERS
        .iter()
        .map(|p| p.name)
    {
        assert!(p.contains(&format!("{n}:")), "{p}");
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_planning_and_finishes_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("interrupted.mcap");
    let mut child = bin()
        .args([
            "record",
            "--problem",
            "planar-point",
            "--planner",
            "basic-prm",
        ])
        .args(["--nodes", "100000000", "-o"])
        .arg(&log)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the header and first chunk are on disk).
    let t = std::time::Instant::now();
    while std::fs::metadata(&log).map(|m| m.len()).unwrap_or(0) < 1000 {
        assert!(t.elapsed().as_secs() < 60, "the recorder wrote nothing");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    // The log is complete (summary and footer written) and says why it stopped.
    let j: serde_json::Value = serde_json::from_str(&ok(&[
        "analyze",
        log.to_str().unwrap(),
        "--format",
        "json",
        "--set",
        "regions.enabled=false",
    ]))
    .unwrap();
    assert_eq!(j["truncated"], false);
    assert_eq!(j["run_end"]["stop_reason"], "interrupted");
    assert!(j["nodes"].as_u64().unwrap() > 0);
}
