//! `global.diameter_weight = "steps"`: the text's edge weights (II.B.1), an edge's local-planner
//! steps, taken as its logged collision checks plus one. The analysis' exact diameters equal an
//! all-pairs search written here from the log's own `/nodes` and `/edges` messages.

use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use std::collections::{BTreeMap, BinaryHeap};
use std::path::Path;

/// Node ids and added edges (from, to, steps) as the log records them.
fn graph(log: &Path) -> (Vec<u64>, Vec<(u64, u64, f64)>) {
    let bytes = std::fs::read(log).unwrap();
    let (mut nodes, mut edges) = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/nodes" => nodes.push(v["node"].as_u64().unwrap()),
            "/edges" if v["added"] == true => edges.push((
                v["from"].as_u64().unwrap(),
                v["to"].as_u64().unwrap(),
                v["checks"].as_u64().unwrap() as f64 + 1.0,
            )),
            _ => {}
        }
    }
    (nodes, edges)
}

/// Per component (by its smallest node id): its node count and its exact weighted diameter,
/// from Dijkstra at every node.
fn diameters(nodes: &[u64], edges: &[(u64, u64, f64)]) -> BTreeMap<u64, (usize, f64)> {
    let mut adj: BTreeMap<u64, Vec<(u64, f64)>> = nodes.iter().map(|&n| (n, vec![])).collect();
    for &(a, b, w) in edges {
        adj.get_mut(&a).unwrap().push((b, w));
        adj.get_mut(&b).unwrap().push((a, w));
    }
    let mut out: BTreeMap<u64, (usize, f64)> = BTreeMap::new();
    for &s in nodes {
        let mut dist: BTreeMap<u64, f64> = BTreeMap::new();
        let mut heap = BinaryHeap::new();
        heap.push((std::cmp::Reverse(0u64), s));
        // Weights are whole numbers of steps: exact in integer keys.
        while let Some((std::cmp::Reverse(d), u)) = heap.pop() {
            if dist.contains_key(&u) {
                continue;
            }
            dist.insert(u, d as f64);
            for &(v, w) in &adj[&u] {
                if !dist.contains_key(&v) {
                    heap.push((std::cmp::Reverse(d + w as u64), v));
                }
            }
        }
        let root = *dist.keys().next().unwrap();
        let ecc = dist.values().cloned().fold(0.0, f64::max);
        let e = out.entry(root).or_insert((dist.len(), 0.0));
        e.1 = e.1.max(ecc);
    }
    out
}

#[test]
fn steps_diameters_equal_an_all_pairs_search_over_the_logged_checks() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../schemas/golden/2.3");
    for name in ["rigid-windows-basic-prm", "planar-box-rrt-connect"] {
        let log = golden.join(format!("{name}.mcap"));
        let sets = [
            "global.diameter_weight=steps".to_string(),
            "global.diameter=exact".to_string(),
        ];
        let cfg = Config::load(None, &sets).unwrap();
        let report = analyze(&log, &cfg).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        report.write(tmp.path()).unwrap();
        let bins = std::fs::read_to_string(tmp.path().join("bins.csv")).unwrap();
        let head: Vec<&str> = bins.lines().next().unwrap().split(',').collect();
        let last: Vec<&str> = bins.lines().last().unwrap().split(',').collect();
        let col = |c: &str| -> f64 {
            last[head.iter().position(|h| *h == c).unwrap()]
                .parse()
                .unwrap()
        };
        let (nodes, edges) = graph(&log);
        assert_eq!(col("nodes") as usize, nodes.len(), "{name}");
        let d = diameters(&nodes, &edges);
        // The largest component: most nodes, ties to the smaller smallest id.
        let (_, &(_, max)) = d
            .iter()
            .max_by(|a, b| a.1 .0.cmp(&b.1 .0).then(b.0.cmp(a.0)))
            .unwrap();
        let sum: f64 = d.values().map(|c| c.1).sum();
        assert_eq!(col("max_diameter"), max, "{name}");
        assert_eq!(col("sum_diameter"), sum, "{name}");
        // Steps are not lengths: the same log weighted by length gives other diameters.
        let by_length = Config::load(
            None,
            &[
                "global.diameter=exact".to_string(),
                "global.diameter_weight=length".to_string(),
            ],
        )
        .unwrap();
        let r2 = analyze(&log, &by_length).unwrap();
        let tmp2 = tempfile::tempdir().unwrap();
        r2.write(tmp2.path()).unwrap();
        let bins2 = std::fs::read_to_string(tmp2.path().join("bins.csv")).unwrap();
        assert_ne!(bins2.lines().last(), bins.lines().last(), "{name}");
        assert!(max >= 2.0, "{name}: {max}");
    }
}
