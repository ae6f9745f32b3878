//! The NF1 navigation function on the bundled problems.

use planscope_problems::problem::bundled;
use planscope_problems::wavefront::Wavefront;
use planscope_problems::Problem;
use std::path::Path;

fn problem(name: &str) -> Problem {
    bundled(name).unwrap().unwrap()
}

/// The main tunnel of rigid-maze, top to bottom: cell centres from `rigid-maze.cells`.
fn main_tunnel() -> Vec<[f64; 3]> {
    let cells =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("rigid-maze.cells"))
            .unwrap();
    let grid: Vec<f64> = cells
        .lines()
        .find_map(|l| l.strip_prefix("grid "))
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let line = cells.lines().find_map(|l| l.strip_prefix("main ")).unwrap();
    line.split_whitespace()
        .map(|c| {
            let v: Vec<f64> = c.split(',').map(|x| x.parse().unwrap()).collect();
            [0, 1, 2].map(|a| grid[1 + a] + (v[a] + 0.5) * grid[0])
        })
        .collect()
}

#[test]
fn nf1_falls_along_the_maze_main_tunnel_to_the_goal() {
    let p = problem("rigid-maze");
    let goal = p.goal.clone().unwrap();
    let w = Wavefront::new(&p, &goal, 80);
    let values: Vec<f64> = main_tunnel().iter().map(|c| w.value(*c)).collect();
    for (i, pair) in values.windows(2).enumerate() {
        assert!(pair[1] < pair[0], "cell {i} to {}: {pair:?}", i + 1);
    }
    // The goal's own control points are at 0, and the start is farther than the straight line.
    assert_eq!(w.potential(&p, &goal), 0.0);
    let start = p.start.clone().unwrap();
    let straight = (0..3)
        .map(|a| (start[a] - goal[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        w.potential(&p, &start) > straight,
        "{}",
        w.potential(&p, &start)
    );
}

#[test]
fn nf1_goes_round_a_wall_through_its_gap_in_the_plane() {
    // planar-point: a wall at x = 5 with a gap at y in (6, 7), the goal at (9, 9).
    let p = problem("planar-point");
    let w = Wavefront::new(&p, &p.goal.clone().unwrap(), 100);
    let straight = |a: [f64; 2]| ((a[0] - 9.0).powi(2) + (a[1] - 9.0).powi(2)).sqrt();
    let via_gap = ((4.5f64 - 5.0).powi(2) + 3.5f64.powi(2)).sqrt() + (16.0f64 + 6.25).sqrt();
    let behind = w.value([4.5, 3.0, 0.0]);
    assert!(
        behind > via_gap - 2.0 * w.cell() && behind > straight([4.5, 3.0]) + 0.3,
        "behind the wall: {behind}, via the gap {via_gap}"
    );
    let beside = w.value([5.5, 3.0, 0.0]);
    assert!(
        (beside - straight([5.5, 3.0])).abs() < 0.5,
        "beside the goal's side: {beside} against {}",
        straight([5.5, 3.0])
    );
    assert!(w.reached() > 0);
}
