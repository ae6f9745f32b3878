//! Hand-built logs with known answers: the node classes of the seed's Figure 10, E(v) with and
//! without offline tests, the V_g example of Figure 15, bins and diameters, and the error for
//! p > 0 without the problem attached.

mod common;

use common::{edge, log, node, run};
use planscope_analyzer::config::Config;
use planscope_analyzer::metrics::node_class::NodeClass;
use planscope_analyzer::replay::analyze;
use planscope_analyzer::report::Report;
use planscope_recorder::Problem;
use planscope_schemas::Event;

fn class(r: &Report, n: usize) -> (NodeClass, f64) {
    (r.nodes[n].class.unwrap(), r.nodes[n].expansion)
}

/// Figure 10(a): node 0 with neighbours 1 and 2, and node 3 alone.
fn base() -> Vec<Event> {
    vec![
        node(0, [2.0, 2.0]),
        node(1, [2.0, 3.0]),
        edge(1, 0, true),
        node(2, [3.0, 2.0]),
        edge(2, 0, true),
        edge(2, 1, false),
        node(3, [8.0, 8.0]),
    ]
}

#[test]
fn figure_10_classes() {
    // (b) a new node that connects to nothing: cc-create.
    let mut ev = base();
    ev.extend([node(4, [8.0, 2.0]), edge(4, 0, false)]);
    let r = run(ev, &[]);
    assert_eq!(class(&r, 0).0, NodeClass::Create);
    assert_eq!(class(&r, 3).0, NodeClass::Create);
    assert_eq!(class(&r, 4).0, NodeClass::Create);
    assert_eq!(r.summary.components, 3);

    // (c) joins two components: cc-merge.
    let mut ev = base();
    ev.extend([node(4, [3.0, 3.0]), edge(4, 0, true), edge(4, 3, true)]);
    let r = run(ev, &[]);
    assert_eq!(class(&r, 4).0, NodeClass::Merge);
    assert_eq!(r.summary.components, 1);

    // (d) connects to 0 and to none of 0's neighbours: E = 1, cc-expand.
    let mut ev = base();
    ev.extend([
        node(4, [1.0, 1.0]),
        edge(4, 0, true),
        edge(4, 1, false),
        edge(4, 2, false),
    ]);
    let r = run(ev, &[]);
    assert_eq!(class(&r, 4), (NodeClass::Expand, 1.0));

    // (e) to half of them: E = 0.5, cc-expand at E_t = 0.5 but cc-oversample at 0.6, by
    // re-analysis alone.
    let mut ev = base();
    ev.extend([
        node(4, [1.5, 2.5]),
        edge(4, 0, true),
        edge(4, 1, true),
        edge(4, 2, false),
    ]);
    let r = run(ev.clone(), &[]);
    assert_eq!(class(&r, 4), (NodeClass::Expand, 0.5));
    let r = run(ev, &["node.expansion_threshold=0.6"]);
    assert_eq!(class(&r, 4), (NodeClass::Oversample, 0.5));

    // (f) to all of them: E = 0, cc-oversample.
    let mut ev = base();
    ev.extend([
        node(4, [2.5, 2.5]),
        edge(4, 0, true),
        edge(4, 1, true),
        edge(4, 2, true),
    ]);
    let r = run(ev, &[]);
    assert_eq!(class(&r, 4), (NodeClass::Oversample, 0.0));
    assert_eq!(r.summary.classes["cc-oversample"].count, 1);
    assert_eq!(r.summary.classes["cc-create"].count, 2);
    // Node 2 joined 0, whose neighbour 1 it failed to reach: E = 1.
    assert_eq!(class(&r, 2), (NodeClass::Expand, 1.0));
    // Node 1 joined the lone node 0: a component of one is expanded.
    assert_eq!(class(&r, 1), (NodeClass::Expand, 1.0));
}

#[test]
fn untried_neighbours_count_only_when_tested_offline() {
    let problem = Problem::open("planar-point").unwrap();
    // v' = 0 left of the wall by the gap, its neighbours 1 and 2 further left and below; v = 3
    // right of the wall in the gap: it sees v' through the gap but neither neighbour.
    let (vp, u1, u2, v) = ([4.5, 6.5], [3.0, 2.0], [4.0, 1.0], [5.5, 6.5]);
    for q in [vp, u1, u2, v] {
        assert!(problem.is_valid(&q), "{q:?} must be free");
    }
    assert!(problem.motion(&v, &vp).success);
    assert!(!problem.motion(&v, &u1).success && !problem.motion(&v, &u2).success);
    let ev = vec![
        node(0, vp),
        node(1, u1),
        edge(1, 0, true),
        node(2, u2),
        edge(2, 0, true),
        node(3, v),
        edge(3, 0, true),
    ];

    // p = 0: the planner tried neither neighbour, so nothing counts: E = 0.
    let r = run(ev.clone(), &[]);
    assert_eq!(class(&r, 3), (NodeClass::Oversample, 0.0));
    assert_eq!(r.summary.offline_tests, None);
    // p = 1: both are tested offline and fail: E = 1.
    let r = run(ev.clone(), &["node.expansion_probability=1"]);
    assert_eq!(class(&r, 3), (NodeClass::Expand, 1.0));
    assert_eq!(r.nodes[3].offline_tests, 2);
    let (tests, checks) = r.summary.offline_tests.unwrap();
    assert!(
        checks >= tests && tests >= 2,
        "{tests} tests, {checks} checks"
    );
    // inverse-degree: each with p = 1/2, seeded: the same answer every time.
    let a = run(ev.clone(), &["node.expansion_probability=inverse-degree"]);
    let b = run(ev, &["node.expansion_probability=inverse-degree"]);
    assert_eq!(a.nodes_csv(), b.nodes_csv());
    assert!(a.nodes[3].offline_tests <= 2);
}

#[test]
fn figure_15_visibility() {
    // b, d, f exist; a tries b, d (succeeding) and f (failing): V_a = 2/3. c tries a, d, f and
    // fails all: V_c = 0/3, V_a = 2/4. e reaches a, b, d: V_e = 3/3, V_a = 3/5.
    let ev = vec![
        node(0, [1.0, 1.0]),
        node(1, [1.0, 2.0]),
        node(2, [1.0, 3.0]),
        node(3, [2.0, 1.0]),
        edge(3, 0, true),
        edge(3, 1, true),
        edge(3, 2, false),
        node(4, [2.0, 2.0]),
        edge(4, 3, false),
        edge(4, 1, false),
        edge(4, 2, false),
        node(5, [2.0, 3.0]),
        edge(5, 3, true),
        edge(5, 0, true),
        edge(5, 1, true),
    ];
    let r = run(ev, &[]);
    let v = |n: usize| (r.nodes[n].growth_successes, r.nodes[n].growth_attempts);
    assert_eq!(v(3), (3, 5));
    assert_eq!(v(4), (0, 3));
    assert_eq!(v(5), (3, 3));
    assert_eq!(r.nodes[3].visibility, Some(0.6));
    assert_eq!(r.summary.visibility.growth_sites, 6);
    // b 2/2 and d 2/3 and e 3/3 high; a 3/5 mid; c 0/3 and f 0/3 low.
    assert_eq!(r.bins.last().unwrap().visibility, [2, 1, 3]);
}

#[test]
fn p_above_zero_needs_the_embedded_problem() {
    let l = log(base(), false);
    let c = Config::load(None, &["node.expansion_probability=0.5".into()]).unwrap();
    let e = analyze(&l.path, &c).unwrap_err().to_string();
    assert!(
        e.contains("hand.mcap") && e.contains("needs the problem embedded"),
        "{e}"
    );
    // p = 0 needs nothing more than the log.
    assert!(analyze(&l.path, &Config::default()).is_ok());
}

#[test]
fn bins_and_diameters() {
    // A path of 7 nodes in bins of 3: bins close at 3, 6 and the final partial bin at 7.
    let mut ev = vec![node(0, [1.0, 1.0])];
    for i in 1..7u64 {
        ev.push(node(i, [1.0 + i as f64 * 0.1, 1.0]));
        ev.push(edge(i, i - 1, true));
    }
    let r = run(ev, &["bin_size=3", "global.diameter_weight=length"]);
    let rows: Vec<_> = r
        .bins
        .iter()
        .map(|b| (b.nodes, b.components, b.max_diameter))
        .collect();
    assert_eq!(rows, vec![(3, 1, 2.0), (6, 1, 5.0), (7, 1, 6.0)]);
    // Delta of max-diameter at bin 1: |5-2|/2; at bin 2 (k = 4): 1.5 + 1/5.
    assert_eq!(r.bins[1].delta_max_diameter, 1.5);
    assert!((r.bins[2].delta_max_diameter - 1.7).abs() < 1e-12);
    assert_eq!(r.bins.last().unwrap().nodes, r.summary.nodes);
}

/// The report's `log_sha256` (hashed while the log is read) is the hash of the file's bytes,
/// for a whole log and for one cut short.
#[test]
fn log_sha256_is_the_hash_of_the_file() {
    use sha2::{Digest, Sha256};
    let hex = |b: &[u8]| -> String {
        Sha256::digest(b)
            .iter()
            .map(|x| format!("{x:02x}"))
            .collect()
    };
    // Enough messages for several chunks, so that a cut log still has complete ones.
    let events: Vec<Event> = (0..9000)
        .map(|i| common::sample(i, [i as f64 * 1e-3, 0.5], i % 3 != 0))
        .collect();
    let l = log(events, true);
    let cfg = Config::load(None, &[]).unwrap();
    let bytes = std::fs::read(&l.path).unwrap();
    let whole = analyze(&l.path, &cfg).unwrap();
    assert!(!whole.summary.truncated);
    assert_eq!(whole.summary.log_sha256, hex(&bytes));
    let cut = l.path.with_file_name("cut.mcap");
    let kept = &bytes[..bytes.len() * 2 / 3];
    std::fs::write(&cut, kept).unwrap();
    let part = analyze(&cut, &cfg).unwrap();
    assert!(part.summary.truncated);
    assert_eq!(part.summary.log_sha256, hex(kept));
    assert_ne!(part.summary.log_sha256, whole.summary.log_sha256);
}

/// A node of tree `tree` with its parent, as tree planners log them.
fn tree_node(id: u64, config: [f64; 2], tree: u32, parent: Option<u64>) -> Event {
    let Event::Node(mut n) = node(id, config) else {
        unreachable!()
    };
    n.tree = Some(tree);
    n.parent = parent;
    Event::Node(n)
}

/// Two trees as RRT-Connect grows them on planar-point: the goal tree's root lies in the goal
/// region (centre (9, 9), radius 1), the start tree's nodes never do.
fn two_trees(joined: bool) -> Vec<Event> {
    let mut ev = vec![
        tree_node(0, [1.0, 1.0], 0, None),
        tree_node(1, [9.0, 9.0], 1, None),
        tree_node(2, [3.0, 3.0], 0, Some(0)),
        edge(0, 2, true),
        tree_node(3, [8.5, 7.0], 1, Some(1)),
        edge(1, 3, true),
        tree_node(4, [6.0, 6.0], 0, Some(2)),
        edge(2, 4, true),
    ];
    if joined {
        ev.push(edge(4, 3, true));
    }
    ev.push(tree_node(5, [2.0, 5.0], 0, Some(0)));
    ev.push(edge(0, 5, true));
    ev
}

#[test]
fn the_start_tree_reaches_the_goal_region_when_it_meets_a_tree_inside() {
    let reached = |r: &Report| r.summary.goal_region.as_ref().unwrap().reached.clone();
    // Apart, the goal tree's nodes inside do not count.
    assert!(reached(&run(two_trees(false), &[])).is_none());
    // Joined by the edge 4-3 (five nodes then), the start tree reaches the region.
    let r = run(two_trees(true), &[]);
    assert_eq!(reached(&r).map(|g| g.nodes), Some(5));
    // A start-tree node inside counts at once.
    let mut ev = two_trees(false);
    ev.push(tree_node(6, [9.5, 8.5], 0, Some(4)));
    assert_eq!(reached(&run(ev, &[])).map(|g| g.nodes), Some(7));
}
