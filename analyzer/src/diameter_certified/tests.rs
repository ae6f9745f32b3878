use super::*;
use crate::diameter_search::exhaustive;
use rand::{RngExt, SeedableRng};

/// Random geometric roadmaps grown node by node (each new node joined to the nearby nodes
/// within a radius, as a PRM connects), so that components form, merge and grow. After
/// every few nodes, each changed component's certified interval must hold the exhaustive
/// diameter and be within the tolerance.
fn grow_and_check(seed: u64, tolerance: f64, weight: DiameterWeight, dim: usize) -> (u64, u64) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut g = Roadmap::default();
    let mut pts: Vec<Vec<f64>> = Vec::new();
    let mut c = Certified::new(weight, tolerance);
    let mut t = Traversal::default();
    let n = rng.random_range(80..260);
    let radius = rng.random_range(0.12..0.3);
    let mut checked = 0;
    for i in 0..n {
        let p: Vec<f64> = (0..dim).map(|_| rng.random_range(0.0..1.0)).collect();
        // A corridor-like domain: a band in the first coordinate is blocked but for a gap.
        if dim == 2 && (0.45..0.55).contains(&p[0]) && p[1] > 0.2 {
            continue;
        }
        let id = g.add_node();
        for (j, q) in pts.iter().enumerate() {
            let d = p
                .iter()
                .zip(q)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            if d < radius && rng.random_bool(0.8) {
                g.add_edge(id, j as u32, d);
            }
        }
        pts.push(p);
        if i % 7 != 6 && i + 1 != n {
            continue;
        }
        let edges = g.take_new_edges();
        let (dirty, absorbed) = g.take_dirty();
        c.merged(&mut g, &absorbed);
        c.edges_added(&g, &edges);
        for r in dirty {
            let size = g.component_size(r);
            if size < 8 && !c.tracks(r) {
                continue;
            }
            let iv = c.measure(&g, r, r, size).expect("within budget");
            let exact = exhaustive(&g, r, weight, &mut t);
            let eps = 1e-9 * (1.0 + exact);
            assert!(
                iv.lower <= exact + eps,
                "seed {seed}: lower {} > {exact}",
                iv.lower
            );
            assert!(
                iv.upper >= exact - eps,
                "seed {seed}: upper {} < {exact}",
                iv.upper
            );
            assert!(
                iv.upper <= iv.lower * (1.0 + tolerance) + eps,
                "seed {seed}: [{}, {}] wider than {tolerance}",
                iv.lower,
                iv.upper
            );
            checked += 1;
        }
    }
    (checked, c.pairs)
}

#[test]
fn intervals_hold_the_exhaustive_diameter_on_growing_roadmaps() {
    let (mut checked, mut pairs) = (0, 0);
    for seed in 0..60 {
        for (tol, weight) in [
            (0.0, DiameterWeight::Length),
            (0.001, DiameterWeight::Length),
            (0.05, DiameterWeight::Length),
            (0.0, DiameterWeight::Hops),
        ] {
            let (c, p) = grow_and_check(seed, tol, weight, 2 + (seed as usize % 2));
            (checked, pairs) = (checked + c, pairs + p);
        }
    }
    assert!(checked > 2000, "only {checked} intervals checked");
    // Bounds through the sources together must be among what was checked.
    assert!(
        pairs > 100,
        "only {pairs} fringe nodes certified through the sources"
    );
}

#[test]
fn exact_mode_proves_equality_on_trees() {
    // A random tree (as a tree planner grows one): tolerance 0 must give lower == upper.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for _ in 0..30 {
        let mut g = Roadmap::default();
        g.add_node();
        let mut c = Certified::new(DiameterWeight::Length, 0.0);
        let mut t = Traversal::default();
        for i in 1..rng.random_range(70..300u32) {
            g.add_node();
            let parent = rng.random_range(0..i);
            g.add_edge(i, parent, rng.random_range(0.01..1.0));
            if i % 10 == 0 {
                let edges = g.take_new_edges();
                let (_, absorbed) = g.take_dirty();
                c.merged(&mut g, &absorbed);
                c.edges_added(&g, &edges);
                let r = g.find(0);
                let size = g.component_size(r);
                let iv = c.measure(&g, r, 0, size).expect("within budget");
                let exact = exhaustive(&g, 0, DiameterWeight::Length, &mut t);
                assert_eq!(iv.lower, iv.upper);
                assert!((iv.lower - exact).abs() <= 1e-9 * (1.0 + exact));
            }
        }
    }
}
