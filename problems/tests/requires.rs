//! The bundled seed problems do what the seed's descriptions (chapter IV.B) say they require;
//! `problems/README.md` quotes each sentence. Geometry is read from the problem files, so a
//! change to `generate.py` that loses a requirement fails here.

use parry3d_f64::math::Vector;
mod common;

use planscope_problems::problem::bundled;
use planscope_problems::Problem;
use rand::SeedableRng;
use std::path::Path;

fn problem(name: &str) -> Problem {
    bundled(name).unwrap().unwrap()
}

fn toml_of(name: &str) -> toml::Table {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("{name}.toml"));
    std::fs::read_to_string(path).unwrap().parse().unwrap()
}

fn floats(v: &toml::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap())
        .collect()
}

/// Boxes (half extents, centre) of a list of shapes in a problem file.
fn boxes(list: &toml::Value) -> Vec<([f64; 3], [f64; 3])> {
    list.as_array()
        .unwrap()
        .iter()
        .filter_map(|s| {
            let h = floats(s.get("box")?);
            let at = s.get("at").map(floats).unwrap_or(vec![0.0; 3]);
            Some(([h[0], h[1], h[2]], [at[0], at[1], at[2]]))
        })
        .collect()
}

/// Rotation matrix of a unit quaternion (x, y, z, w).
fn matrix(q: &[f64]) -> [[f64; 3]; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn rotate(m: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2])
}

/// Random unit quaternions from the problem's own sampler.
fn orientations(p: &Problem, n: usize) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    (0..n).map(|_| p.sample(&mut rng)[3..7].to_vec()).collect()
}

/// The x and y extents of the horizontal slices, every `step` in z, of a union of boxes given by
/// their eight corners (already placed).
fn slice_extents(corners: &[[[f64; 3]; 8]], step: f64) -> Vec<[f64; 2]> {
    let (lo, hi) = corners
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[2]), b.max(p[2])));
    let mut out = Vec::new();
    let mut z = lo;
    while z <= hi {
        let mut ext = [[f64::MAX, f64::MIN]; 2];
        for c in corners {
            for a in 0..8usize {
                for b in (a + 1)..8usize {
                    if (a ^ b).count_ones() != 1 {
                        continue;
                    }
                    let (p, q) = (c[a], c[b]);
                    if (p[2] - z) * (q[2] - z) > 0.0 || p[2] == q[2] {
                        continue;
                    }
                    let t = (z - p[2]) / (q[2] - p[2]);
                    for k in 0..2 {
                        let v = p[k] + t * (q[k] - p[k]);
                        ext[k] = [ext[k][0].min(v), ext[k][1].max(v)];
                    }
                }
            }
        }
        if ext[0][0] <= ext[0][1] {
            out.push([ext[0][1] - ext[0][0], ext[1][1] - ext[1][0]]);
        }
        z += step;
    }
    out
}

/// The eight corners of a box (half extents `h`, centre `c`).
fn box_corners(h: &[f64; 3], c: &[f64; 3]) -> [[f64; 3]; 8] {
    std::array::from_fn(|i| {
        let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
        [c[0] + s(0) * h[0], c[1] + s(1) * h[1], c[2] + s(2) * h[2]]
    })
}

/// The corners of boxes (half extents, centre) turned by `m`.
fn turned_corners(parts: &[([f64; 3], [f64; 3])], m: &[[f64; 3]; 3]) -> Vec<[[f64; 3]; 8]> {
    parts
        .iter()
        .map(|(h, c)| box_corners(h, c).map(|p| rotate(m, p)))
        .collect()
}

/// Each link's (first) box of a chain problem's file.
fn link_boxes(t: &toml::Table) -> Vec<([f64; 3], [f64; 3])> {
    t["robot"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| boxes(&l["shapes"])[0])
        .collect()
}

/// The corners of a chain's link boxes placed at configuration `q`, in the world frame.
fn placed_corners(p: &Problem, links: &[([f64; 3], [f64; 3])], q: &[f64]) -> Vec<[[f64; 3]; 8]> {
    let mut poses = Vec::new();
    p.placement(q, &mut poses);
    poses
        .iter()
        .zip(links)
        .map(|(pose, (h, c))| {
            box_corners(h, c).map(|l| {
                let w = pose.rotation * Vector::new(l[0], l[1], l[2]) + pose.translation;
                [w.x, w.y, w.z]
            })
        })
        .collect()
}

/// The robot is free at 200 orientations at two points of a maze's free areas, above and below
/// the block.
fn free_areas_hold_every_orientation(p: &Problem) {
    for y in [14.0, -14.0] {
        for q in orientations(p, 200) {
            let c = [vec![-0.5, y, 1.0], q].concat();
            assert!(p.is_valid(&c), "{}: robot at {c:?} in a free area", p.name);
        }
    }
}

/// The opening (x extent, y extent) of a wall written by `generate.py`'s `wall_with_hole`: four
/// boxes, left, right, below and above the opening.
fn opening(wall: &[([f64; 3], [f64; 3])]) -> [f64; 2] {
    let [left, right, below, above] = [wall[0], wall[1], wall[2], wall[3]];
    [
        (right.1[0] - right.0[0]) - (left.1[0] + left.0[0]),
        (above.1[1] - above.0[1]) - (below.1[1] + below.0[1]),
    ]
}

/// Whether every slice fits an axis-aligned opening: a translation through the wall at this
/// orientation needs each slice to lie in the opening when it crosses the wall's mid-plane.
fn fits(slices: &[[f64; 2]], hole: [f64; 2]) -> bool {
    slices.iter().all(|s| s[0] <= hole[0] && s[1] <= hole[1])
}

/// Random orientations, the identity and the eighth and quarter turns about each axis.
fn family(p: &Problem) -> Vec<Vec<f64>> {
    let mut family = orientations(p, 400);
    family.push(vec![0.0, 0.0, 0.0, 1.0]);
    for axis in 0..3 {
        for eighth in 1..4 {
            let a = eighth as f64 * std::f64::consts::FRAC_PI_8;
            let mut q = vec![0.0, 0.0, 0.0, a.cos()];
            q[axis] = a.sin();
            family.push(q);
        }
    }
    family
}

#[test]
fn rigid_hook_has_no_path_at_any_fixed_orientation() {
    // Translating at a fixed orientation, every height of the hook passes each wall's mid-plane,
    // where only the opening is free: every horizontal slice must fit in both openings.
    let t = toml_of("rigid-hook");
    let hook = boxes(&t["robot"]["links"][0]["shapes"]);
    assert_eq!(hook.len(), 3, "the J is a shaft, a foot and a tip");
    let walls = boxes(&t["obstacles"]);
    assert_eq!(walls.len(), 8, "two walls of four boxes");
    let (low, high) = (opening(&walls[..4]), opening(&walls[4..]));
    assert!(walls[0].1[2] < walls[4].1[2], "the first wall is the lower");
    // Each slot takes the J at some orientation on its own (the foot, 24 + the shaft's half, along
    // its length), at right angles to the other.
    assert!(
        low[0] > 24.0 && low[1] > 8.0 && low[1] < 16.0,
        "lower slot {low:?}"
    );
    assert!(
        high[1] > 24.0 && high[0] > 8.0 && high[0] < 16.0,
        "upper slot {high:?}"
    );
    let p = problem("rigid-hook");
    let quarter = [
        0.0,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    let at = |q: &[f64]| slice_extents(&turned_corners(&hook, &matrix(q)), 0.25);
    assert!(
        fits(&at(&[0.0, 0.0, 0.0, 1.0]), low),
        "upright through the lower slot"
    );
    assert!(
        fits(&at(&quarter), high),
        "turned a quarter through the upper slot"
    );
    // Narrow in orientation too: turned 9 degrees about the vertical the J still fits the lower
    // slot, turned 10 it does not (EXPERIMENTS.md, Table XII).
    let about_z = |deg: f64| {
        let h = deg.to_radians() / 2.0;
        [0.0, 0.0, h.sin(), h.cos()]
    };
    assert!(
        fits(&at(&about_z(9.0)), low),
        "9 degrees off the lower slot"
    );
    assert!(
        !fits(&at(&about_z(10.0)), low),
        "10 degrees off the lower slot"
    );
    for q in family(&p) {
        let s = at(&q);
        assert!(
            !(fits(&s, low) && fits(&s, high)),
            "at orientation {q:?} every slice of the hook fits both openings"
        );
    }
    // The straight line at the identity orientation is blocked: translation alone does not pass.
    let (s, g) = (p.start.clone().unwrap(), p.goal.clone().unwrap());
    assert!(!p.motion(&s, &g).success);
}

#[test]
fn serial_hook_is_a_crook_that_must_unfold_to_pass() {
    let p = problem("serial-hook-5");
    let t = toml_of("serial-hook-5");
    assert_eq!(
        p.cspace.dof(),
        10,
        "five links: a free base and four joints"
    );
    let links = link_boxes(&t);
    let walls = boxes(&t["obstacles"]);
    let hole = opening(&walls[..4]);
    // The chain placed at `q`, then turned by `m` about the world origin.
    let corners = |q: &[f64], m: &[[f64; 3]; 3]| -> Vec<[[f64; 3]; 8]> {
        placed_corners(&p, &links, q)
            .into_iter()
            .map(|c| c.map(|w| rotate(m, w)))
            .collect()
    };
    let identity = matrix(&[0.0, 0.0, 0.0, 1.0]);
    for q in [p.start.clone().unwrap(), p.goal.clone().unwrap()] {
        // A crook (Fig. 7, "a variation of the rigid-hook problem"): the joints turn the chain
        // back on itself, the last link's end lying over the straight shaft.
        let turn: f64 = q[7..].iter().sum();
        assert!(turn > 2.5, "the joints turn {turn} rad in all");
        let mut poses = Vec::new();
        p.placement(&q, &mut poses);
        let tip = poses[4].rotation * Vector::new(20.0, 0.0, 0.0) + poses[4].translation;
        let (base, elbow) = (poses[0].translation, poses[2].translation);
        let along = (tip - base).dot((elbow - base).normalize());
        assert!(
            along > 0.0 && along < (elbow - base).length(),
            "the tip {tip:?} lies beside the shaft"
        );
        // Curled, no slice fits the opening at any orientation: translation alone cannot pass.
        for o in family(&p) {
            let placed = corners(
                &[&q[..3], &[0.0, 0.0, 0.0, 1.0], &q[7..]].concat(),
                &matrix(&o),
            );
            let s = slice_extents(&placed, 0.5);
            assert!(
                !fits(&s, hole),
                "curled at {o:?} the chain fits the {hole:?} opening"
            );
        }
        assert!(!fits(&slice_extents(&corners(&q, &identity), 0.5), hole));
    }
    // Unfolded and stood up, the chain passes the opening end first.
    let up = [
        0.0,
        -std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    let straight = |z: f64| [vec![0.0, 0.0, z], up.to_vec(), vec![0.0; 4]].concat();
    assert!(p.motion(&straight(-250.0), &straight(-80.0)).success);
    // The same chain curled does not pass by the same motion.
    let curled = |z: f64| [&straight(z)[..7], &p.start.as_ref().unwrap()[7..]].concat();
    assert!(!p.motion(&curled(-250.0), &curled(-80.0)).success);
}

#[test]
fn rigid_walls_openings_are_slightly_larger_than_the_box() {
    let p = problem("rigid-walls");
    let t = toml_of("rigid-walls");
    let holes = [
        (1.0, 1.0, -1.2),
        (3.0, 1.5, 2.6),
        (1.5, 3.0, 6.4),
        (2.5, 2.5, 10.2),
    ];
    let side = boxes(&t["obstacles"])
        .iter()
        .map(|(h, _)| 2.0 * h[0])
        .fold(f64::MAX, f64::min);
    let diagonal = (0.5f64.powi(2) * 2.0 + 1.0).sqrt();
    assert!(
        side > diagonal && side < 1.25 * diagonal,
        "opening {side}: slightly larger than the box's diagonal {diagonal}"
    );
    for (x, y, z) in holes {
        // Whichever way it turns, the box fits at an opening's centre: only position matters.
        for q in orientations(&p, 200) {
            let c = [vec![x, y, z], q.clone()].concat();
            assert!(p.is_valid(&c), "box at {c:?} in the opening");
        }
        // Off centre by more than the clearance, an upright box hits the wall.
        let off = side / 2.0 - 0.25 + 0.02;
        assert!(!p.is_valid(&[x + off, y, z, 0.0, 0.0, 0.0, 1.0]));
        assert!(!p.is_valid(&[x, y - off, z, 0.0, 0.0, 0.0, 1.0]));
    }
}

#[test]
fn rigid_windows_are_square_and_widen_left_to_right() {
    let p = problem("rigid-windows");
    let windows = [(-7.25, 1.5), (-3.875, 1.75), (-0.75, 2.5), (3.25, 3.5)];
    for w in windows.windows(2) {
        assert!(
            w[0].0 < w[1].0 && w[0].1 < w[1].1,
            "left to right, 1.5 first"
        );
    }
    for (x, w) in windows {
        let edge = w / 2.0 - 0.5;
        assert!(p.is_valid(&[x, 0.0, 0.0]), "cube centred in the {w} window");
        assert!(p.is_valid(&[x + edge - 0.02, 0.0, 0.0]));
        assert!(
            !p.is_valid(&[x + edge + 0.02, 0.0, 0.0]),
            "window {w}: x edge"
        );
        // Square: the same edge in y, where the cube can reach it (|y| <= 0.5).
        if edge + 0.02 <= 0.5 {
            assert!(p.is_valid(&[x, edge - 0.02, 0.0]));
            assert!(!p.is_valid(&[x, edge + 0.02, 0.0]), "window {w}: y edge");
        }
    }
    // The wall is one cube thick: the cube just above it is free, just inside it is not.
    assert!(p.is_valid(&[5.5, 0.0, 1.01]));
    assert!(!p.is_valid(&[5.5, 0.0, 0.99]));
}

#[test]
fn rigid_maze_resembles_its_workspace() {
    // "its C-Space resembles the workspace, it has two clear free areas, the tunnels form a long
    // and narrow passage with dead ends, and the obstacle occupies the majority of the planning
    // space"; "x [-8,7], y [-16.5,16.5], and z [-9,11]".
    let p = problem("rigid-maze");
    let t = toml_of("rigid-maze");
    let bounds: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| floats(&t["bounds"][*a]))
        .collect();
    assert_eq!(
        bounds,
        [vec![-8.0, 7.0], vec![-16.5, 16.5], vec![-9.0, 11.0]]
    );
    // Two clear free areas, above and below the block: the robot turns freely in them.
    free_areas_hold_every_orientation(&p);
    // On the tunnels' centre lines most orientations are free: the C-space is the tunnels.
    let maze = common::maze_cells();
    assert!(
        maze.rooms.is_empty(),
        "no rooms: the robot turns in the tunnels"
    );
    let turns = orientations(&p, 200);
    let cells: Vec<[i32; 3]> = maze
        .main
        .iter()
        .chain(maze.dead.iter().flatten())
        .copied()
        .collect();
    let (mut free, mut tried) = (0, 0);
    for c in &cells {
        let at = maze.centre(*c);
        let here = turns
            .iter()
            .filter(|q| p.is_valid(&[at.to_vec(), q.to_vec()].concat()))
            .count();
        assert!(
            2 * here > turns.len(),
            "{here} of {} orientations free at {at:?}",
            turns.len()
        );
        free += here;
        tried += turns.len();
    }
    assert!(
        free as f64 > 0.9 * tried as f64,
        "{free} of {tried} free on the centre lines"
    );
    // Narrow: one cell wide. Beside a tunnel cell, where no tunnel is, the robot is in the block.
    let carved: std::collections::HashSet<[i32; 3]> = cells.iter().copied().collect();
    let mut solid = 0;
    for c in &maze.main {
        for a in 0..3 {
            for d in [-1, 1] {
                let mut n = *c;
                n[a] += d;
                let inside = (0..3).all(|k| {
                    let at = maze.centre(n)[k];
                    at > bounds[k][0] && at < bounds[k][1]
                }) && n[1] >= 0
                    && n[1] < 14;
                if carved.contains(&n) || !inside {
                    continue;
                }
                let at = maze.centre(n);
                assert!(
                    !p.is_valid(&[at.to_vec(), vec![0.0, 0.0, 0.0, 1.0]].concat()),
                    "{at:?}"
                );
                solid += 1;
            }
        }
    }
    assert!(solid > 40, "{solid} solid neighbours");
    // A long passage from the top free area to the bottom one, with dead ends.
    let main = &maze.main;
    assert!(main.len() > 20, "a long passage: {} cells", main.len());
    assert!(main
        .windows(2)
        .all(|w| (0..3).map(|a| (w[0][a] - w[1][a]).abs()).sum::<i32>() == 1));
    assert_eq!(
        (main[0][1], main[main.len() - 1][1]),
        (13, 0),
        "top to bottom"
    );
    assert!(maze.dead.len() >= 3, "dead ends");
    for d in &maze.dead {
        // A dead end leaves the main tunnel and ends blind: one cell on, the block again.
        assert!(main.contains(&d[0]));
        let (l, m) = (d[d.len() - 1], d[d.len() - 2]);
        let beyond: [i32; 3] = std::array::from_fn(|a| 2 * l[a] - m[a]);
        let at = maze.centre(beyond);
        assert!(!carved.contains(&beyond));
        assert!(
            !p.is_valid(&[at.to_vec(), vec![0.0, 0.0, 0.0, 1.0]].concat()),
            "beyond {l:?}"
        );
    }
    // The obstacle occupies most of the planning space: the boxes (disjoint) inside the bounds.
    let obstacles = boxes(&t["obstacles"]);
    let clipped = |(h, c): &([f64; 3], [f64; 3])| -> [[f64; 2]; 3] {
        std::array::from_fn(|a| {
            [
                (c[a] - h[a]).max(bounds[a][0]),
                (c[a] + h[a]).min(bounds[a][1]),
            ]
        })
    };
    let volume = |r: &[[f64; 2]; 3]| r.iter().map(|s| (s[1] - s[0]).max(0.0)).product::<f64>();
    let inside: Vec<_> = obstacles.iter().map(clipped).collect();
    for (i, a) in inside.iter().enumerate() {
        for b in &inside[i + 1..] {
            let overlap: [[f64; 2]; 3] =
                std::array::from_fn(|k| [a[k][0].max(b[k][0]), a[k][1].min(b[k][1])]);
            assert!(volume(&overlap) < 1e-9, "obstacles overlap");
        }
    }
    let total: f64 = bounds.iter().map(|s| s[1] - s[0]).product();
    let share = inside.iter().map(volume).sum::<f64>() / total;
    assert!(
        share > 0.5 && share < 0.75,
        "obstacles fill {share} of the bounds"
    );
    // The start-goal line crosses the block.
    let (s, g) = (p.start.clone().unwrap(), p.goal.clone().unwrap());
    assert!(!p.motion(&s, &g).success);
}

#[test]
fn rigid_maze_rod_has_free_areas_and_a_rod_that_must_align() {
    // The maze this project called rigid-maze until 2026-12-24, kept for what depends on it.
    let p = problem("rigid-maze-rod");
    // Two clear free areas, above and below the block: the rod turns freely in them.
    free_areas_hold_every_orientation(&p);
    // Every straight stretch of a tunnel (main or dead end) away from the rooms where it turns:
    // the rod along it is free, across it is not.
    let maze = common::maze_cells_of("rigid-maze-rod");
    let (main, rooms, dead) = (&maze.main, &maze.rooms, &maze.dead);
    assert!(main.len() > 20, "a long passage: {} cells", main.len());
    let size = maze.size;
    assert!(
        1.8 > size && 1.8 + 0.6 > size * std::f64::consts::SQRT_2,
        "a tunnel of section {size} lets the rod lie across it"
    );
    let near_room = |c: [i32; 3]| {
        rooms
            .iter()
            .any(|r| (0..3).map(|a| (r[a] - c[a]).abs()).sum::<i32>() <= 1)
    };
    // Quaternions putting the rod's long axis (x) along x, y and z.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let along = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, h, h], [0.0, -h, 0.0, h]];
    assert!(dead.len() >= 3, "dead ends");
    let mut straight = 0;
    for w in std::iter::once(main).chain(dead).flat_map(|t| t.windows(3)) {
        let axis = (0..3).find(|&a| w[0][a] != w[1][a]).unwrap();
        if (0..3).find(|&a| w[1][a] != w[2][a]) != Some(axis) || near_room(w[1]) {
            continue;
        }
        straight += 1;
        let at = maze.centre(w[1]);
        let cfg = |q: &[f64; 4]| [at.to_vec(), q.to_vec()].concat();
        assert!(
            p.is_valid(&cfg(&along[axis])),
            "rod along the tunnel at {at:?}"
        );
        for (a, q) in along.iter().enumerate() {
            if a != axis {
                assert!(!p.is_valid(&cfg(q)), "rod across the tunnel at {at:?}");
            }
        }
    }
    assert!(straight > 5, "{straight} straight stretches");
    // The start-goal line crosses the block.
    let (s, g) = (p.start.clone().unwrap(), p.goal.clone().unwrap());
    assert!(!p.motion(&s, &g).success);
}

#[test]
fn serial_spring_must_unfold_to_pass_above_the_wall() {
    let p = problem("serial-spring-98");
    let t = toml_of("serial-spring-98");
    let obstacles = boxes(&t["obstacles"]);
    let (wall, ceiling) = (obstacles[0], obstacles[1]);
    let top = wall.1[2] + wall.0[2];
    let gap = ceiling.1[2] - ceiling.0[2] - top;
    assert!(gap > 2.0 && gap < 50.0, "gap {gap}");
    // Neither spring fits the gap whichever way it turns: its narrowest width (over 2000
    // directions) is wider than the gap.
    let links = link_boxes(&t);
    for q in [p.start.clone().unwrap(), p.goal.clone().unwrap()] {
        let points: Vec<Vector> = placed_corners(&p, &links, &q)
            .iter()
            .flatten()
            .map(|w| Vector::new(w[0], w[1], w[2]))
            .collect();
        let dirs = orientations(&p, 2000);
        let narrowest = dirs
            .iter()
            .map(|d| {
                let m = matrix(d);
                let u = Vector::new(m[0][2], m[1][2], m[2][2]);
                let (lo, hi) = points.iter().fold((f64::MAX, f64::MIN), |(a, b), x| {
                    let v = x.dot(u);
                    (a.min(v), b.max(v))
                });
                hi - lo
            })
            .fold(f64::MAX, f64::min);
        assert!(
            narrowest > gap + 10.0,
            "a spring {narrowest} wide passes a {gap} gap"
        );
    }
    // Unfolded, the chain does fit through the gap: straight, level, across the wall.
    let mut straight = vec![-490.0, 0.0, top + gap / 2.0, 0.0, 0.0, 0.0, 1.0];
    straight.resize(p.start.as_ref().unwrap().len(), 0.0);
    assert!(p.is_valid(&straight), "the straight chain in the gap");
    straight[2] = top - 5.0;
    assert!(
        !p.is_valid(&straight),
        "the straight chain through the wall"
    );
}
