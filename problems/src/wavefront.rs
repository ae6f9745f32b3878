//! A workspace navigation function (NF1 of Barraquand and Latombe): the obstacle-avoiding
//! distance to the goal over a grid of the workspace, the potential of their Randomized Path
//! Planner. The straight-line distance has false minima wherever a wall stands between a place
//! and the goal (a maze's dead ends, a room beside its exit); NF1 has none, since every free
//! cell it reached has a neighbour closer to the goal.

use crate::collision::{Checker, Link, Robot};
use crate::Problem;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SharedShape;

/// Cells not reached from the goal (blocked, or cut off from it).
const UNREACHED: u32 = u32::MAX;

/// NF1 over a grid of a problem's translation bounds, from the goal's control points.
#[derive(Debug, Clone)]
pub struct Wavefront {
    origin: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    steps: Vec<u32>,
    /// Control points in the frame of each link: the ends of its longest axis, drawn in by its
    /// thinnest half-extent so that they lie a half-thickness inside the link.
    points: Vec<Vec<Vector>>,
    /// Value of a point in no reached cell: beyond every reached one.
    beyond: f64,
}

impl Wavefront {
    /// NF1 over `cells` cells along the longest translation bound of `problem`, from the control
    /// points of the robot at `goal`. A cell is free when a ball of half its size at its centre
    /// touches no obstacle; cells are joined to their 26 neighbours, each step costing its length.
    pub fn new(problem: &Problem, goal: &[f64], cells: usize) -> Wavefront {
        let tb = &problem.cspace.translation;
        let lo = |i: usize| tb.get(i).map_or(0.0, |b| b[0]);
        let span = |i: usize| tb.get(i).map_or(0.0, |b| b[1] - b[0]);
        let longest = (0..3).map(span).fold(0.0, f64::max);
        let cell = longest / cells.max(1) as f64;
        let dims = [0, 1, 2].map(|i| ((span(i) / cell).ceil() as usize).max(1));
        let origin = [0, 1, 2].map(|i| if span(i) > 0.0 { lo(i) } else { -cell / 2.0 });
        let probe = Checker::new(
            Robot {
                links: vec![Link {
                    shape: SharedShape::ball(cell / 2.0),
                    probe: Vector::ZERO,
                    radius: cell / 2.0,
                }],
                joints: vec![],
            },
            problem.checker.world.clone(),
        );
        let points = problem
            .checker
            .robot
            .links
            .iter()
            .map(|l| axis_points(&l.shape))
            .collect();
        let mut w = Wavefront {
            origin,
            cell,
            dims,
            steps: vec![UNREACHED; dims[0] * dims[1] * dims[2]],
            points,
            beyond: 0.0,
        };
        let free: Vec<bool> = (0..w.steps.len())
            .map(|i| {
                let c = w.centre(w.coords(i));
                !probe.collides(&[Pose::from_translation(Vector::new(c[0], c[1], c[2]))])
            })
            .collect();
        // Dijkstra over the 26-neighbourhood, with integer costs 10 / 14 / 17 (x 10 the steps'
        // lengths), so that ties are exact.
        let mut heap = std::collections::BinaryHeap::new();
        for p in w.control_points(problem, goal) {
            if let Some(i) = w.index(p) {
                if free[i] && w.steps[i] != 0 {
                    w.steps[i] = 0;
                    heap.push(std::cmp::Reverse((0u32, i)));
                }
            }
        }
        while let Some(std::cmp::Reverse((d, i))) = heap.pop() {
            if d > w.steps[i] {
                continue;
            }
            let c = w.coords(i);
            for n in neighbours(c, dims) {
                let diff = (0..3).filter(|&a| n.0[a] != c[a]).count();
                let nd = d + [0, 10, 14, 17][diff];
                let j = w.flat(n.0);
                if free[j] && nd < w.steps[j] {
                    w.steps[j] = nd;
                    heap.push(std::cmp::Reverse((nd, j)));
                }
            }
        }
        let most = w
            .steps
            .iter()
            .filter(|&&s| s != UNREACHED)
            .max()
            .copied()
            .unwrap_or(0);
        w.beyond = (most as f64 / 10.0 + 1.0) * cell;
        w
    }

    /// The NF1 value of a workspace point: its cell's distance to the goal, or, in a blocked
    /// cell, its nearest reached neighbour's plus one step; beyond every value when neither.
    pub fn value(&self, p: [f64; 3]) -> f64 {
        let Some(i) = self.index(p) else {
            return self.beyond;
        };
        let s = self.steps[i];
        if s != UNREACHED {
            return s as f64 / 10.0 * self.cell;
        }
        neighbours(self.coords(i), self.dims)
            .map(|n| self.steps[self.flat(n.0)])
            .filter(|&s| s != UNREACHED)
            .min()
            .map_or(self.beyond, |s| (s as f64 / 10.0 + 1.0) * self.cell)
    }

    /// The robot's potential at `q`: the mean NF1 value of its control points.
    pub fn potential(&self, problem: &Problem, q: &[f64]) -> f64 {
        let pts = self.control_points(problem, q);
        pts.iter().map(|p| self.value(*p)).sum::<f64>() / pts.len().max(1) as f64
    }

    /// The grid's cell size.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Cells that the wavefront reached from the goal.
    pub fn reached(&self) -> usize {
        self.steps.iter().filter(|&&s| s != UNREACHED).count()
    }

    fn control_points(&self, problem: &Problem, q: &[f64]) -> Vec<[f64; 3]> {
        let mut poses = Vec::new();
        problem.placement(q, &mut poses);
        poses
            .iter()
            .zip(&self.points)
            .flat_map(|(pose, pts)| {
                pts.iter().map(|p| {
                    let w = *pose * *p;
                    [w.x, w.y, w.z]
                })
            })
            .collect()
    }

    fn index(&self, p: [f64; 3]) -> Option<usize> {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let x = ((p[a] - self.origin[a]) / self.cell).floor();
            if !(x >= 0.0 && (x as usize) < self.dims[a]) {
                return None;
            }
            c[a] = x as usize;
        }
        Some(self.flat(c))
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    fn coords(&self, i: usize) -> [usize; 3] {
        let (x, r) = (i % self.dims[0], i / self.dims[0]);
        [x, r % self.dims[1], r / self.dims[1]]
    }

    fn centre(&self, c: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + (c[a] as f64 + 0.5) * self.cell)
    }
}

/// A cell's neighbours (26 in 3-D, 8 in a one-cell-thick grid), wrapped so they carry no
/// borrow of the grid.
struct Cell([usize; 3]);

fn neighbours(c: [usize; 3], dims: [usize; 3]) -> impl Iterator<Item = Cell> {
    (0..27).filter_map(move |k| {
        let d = [k % 3, (k / 3) % 3, k / 9];
        if d == [1, 1, 1] {
            return None;
        }
        let mut n = [0usize; 3];
        for a in 0..3 {
            let x = c[a] as i64 + d[a] as i64 - 1;
            if x < 0 || x >= dims[a] as i64 {
                return None;
            }
            n[a] = x as usize;
        }
        Some(Cell(n))
    })
}

/// The ends of a shape's longest local-box axis, each drawn in by the box's smallest
/// half-extent (the centre for a shape as thick as it is long).
fn axis_points(shape: &SharedShape) -> Vec<Vector> {
    let b = shape.compute_local_aabb();
    let (c, h) = (b.center(), b.half_extents());
    let h = [h.x, h.y, h.z];
    let long = (0..3).fold(0, |m, a| if h[a] > h[m] { a } else { m });
    let thin = h.iter().copied().fold(f64::INFINITY, f64::min);
    let reach = (h[long] - thin).max(0.0);
    if reach == 0.0 {
        return vec![c];
    }
    let mut e = Vector::ZERO;
    e[long] = reach;
    vec![c - e, c + e]
}
