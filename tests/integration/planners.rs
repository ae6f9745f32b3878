//! Every planner on a planar problem and on rigid-windows: the log's graph is consistent.

use super::record;
use planscope_schemas::{topics, Encoding, Event, NodeAdded, RunEnd};
use std::collections::BTreeMap;
use std::path::Path;

/// Every registered planner that plans on its own (adaptive-prm needs the live analysis, tested
/// in switch.rs): the list comes from the registry, so a new planner is tested here at once.
fn all() -> impl Iterator<Item = &'static str> {
    planscope_recorder::planners::PLANNERS
        .iter()
        .filter(|p| !p.uses_live)
        .map(|p| p.name)
}

struct Log {
    nodes: Vec<NodeAdded>,
    edges: Vec<(u64, u64)>,
    counts: BTreeMap<String, u64>,
    end: RunEnd,
    solved: bool,
}

fn read(path: &Path) -> Log {
    let bytes = std::fs::read(path).unwrap();
    let mut log = Log { nodes: vec![], edges: vec![], counts: BTreeMap::new(), end: serde_json::from_str(r#"{"stop_reason":"nodes","counts":{"iterations":0,"samples":0,"nodes":0,"edges":0,"edges_added":0,"growth":0,"queries":0,"checks":0},"time":{"sampling_ns":null,"connection_ns":null,"neighbour_ns":null,"total_ns":null}}"#).unwrap(), solved: false };
    let mut sample_checks = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let t = m.channel.topic.as_str();
        *log.counts.entry(t.to_string()).or_default() += 1;
        if t == topics::RUN_END {
            log.end = serde_json::from_slice(&m.data).unwrap();
            continue;
        }
        let enc = Encoding::parse(&m.channel.message_encoding).expect("json or protobuf");
        match Event::decode(t, enc, &m.data) {
            Some(Ok(Event::Node(n))) => log.nodes.push(n),
            Some(Ok(Event::Edge(e))) => {
                sample_checks += e.checks;
                if e.added {
                    log.edges
                        .push((e.from, e.to.expect("added edges name both nodes")));
                }
            }
            Some(Ok(Event::Sample(s))) => sample_checks += s.checks,
            // A lazy planner's later check (contract 2.4): an invalid edge leaves the graph.
            Some(Ok(Event::EdgeChecked(c))) => {
                sample_checks += c.checks;
                if !c.valid {
                    log.edges
                        .retain(|&e| e != (c.from, c.to) && e != (c.to, c.from));
                }
            }
            Some(Ok(Event::Query(q))) => log.solved |= q.solved && q.name == "start-goal",
            _ => {}
        }
    }
    assert_eq!(
        sample_checks, log.end.counts.checks,
        "checks in messages vs RunEnd"
    );
    log
}

fn check(problem: &str, planner: &str, nodes: u64) -> Log {
    let dir = tempfile::tempdir().unwrap();
    let path = record(
        dir.path(),
        problem,
        planner,
        nodes,
        &["--clock", "logical", "--iterations", "3000"],
    );
    let log = read(&path);
    let n = log.nodes.len() as u64;
    // A run stopped on its node count has exactly that many nodes, whatever the planner adds
    // in one iteration (RPP's random walks used to overshoot).
    if log.end.stop_reason == planscope_schemas::StopReason::Nodes {
        assert_eq!(n, nodes, "{planner} on {problem}: --nodes {nodes}");
    }
    // The analyzer, defaults (regions included), agrees with a direct read of the log.
    let report = planscope_analyzer::replay::analyze(&path, &Default::default()).unwrap();
    let s = &report.summary;
    assert_eq!(s.nodes, n, "{planner}");
    assert_eq!(s.edges, log.edges.len() as u64, "{planner}");
    let classified: u64 = s.classes.values().map(|c| c.count).sum();
    assert_eq!(classified, n, "{planner}: every node classified");
    let mut uf: Vec<u64> = (0..n).collect();
    fn root(uf: &mut [u64], mut x: u64) -> u64 {
        while uf[x as usize] != x {
            x = uf[x as usize];
        }
        x
    }
    for (a, b) in &log.edges {
        let (ra, rb) = (root(&mut uf, *a), root(&mut uf, *b));
        uf[ra as usize] = rb;
    }
    let comps = (0..n).filter(|&x| root(&mut uf, x) == x).count() as u64;
    assert_eq!(s.components, comps, "{planner}: components");
    let last = report.bins.last().unwrap().bin;
    let grouped: u64 = report
        .regions
        .iter()
        .filter(|r| r.bin == last && r.family == "visibility")
        .map(|r| r.nodes)
        .sum();
    assert_eq!(grouped, n, "{planner}: every node in one visibility group");
    assert!(n > 1, "{planner} on {problem}: {n} nodes");
    for (i, node) in log.nodes.iter().enumerate() {
        assert_eq!(node.node, i as u64, "node ids are dense and in order");
    }
    for (a, b) in &log.edges {
        assert!(*a < n && *b < n && a != b, "{planner}: edge {a}-{b}");
    }
    let c = &log.end.counts;
    let count = |t: &str| log.counts.get(t).copied().unwrap_or(0);
    assert_eq!(c.nodes, count(topics::NODES));
    assert_eq!(c.samples, count(topics::SAMPLES));
    assert_eq!(c.edges, count(topics::EDGES));
    assert_eq!(c.edges_added, log.edges.len() as u64);
    assert_eq!(c.growth, count(topics::GROWTH));
    assert_eq!(c.queries, count(topics::QUERIES));
    if planner.starts_with("rrt") || planner == "est" || planner == "rpp" {
        // A forest: every non-root has an earlier parent in the same tree, and the tree edges
        // are exactly the parent links (plus at most one merge edge for RRT-Connect).
        let mut parent_edges = 0;
        for nd in &log.nodes {
            assert!(nd.tree.is_some(), "{planner}: tree node without tree");
            if let Some(p) = nd.parent {
                assert!(p < nd.node);
                assert_eq!(
                    log.nodes[p as usize].tree, nd.tree,
                    "{planner}: parent in another tree"
                );
                assert!(
                    log.edges.contains(&(p, nd.node)),
                    "{planner}: parent link {p}-{} not an added edge",
                    nd.node
                );
                parent_edges += 1;
            }
        }
        let extra = log.edges.len() - parent_edges;
        assert!(
            extra <= (planner == "rrt-connect") as usize,
            "{planner}: {extra} non-tree edges"
        );
    }
    log
}

#[test]
fn every_planner_on_a_planar_problem() {
    assert_eq!(
        all().count(),
        11,
        "the registry lost or gained a planner: update the docs"
    );
    for p in all() {
        check("planar-box", p, 80);
    }
}

#[test]
fn every_planner_on_rigid_windows() {
    for p in all() {
        check("rigid-windows", p, 60);
    }
}

#[test]
fn basic_prm_solves_rigid_windows() {
    let log = check("rigid-windows", "basic-prm", 200);
    assert!(log.solved);
}

#[test]
fn visibility_prm_ends_by_its_own_rule_and_every_run_has_an_iteration_cap() {
    let dir = tempfile::tempdir().unwrap();
    // Keeps few nodes on rigid-windows: 300 is never reached, M failures end the run.
    let log = super::record(
        dir.path(),
        "rigid-windows",
        "visibility-prm",
        300,
        &["--set", "max_failures=200"],
    );
    let r = planscope_analyzer::replay::analyze(&log, &Default::default()).unwrap();
    let end = r.summary.run_end.unwrap();
    assert_eq!(end.stop_reason, planscope_schemas::StopReason::Planner);
    assert!(r.summary.nodes < 300, "{}", r.summary.nodes);
    let listing = super::ok(&["planners"]);
    assert!(listing.contains("max_failures"), "{listing}");
    assert!(listing.contains("so no run goes on forever"), "{listing}");

    use planscope_recorder::planners::{RunConfig, ITERATIONS_PER_NODE, MIN_ITERATION_CAP};
    let cap = |nodes, iterations| {
        RunConfig {
            max_nodes: nodes,
            max_iterations: iterations,
            ..RunConfig::default()
        }
        .iteration_cap()
    };
    assert_eq!(cap(None, None), MIN_ITERATION_CAP);
    assert_eq!(cap(Some(10_000), None), 10_000 * ITERATIONS_PER_NODE);
    assert_eq!(cap(Some(10_000), Some(5)), 5);
}

/// Coordinate `axis` of every node of a run of `planner` on `problem`.
fn coordinate(
    problem: &str,
    planner: &str,
    nodes: u64,
    extra: &[&str],
    axis: usize,
) -> impl Iterator<Item = f64> {
    let dir = tempfile::tempdir().unwrap();
    let log = read(&record(dir.path(), problem, planner, nodes, extra));
    log.nodes.into_iter().map(move |n| n.config[axis])
}

/// RPP on rigid-maze-rod descends the workspace NF1 (the problem's `[planner.rpp] nf1 = 80`)
/// through the tunnels to the free area below; with the distance to the goal as its potential
/// (`nf1=0`) it stays above y = 2, in the false minimum of the first room (the rod cannot turn
/// in the tunnels, so it cannot escape it by random walks).
#[test]
fn rpp_descends_the_maze_on_nf1_but_not_on_the_distance_to_the_goal() {
    let lowest = |extra: &[&str]| {
        coordinate("rigid-maze-rod", "rpp", 6000, extra, 1).fold(f64::INFINITY, f64::min)
    };
    let block_bottom = -11.67;
    let nf1 = lowest(&[]);
    assert!(nf1 < block_bottom, "NF1: lowest y {nf1}");
    let distance = lowest(&["--set", "nf1=0"]);
    assert!(distance > 1.9, "distance: lowest y {distance}");
}

/// EST on rigid-walls with Hsu's density counted in the workspace (`density=1`) passes the
/// second wall (z = 2.6) within 1200 nodes; with the seed's k = 5 in the C-space metric (the
/// default) it does not pass the first (z = -1.2).
#[test]
fn est_counts_its_density_in_the_workspace_and_passes_the_walls() {
    let highest = |extra: &[&str]| {
        coordinate("rigid-walls", "est", 1200, extra, 2).fold(f64::NEG_INFINITY, f64::max)
    };
    let workspace = highest(&["--seed", "2", "--set", "density=1"]);
    assert!(workspace > 2.7, "density 1: highest z {workspace}");
    let metric = highest(&["--seed", "2"]);
    assert!(metric < -1.3, "density 0: highest z {metric}");
}
