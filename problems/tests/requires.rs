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

/// The widest horizontal slice (x or y extent of its bounding box) of a union of boxes turned
/// by `m`, over slices every `step` in z.
fn widest_slice(parts: &[([f64; 3], [f64; 3])], m: &[[f64; 3]; 3], step: f64) -> f64 {
    let corners: Vec<[[f64; 3]; 8]> = parts
        .iter()
        .map(|(h, c)| {
            std::array::from_fn(|i| {
                let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
                rotate(
                    m,
                    [c[0] + s(0) * h[0], c[1] + s(1) * h[1], c[2] + s(2) * h[2]],
                )
            })
        })
        .collect();
    let (lo, hi) = corners
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[2]), b.max(p[2])));
    let mut widest: f64 = 0.0;
    let mut z = lo;
    while z <= hi {
        let mut ext = [[f64::MAX, f64::MIN]; 2];
        for c in &corners {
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
            widest = widest.max(ext[0][1] - ext[0][0]).max(ext[1][1] - ext[1][0]);
        }
        z += step;
    }
    widest
}

#[test]
fn rigid_hook_has_no_path_at_any_fixed_orientation() {
    // Translating at a fixed orientation, every height of the hook passes the wall's mid-plane,
    // where only the square opening is free: every horizontal slice must fit in the opening.
    let t = toml_of("rigid-hook");
    let hook = boxes(&t["robot"]["links"][0]["shapes"]);
    assert_eq!(hook.len(), 3, "the J is a shaft, a foot and a tip");
    // Each wall is four boxes; the two above and below the opening are as wide as it.
    let walls = boxes(&t["obstacles"]);
    let opening = walls
        .iter()
        .map(|(h, _)| 2.0 * h[0])
        .fold(f64::MAX, f64::min);
    assert!(
        opening > 16.0,
        "the 8 x 8 shaft must fit, and the foot's 8 x 8 section"
    );
    assert!(opening < 24.0, "the foot (24 long) must not fit lying flat");
    let p = problem("rigid-hook");
    let mut family = orientations(&p, 400);
    family.push(vec![0.0, 0.0, 0.0, 1.0]);
    for axis in 0..3 {
        for quarter in 1..4 {
            let a = quarter as f64 * std::f64::consts::FRAC_PI_4;
            let mut q = vec![0.0, 0.0, 0.0, a.cos()];
            q[axis] = a.sin();
            family.push(q);
        }
    }
    for q in &family {
        let w = widest_slice(&hook, &matrix(q), 0.25);
        assert!(
            w > opening,
            "at orientation {q:?} every slice of the hook fits the {opening} opening (widest {w})"
        );
    }
    // The straight line at the identity orientation is blocked: translation alone does not pass.
    let (s, g) = (p.start.clone().unwrap(), p.goal.clone().unwrap());
    assert!(!p.motion(&s, &g).success);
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
fn rigid_maze_has_free_areas_and_a_rod_that_must_align() {
    let p = problem("rigid-maze");
    // Two clear free areas, above and below the block: the rod turns freely in them.
    for y in [14.0, -14.0] {
        for q in orientations(&p, 200) {
            let c = [vec![-0.5, y, 1.0], q].concat();
            assert!(p.is_valid(&c), "rod at {c:?} in a free area");
        }
    }
    // Every straight stretch of a tunnel (main or dead end) away from the rooms where it turns:
    // the rod along it is free, across it is not.
    let maze = common::maze_cells();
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
    let links: Vec<_> = t["robot"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| boxes(&l["shapes"])[0])
        .collect();
    let mut poses = Vec::new();
    for q in [p.start.clone().unwrap(), p.goal.clone().unwrap()] {
        p.placement(&q, &mut poses);
        let mut points = Vec::new();
        for (pose, (h, c)) in poses.iter().zip(&links) {
            for i in 0..8 {
                let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
                let local = Vector::new(c[0] + s(0) * h[0], c[1] + s(1) * h[1], c[2] + s(2) * h[2]);
                points.push(pose.rotation * local + pose.translation);
            }
        }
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
