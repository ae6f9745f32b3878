//! The NF1 navigation function on the bundled problems.

mod common;

use planscope_problems::problem::bundled;
use planscope_problems::wavefront::Wavefront;
use planscope_problems::Problem;

fn problem(name: &str) -> Problem {
    bundled(name).unwrap().unwrap()
}

#[test]
fn nf1_falls_along_the_maze_main_tunnel_to_the_goal() {
    let p = problem("rigid-maze");
    let goal = p.goal.clone().unwrap();
    let w = Wavefront::new(&p, &goal, 80);
    let maze = common::maze_cells();
    let values: Vec<f64> = maze.main.iter().map(|c| w.value(maze.centre(*c))).collect();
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
