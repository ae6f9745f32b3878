//! Region metrics on hand-built logs whose regions are known.

mod common;

use common::{edge, log, node, run, run_with, sample};
use planscope_analyzer::config::Config;
use planscope_analyzer::regions::RegionRow;
use planscope_analyzer::replay::analyze;
use planscope_analyzer::report::Report;
use planscope_recorder::Problem;

fn last<'a>(r: &'a Report, family: &str, region: &str) -> &'a RegionRow {
    let bin = r.bins.last().unwrap().bin;
    r.regions
        .iter()
        .find(|x| x.bin == bin && x.family == family && x.region == region)
        .unwrap_or_else(|| panic!("no {family} {region} in the last bin"))
}

#[test]
fn visibility_groups_follow_v_g() {
    // V_0 = 1/3 (medium: 1/3 belongs to the middle range), V_1 = 1 (high), V_2 = V_3 = 0 (low);
    // node 4 was never a growth site.
    let ev = vec![
        node(0, [1.0, 1.0]),
        node(1, [1.0, 2.0]),
        edge(1, 0, true),
        node(2, [2.0, 1.0]),
        edge(2, 0, false),
        node(3, [2.0, 2.0]),
        edge(3, 0, false),
        node(4, [8.0, 8.0]),
    ];
    let r = run(ev.clone(), &[]);
    let groups: Vec<&str> = r.nodes.iter().map(|n| n.regions[0].as_str()).collect();
    assert_eq!(groups, ["medium", "high", "low", "low", "none"]);
    assert_eq!(last(&r, "visibility", "low").nodes, 2);
    assert_eq!(last(&r, "visibility", "none").nodes, 1);
    // The restricted roadmap: {0, 1} joined by an edge is one component of diameter 1 across
    // the medium and high groups, so each group alone has one node.
    let high = last(&r, "visibility", "high");
    assert_eq!((high.components, high.max_diameter), (1, 0.0));
    // Cut points are settable: with cuts [0.5, 0.9] node 0 (1/3) is low.
    let ev2 = ev[..7].to_vec();
    let r = run(ev2, &["regions.cuts=[0.5, 0.9]"]);
    assert_eq!(r.nodes[0].regions[0], "low");
}

#[test]
fn coverage_regions_at_chosen_distances() {
    let problem = Problem::open("planar-point").unwrap();
    let radius = problem.distance(&[1.0, 1.0], &[2.0, 1.0]);
    // Node 0 is the first growth site: region c0. Node 1 (half a radius away) is inside it and
    // opens none; node 2 (two radii away) opens c2; node 3 is exactly one radius from both
    // centres: a member of both (the radius is inclusive).
    let ev = vec![
        sample(0, [1.2, 1.0], true),
        node(0, [1.0, 1.0]),
        node(1, [1.5, 1.0]),
        edge(0, 1, true),
        node(2, [3.0, 1.0]),
        edge(2, 1, false),
        sample(1, [1.1, 1.0], false),
        node(3, [2.0, 1.0]),
    ];
    let r = run_with(ev.clone(), &[format!("regions.coverage_radius={radius}")]);
    let member: Vec<&str> = r.nodes.iter().map(|n| n.regions[1].as_str()).collect();
    assert_eq!(member, ["c0", "c0", "c2", "c0;c2"]);
    let rs = r.summary.regions.as_ref().unwrap();
    assert_eq!(rs.coverage_regions, 2);
    // Growth sites: 0, 1, 2 (node 3 never tried anything).
    assert!((rs.coverage_rate - 2.0 / 3.0).abs() < 1e-12);
    let c0 = last(&r, "coverage", "c0");
    assert_eq!((c0.nodes, c0.samples), (3, 2));
    assert!(
        (c0.entropy - 1.0).abs() < 1e-12,
        "one valid, one invalid sample"
    );
    assert_eq!(last(&r, "coverage", "c2").samples, 0);
    // The same log twice: identical files.
    let again = run_with(ev, &[format!("regions.coverage_radius={radius}")]);
    assert_eq!(r.regions_csv(), again.regions_csv());
    assert_eq!(r.nodes_csv(), again.nodes_csv());
}

#[test]
fn gap_boxes_split_at_the_obvious_gap() {
    // Valid samples left (x <= 2.5) and right (x >= 7) of an empty band: the cut is at 4.75.
    let mut ev = vec![];
    for i in 0..20u64 {
        let x = if i % 2 == 0 {
            0.5 + (i % 5) as f64 * 0.5
        } else {
            7.0 + (i % 5) as f64 * 0.5
        };
        ev.push(sample(i, [x, 1.0 + (i % 4) as f64 * 2.0], true));
    }
    ev.extend([node(0, [1.0, 1.0]), node(1, [8.0, 1.0])]);
    let sets = [
        "regions.axis_depth=1".to_string(),
        "regions.axis_min_samples=2".into(),
    ];
    let r = run_with(ev, &sets);
    let boxes = &r.summary.regions.as_ref().unwrap().boxes["gap"];
    assert_eq!(
        boxes,
        &vec!["x<4.7500".to_string(), "x>=4.7500".to_string()]
    );
    assert_eq!(r.nodes[0].regions[2], "x<4.7500");
    assert_eq!(r.nodes[1].regions[2], "x>=4.7500");
    assert_eq!(last(&r, "gap", "x<4.7500").samples, 10);
    // All samples valid: no information to gain, one box.
    assert_eq!(
        r.summary.regions.as_ref().unwrap().boxes["gain"],
        vec!["all".to_string()]
    );
}

#[test]
fn one_node_runs_and_empty_regions() {
    let r = run(vec![node(0, [1.0, 1.0])], &[]);
    assert_eq!(last(&r, "visibility", "none").nodes, 1);
    let empty = last(&r, "visibility", "high");
    assert_eq!((empty.nodes, empty.components, empty.share), (0, 0, 0.0));
    assert_eq!(r.summary.regions.as_ref().unwrap().coverage_regions, 0);
    // No samples: no boxes yet.
    assert!(r.summary.regions.as_ref().unwrap().boxes["gap"].is_empty());
    // Regions can be switched off.
    let off = run(vec![node(0, [1.0, 1.0])], &["regions.enabled=false"]);
    assert!(off.summary.regions.is_none() && off.regions.is_empty());
}

/// Coverage regions measure in the C-space that `/run/start` describes, so they need no
/// embedded problem (before contract 2.0 they were skipped without one).
#[test]
fn coverage_needs_only_the_logged_cspace() {
    let l = log(
        vec![node(0, [1.0, 1.0]), node(1, [1.5, 1.0]), edge(0, 1, true)],
        false,
    );
    let r = analyze(&l.path, &Config::default()).unwrap();
    let rs = r.summary.regions.as_ref().unwrap();
    assert!(rs.coverage_radius.is_some_and(|c| c > 0.0));
    assert!(r.regions.iter().any(|x| x.family == "coverage"));
    assert_eq!(last(&r, "visibility", "high").nodes, 2);
}
