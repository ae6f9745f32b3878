//! Lazy planners (contract 2.4): edges placed unchecked, checked later and taken out when
//! invalid, and nodes taken out with their edges. The analysis of such a log is the analysis
//! of the graph as it stands: the same components and diameters as a log that never had what
//! was taken out.

mod common;

use common::*;
use planscope_schemas::Event;

/// A 6 x 10 grid of nodes on planar-point, joined to their right and upper neighbours.
fn grid() -> (Vec<Event>, Vec<(u64, u64)>) {
    let (w, h) = (6u64, 10u64);
    let mut events = Vec::new();
    let mut edges = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let id = y * w + x;
            events.push(node(id, [x as f64 * 0.1 - 0.3, y as f64 * 0.1 - 0.5]));
            if x > 0 {
                edges.push((id - 1, id));
            }
            if y > 0 {
                edges.push((id - w, id));
            }
        }
    }
    (events, edges)
}

/// The grid built lazily: every edge placed unchecked as its later end arrives; after every
/// node of a row arrived, the edges in `invalid` among those placed so far are checked and
/// taken out, the others checked valid; node `gone` is removed after its row.
fn lazy_log(invalid: &[(u64, u64)], gone: u64) -> Vec<Event> {
    let (nodes, edges) = grid();
    let mut out = Vec::new();
    let mut placed = Vec::new();
    for n in nodes {
        let Event::Node(nd) = &n else { unreachable!() };
        let id = nd.node;
        out.push(n);
        for &(a, b) in edges.iter().filter(|e| e.1 == id) {
            if a != gone || id <= gone {
                out.push(lazy_edge(a, b));
                placed.push((a, b));
            }
        }
        if id % 6 == 5 {
            for (a, b) in placed.drain(..) {
                if a == gone || b == gone {
                    continue;
                }
                out.push(checked(b, a, !invalid.contains(&(a, b))));
            }
            if gone / 6 == id / 6 {
                out.push(removed(gone));
            }
        }
    }
    out
}

/// The same grid built by a planner that checks every edge: only the edges that stayed, and
/// the removed node with no edges at all.
fn checked_log(invalid: &[(u64, u64)], gone: u64) -> Vec<Event> {
    let (nodes, edges) = grid();
    let mut out = Vec::new();
    for n in nodes {
        let Event::Node(nd) = &n else { unreachable!() };
        let id = nd.node;
        out.push(n);
        for &(a, b) in edges.iter().filter(|e| e.1 == id) {
            if a != gone && b != gone && !invalid.contains(&(a, b)) {
                out.push(edge(a, b, true));
            }
        }
    }
    out
}

#[test]
fn what_was_taken_out_is_not_in_the_components_or_the_diameters() {
    // Rows 0-4 cut from rows 5-9, and the outer columns of rows 2-9 from their neighbours
    // (the paths go round the cuts).
    let invalid: Vec<(u64, u64)> = (2..10)
        .flat_map(|y| [(y * 6, y * 6 + 1), (y * 6 + 4, y * 6 + 5)])
        .chain((0..6).map(|x| (24 + x, 30 + x)))
        .collect();
    let gone = 33;
    // By length: in steps an unchecked edge weighs one (its attempt logged no checks), so the
    // two logs' diameters differ by weighting, not by what was taken out.
    let by_length = ["global.diameter_weight=length"];
    let lazy = run(lazy_log(&invalid, gone), &by_length);
    let plain = run(checked_log(&invalid, gone), &by_length);
    let (l, p) = (lazy.bins.last().unwrap(), plain.bins.last().unwrap());
    assert_eq!(l.nodes, p.nodes);
    assert_eq!(
        l.edges_added, p.edges_added,
        "edges in the graph as it stands"
    );
    // The removed node is in no component; in the plain log it is one of its own.
    assert_eq!(l.components + 1, p.components);
    assert_eq!(l.largest_component, p.largest_component);
    assert!(l.components > 1, "the cuts split the grid");
    assert_eq!(l.max_diameter, p.max_diameter);
    assert_eq!(l.sum_diameter, p.sum_diameter);
    assert!(
        l.max_diameter > 9.0,
        "a path round the cuts: {}",
        l.max_diameter
    );
    // The log's checks: 3 per later check, 1 for the removal.
    let later = grid()
        .1
        .iter()
        .filter(|&&(a, b)| a != gone && b != gone)
        .count() as u64;
    assert_eq!(l.checks, 3 * later + 1);
}

#[test]
fn a_lazy_log_that_breaks_its_own_graph_is_refused() {
    let (nodes, _) = grid();
    let two = |extra: Vec<Event>| {
        let mut e: Vec<Event> = nodes[..3].to_vec();
        e.extend(extra);
        e
    };
    for (events, says) in [
        (two(vec![checked(0, 1, false)]), "no edge joins them"),
        (two(vec![removed(1), removed(1)]), "removed twice"),
        (two(vec![removed(1), edge(1, 2, true)]), "which was removed"),
    ] {
        let l = log(events, true);
        let e = planscope_analyzer::replay::analyze(&l.path, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{e}");
    }
}
