//! The qualitative findings at the end of the seed's chapter VIII, checked on small runs of the
//! rebuilt problems (EXPERIMENTS.md has the full-size runs).

use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use planscope_analyzer::report::Report;
use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::record::{Feedback, Recorder};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, Event, RunEnd};

/// Analyzes a `nodes`-node run of `planner` on `problem` with `sets`.
fn run(problem: &str, planner: &str, seed: u64, nodes: u64, sets: &[&str]) -> Report {
    let (_dir, path) = record(problem, planner, seed, nodes);
    analyze_log(&path, sets)
}

fn analyze_log(path: &std::path::Path, sets: &[&str]) -> Report {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    analyze(path, &Config::load(None, &sets).unwrap()).unwrap()
}

/// Records a `nodes`-node run of `planner` on `problem` (the folder holds the log).
fn record(
    problem: &str,
    planner: &str,
    seed: u64,
    nodes: u64,
) -> (tempfile::TempDir, std::path::PathBuf) {
    let p = Problem::open(problem).unwrap();
    let info = planners::planner(planner).unwrap();
    let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
    let cfg = RunConfig {
        seed,
        max_nodes: Some(nodes),
        ..RunConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    session::record(&p, info, &params, &cfg, Clock::Logical, Some(&path)).unwrap();
    (dir, path)
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn rrt_expand_covers_faster_than_est_and_rrt_connect_than_rpp() {
    // VIII.C.3, Fig 42a: coverage rate (coverage regions / growth sites) on rigid-walls; p does
    // not enter it. Each planner's radius is 1.15 x its own step, as in the seed, except for
    // RRT-Expand against EST: EST's step (q = 0.04) is smaller than RRT-Expand's (0.06), and a
    // smaller radius counts more regions per site, so the two are compared at RRT-Expand's
    // radius (at their own radii EST's rate is the higher, EXPERIMENTS.md).
    let p0 = "node.expansion_probability=0";
    let (mut expand, mut est, mut connect, mut rpp) = (0.0, 0.0, 0.0, 0.0);
    for s in 1..=3 {
        let e = run("rigid-walls", "rrt-expand", s, 600, &[p0])
            .summary
            .regions
            .unwrap();
        expand += e.coverage_rate;
        let radius = format!("regions.coverage_radius={}", e.coverage_radius.unwrap());
        let (_dir, log) = record("rigid-walls", "est", s, 600);
        est += analyze_log(&log, &[p0, &radius])
            .summary
            .regions
            .unwrap()
            .coverage_rate;
        let rate = |planner| {
            run("rigid-walls", planner, s, 600, &[p0])
                .summary
                .regions
                .unwrap()
                .coverage_rate
        };
        connect += rate("rrt-connect");
        rpp += rate("rpp");
    }
    assert!(expand > 1.5 * est, "RRT-Expand {expand} vs EST {est}");
    assert!(connect > rpp, "RRT-Connect {connect} vs RPP {rpp}");
}

#[test]
fn obprm_makes_more_cc_expand_nodes_than_basic_prm() {
    // VIII.A, Figs 23-24: on rigid-maze OBPRM has the highest cc-expand share, Basic-PRM the
    // lowest; VIII.D, Figs 44-45: on rigid-maze and rigid-hook "Basic-PRM produces mostly
    // cc-oversample nodes. In contrast, OBPRM produces many cc-expand nodes".
    for problem in ["rigid-maze", "rigid-hook"] {
        let share = |planner: &str| {
            mean((1..=2).map(|s| {
                let r = run(problem, planner, s, 400, &["regions.enabled=false"]);
                r.summary.classes["cc-expand"].proportion
            }))
        };
        let (obprm, basic) = (share("obprm"), share("basic-prm"));
        assert!(
            obprm > basic,
            "{problem}: OBPRM {obprm} vs Basic-PRM {basic}"
        );
    }
}

/// Records the node count at which an added edge first crosses the rigid-windows wall (z = 0)
/// inside each window.
#[derive(Default)]
struct Crossings {
    nodes: Vec<Vec<f64>>,
    first: [Option<usize>; 4],
}

const WINDOWS: [(f64, f64); 4] = [(-7.25, 1.5), (-3.875, 1.75), (-0.75, 2.5), (3.25, 3.5)];

impl Feedback for &mut Crossings {}

impl Recorder for &mut Crossings {
    fn record(&mut self, event: Event) {
        match event {
            Event::Node(n) => self.nodes.push(n.config),
            Event::Edge(e) if e.added => {
                let (a, b) = (
                    &self.nodes[e.from as usize],
                    &self.nodes[e.to.unwrap() as usize],
                );
                if (a[2] < 0.0) == (b[2] < 0.0) {
                    return;
                }
                let t = a[2] / (a[2] - b[2]);
                let x = a[0] + t * (b[0] - a[0]);
                for (w, (c, width)) in WINDOWS.iter().enumerate() {
                    if (x - c).abs() < width / 2.0 && self.first[w].is_none() {
                        self.first[w] = Some(self.nodes.len());
                    }
                }
            }
            _ => {}
        }
    }
    fn end(&mut self, _: &RunEnd) {}
}

#[test]
fn the_narrowest_window_is_modelled_last() {
    // VI.A, Table III: Basic-PRM on rigid-windows models the 1.5 window last.
    let p = Problem::open("rigid-windows").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
    let mut last = 0;
    let seeds = 6;
    for seed in 1..=seeds {
        let cfg = RunConfig {
            seed,
            max_nodes: Some(300),
            ..RunConfig::default()
        };
        let mut c = Crossings::default();
        session::run(info, &params, &p, &cfg, &mut c).unwrap();
        let at: Vec<usize> = c.first.iter().map(|f| f.unwrap_or(usize::MAX)).collect();
        last += (at[0] == *at.iter().max().unwrap()) as u32;
    }
    assert!(
        last * 2 > seeds as u32,
        "the 1.5 window was modelled last in only {last} of {seeds} runs"
    );
}
