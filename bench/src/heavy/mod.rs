//! Heavy OMPL.app-style problems, built here (none of OMPL.app's meshes is copied): a
//! piano of about 3,300 triangles moved through a furnished three-room apartment of about
//! 37,000, and a rod with spikes (long thin triangles on both sides) through a forest. Written
//! as `.cfg` files with Wavefront OBJ meshes in OMPL.app's format, so `planscope` loads them as
//! any OMPL.app problem and the FCL/OMPL peers get the same triangles. `planscope-bench fcl`
//! and `plan` include them beside OMPL.app's ten.

mod build;

use build::Mesh;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Folder the problems are written to (created if missing).
    #[arg(long, default_value = "target/heavy")]
    out: PathBuf,
}

/// The heavy problems' names, in the order they are written.
pub const NAMES: [&str; 2] = ["piano-apartment", "spiky-forest"];

pub fn run(a: Args) -> anyhow::Result<()> {
    for h in all() {
        let path = h.write(&a.out)?;
        println!(
            "{}: robot {} triangles ({:.0} % slivers), environment {} ({:.0} % slivers)",
            path.display(),
            h.robot.f.len(),
            100.0 * h.robot.sliver_share(),
            h.world.f.len(),
            100.0 * h.world.sliver_share()
        );
    }
    Ok(())
}

/// One heavy problem, built.
struct Heavy {
    name: &'static str,
    robot: Mesh,
    world: Mesh,
    ends: Ends,
}

/// Every heavy problem, in [`NAMES`]' order.
fn all() -> Vec<Heavy> {
    NAMES.iter().filter_map(|n| named(n)).collect()
}

/// The heavy problem called `name`, if there is one.
fn named(name: &str) -> Option<Heavy> {
    let (name, robot, world, ends) = match name {
        "piano-apartment" => (NAMES[0], piano(), apartment(), piano_ends()),
        "spiky-forest" => (NAMES[1], spiky_rod(), forest(), forest_ends()),
        _ => return None,
    };
    Some(Heavy {
        name,
        robot,
        world,
        ends,
    })
}

/// Writes every heavy problem into `dir`; returns their `.cfg` paths.
pub fn write_all(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    all().iter().map(|h| h.write(dir)).collect()
}

/// Writes the heavy problem called `name` into `dir` and returns its `.cfg` path; `None` if
/// no heavy problem has that name.
pub fn write_named(dir: &Path, name: &str) -> anyhow::Result<Option<PathBuf>> {
    named(name).map(|h| h.write(dir)).transpose()
}

/// Start, goal (translations; both unrotated) and the translation bounds.
struct Ends {
    start: [f64; 3],
    goal: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

/// The robot's mesh with its distinct vertices' mean at the origin (where OMPL.app puts the
/// robot's reference point), so the ends below are where the mesh's middle goes.
fn centred(m: &Mesh) -> Mesh {
    let mut seen = std::collections::BTreeSet::new();
    let mut sum = [0.0; 3];
    for p in &m.v {
        if seen.insert(p.map(f64::to_bits)) {
            for k in 0..3 {
                sum[k] += p[k];
            }
        }
    }
    let n = seen.len().max(1) as f64;
    let mean = sum.map(|s| s / n);
    Mesh {
        v: m.v
            .iter()
            .map(|p| [p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]])
            .collect(),
        f: m.f.clone(),
    }
}

impl Heavy {
    /// Writes the `.cfg` and its two OBJ meshes into `dir` (created if missing).
    fn write(&self, dir: &Path) -> anyhow::Result<PathBuf> {
        let (name, robot, world, e) = (self.name, &self.robot, &self.world, &self.ends);
        std::fs::create_dir_all(dir)?;
        let (r, w) = (format!("{name}_robot.obj"), format!("{name}_env.obj"));
        centred(robot).write_obj(&dir.join(&r))?;
        world.write_obj(&dir.join(&w))?;
        let mut cfg = format!(
            "# Written by planscope-bench heavy: {} robot and {} environment triangles.\n\
         [problem]\nname = {name}\nrobot = {r}\nworld = {w}\n",
            robot.f.len(),
            world.f.len()
        );
        for (which, p) in [("start", e.start), ("goal", e.goal)] {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                cfg += &format!("{which}.{axis} = {}\n", p[k]);
            }
            cfg += &format!(
                "{which}.theta = 0\n{which}.axis.x = 0\n{which}.axis.y = 0\n{which}.axis.z = 1\n"
            );
        }
        for (which, p) in [("min", e.lo), ("max", e.hi)] {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                cfg += &format!("volume.{which}.{axis} = {}\n", p[k]);
            }
        }
        cfg +=
            "\n[benchmark]\ntime_limit = 120.0\nrun_count = 7\n\n[planner]\nrrtconnect =\nprm =\n";
        let path = dir.join(format!("{name}.cfg"));
        std::fs::write(&path, cfg)?;
        Ok(path)
    }
}

/// An upright piano, 1.4 m wide: a finely tessellated case, 52 white and 36 black keys, four
/// legs (tall thin cylinders), a music desk and a fan-triangulated stool top.
fn piano() -> Mesh {
    let mut m = Mesh::default();
    m.boxed([-0.7, -0.3, -0.15], [0.7, 0.3, 0.5], 0.08);
    for i in 0..52 {
        let x = -0.65 + i as f64 * 0.025;
        m.boxed([x, -0.45, 0.02], [x + 0.023, -0.3, 0.05], 0.2);
    }
    for i in 0..36 {
        let x = -0.64 + i as f64 * 0.036;
        m.boxed([x, -0.4, 0.05], [x + 0.012, -0.3, 0.07], 0.2);
    }
    for (x, y) in [(-0.62, -0.22), (0.62, -0.22), (-0.62, 0.22), (0.62, 0.22)] {
        m.cylinder([x, y, -0.5], 0.035, 0.35, 40);
    }
    m.boxed([-0.4, -0.32, 0.5], [0.4, -0.28, 0.72], 0.08);
    m
}

/// Three rooms in a row (12 m x 8 m, 2.6 m high) joined by 1.2 m doorways at opposite ends of
/// the two inner walls, with tables, chairs, shelves, radiators of thin fins and plants of long
/// leaves.
fn apartment() -> Mesh {
    let mut m = Mesh::default();
    let (w, d, h) = (12.0, 8.0, 2.6);
    m.boxed([-0.2, -0.2, -0.1], [w + 0.2, d + 0.2, 0.0], 0.3);
    m.boxed([-0.2, -0.2, h], [w + 0.2, d + 0.2, h + 0.1], 0.5);
    m.boxed([-0.2, -0.2, 0.0], [0.0, d + 0.2, h], 0.3);
    m.boxed([w, -0.2, 0.0], [w + 0.2, d + 0.2, h], 0.3);
    m.boxed([0.0, -0.2, 0.0], [w, 0.0, h], 0.3);
    m.boxed([0.0, d, 0.0], [w, d + 0.2, h], 0.3);
    for (x, door) in [(4.0, 0.8), (8.0, 6.0)] {
        let (x0, x1) = (x - 0.06, x + 0.06);
        m.boxed([x0, 0.0, 0.0], [x1, door, h], 0.2);
        m.boxed([x0, door + 1.2, 0.0], [x1, d, h], 0.2);
        m.boxed([x0, door, 2.1], [x1, door + 1.2, h], 0.1);
    }
    // Round tables: fan tops (slivers) on a single leg.
    for (x, y) in [(1.1, 1.3), (6.0, 4.0), (10.6, 6.8)] {
        m.cylinder([x, y, 0.72], 0.5, 0.04, 120);
        m.cylinder([x, y, 0.0], 0.05, 0.72, 32);
    }
    // Chairs around the middle table.
    for k in 0..6 {
        let a = std::f64::consts::TAU * k as f64 / 6.0;
        let (x, y) = (6.0 + 0.85 * a.cos(), 4.0 + 0.85 * a.sin());
        m.boxed([x - 0.2, y - 0.2, 0.42], [x + 0.2, y + 0.2, 0.46], 0.05);
        for (dx, dy) in [(-0.17, -0.17), (0.17, -0.17), (-0.17, 0.17), (0.17, 0.17)] {
            m.cylinder([x + dx, y + dy, 0.0], 0.015, 0.42, 16);
        }
    }
    // Bookshelves against the long walls, four shelves each.
    for (x0, y0, y1) in [(0.4, 7.6, 7.95), (8.4, 0.05, 0.4)] {
        for s in 0..5 {
            let z = 0.4 * s as f64;
            m.boxed([x0, y0, z], [x0 + 3.0, y1, z + 0.02], 0.12);
        }
        for x in [x0, x0 + 1.5, x0 + 3.0] {
            m.boxed([x - 0.01, y0, 0.0], [x + 0.01, y1, 1.62], 0.05);
        }
    }
    // Radiators of thin fins under the windows of the outer walls.
    for (x0, y) in [(0.5, 0.05), (4.5, 7.85), (8.8, 7.85)] {
        for i in 0..40 {
            let x = x0 + i as f64 * 0.05;
            m.boxed([x, y, 0.1], [x + 0.008, y + 0.1, 0.7], 0.2);
        }
    }
    // Plants: pots with long thin leaves.
    for (x, y) in [
        (3.5, 0.5),
        (4.5, 0.4),
        (7.5, 7.5),
        (11.5, 0.5),
        (0.5, 4.0),
        (11.5, 4.0),
    ] {
        m.cylinder([x, y, 0.0], 0.15, 0.35, 48);
        for k in 0..60 {
            let a = std::f64::consts::TAU * k as f64 / 60.0;
            let tilt = 0.2 + 0.5 * ((k * 7) % 10) as f64 / 10.0;
            let axis = [0.5 * tilt * a.cos(), 0.5 * tilt * a.sin(), 0.9];
            m.spike([x, y, 0.35], axis, 0.01, 6);
        }
    }
    m
}

fn piano_ends() -> Ends {
    // The legs reach 0.5 m below the case's middle; the reference point sits a little above
    // that (the case's tessellation outweighs the legs), so 0.56 m clears the floor.
    Ends {
        start: [2.0, 5.0, 0.62],
        goal: [10.0, 2.5, 0.62],
        lo: [0.3, 0.3, 0.6],
        hi: [11.7, 7.7, 1.8],
    }
}

/// A 2 m rod of long thin triangles with 120 spikes along it and a hub.
fn spiky_rod() -> Mesh {
    let mut m = Mesh::default();
    let mut rod = Mesh::default();
    rod.cylinder([0.0, 0.0, -1.0], 0.03, 2.0, 48);
    // The rod lies along x.
    m.f.extend(rod.f.iter().copied());
    m.v.extend(rod.v.iter().map(|p| [p[2], p[1], p[0]]));
    for k in 0..120 {
        let x = -0.95 + 1.9 * k as f64 / 119.0;
        let a = 2.399_963 * k as f64;
        m.spike(
            [x, 0.0, 0.0],
            [0.0, 0.25 * a.cos(), 0.25 * a.sin()],
            0.012,
            8,
        );
    }
    m.boxed([-0.12, -0.12, -0.12], [0.12, 0.12, 0.12], 0.02);
    m
}

/// A 20 m x 20 m forest floor with trees (tall thin cones), hanging vines and grass blades
/// (single long thin triangles), placed by a seeded ChaCha RNG.
fn forest() -> Mesh {
    let mut m = Mesh::default();
    m.grid([0.0, 0.0, 0.0], [20.0, 0.0, 0.0], [0.0, 20.0, 0.0], 60, 60);
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    let mut trees: Vec<[f64; 2]> = Vec::new();
    let mut tries = 0;
    while trees.len() < 170 && tries < 100_000 {
        tries += 1;
        let p = [rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0];
        let near_end = |e: [f64; 2]| (p[0] - e[0]).hypot(p[1] - e[1]) < 1.6;
        if near_end([1.5, 1.5]) || near_end([18.5, 18.5]) {
            continue;
        }
        if trees.iter().all(|t| (t[0] - p[0]).hypot(t[1] - p[1]) > 1.1) {
            trees.push(p);
        }
    }
    for t in &trees {
        m.spike([t[0], t[1], 0.0], [0.0, 0.0, 3.2], 0.09, 24);
        // Vines from the canopy.
        for k in 0..12 {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            let top = [t[0] + 0.06 * a.cos(), t[1] + 0.06 * a.sin(), 2.9];
            m.spike(top, [0.3 * a.cos(), 0.3 * a.sin(), -0.9], 0.008, 4);
        }
    }
    for _ in 0..4000 {
        let (x, y) = (rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0);
        let a = rng.random::<f64>() * std::f64::consts::TAU;
        let b = m.v.len() as u32;
        m.v.extend([
            [x, y, 0.0],
            [x + 0.01 * a.cos(), y + 0.01 * a.sin(), 0.0],
            [x + 0.05 * a.sin(), y - 0.05 * a.cos(), 0.35],
        ]);
        m.f.push([b, b + 1, b + 2]);
    }
    m
}

fn forest_ends() -> Ends {
    Ends {
        start: [1.5, 1.5, 1.2],
        goal: [18.5, 18.5, 1.2],
        lo: [0.5, 0.5, 0.8],
        hi: [19.5, 19.5, 2.2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use planscope_recorder::Problem;

    /// Both problems load as OMPL.app problems, are as heavy as the issue asks (a robot of a few
    /// thousand triangles, an environment of tens of thousands, slivers included), and their
    /// start and goal are collision-free.
    #[test]
    fn heavy_problems_load_with_free_ends() {
        let dir = tempfile::tempdir().unwrap();
        for h in all() {
            let (robot, world) = (&h.robot, &h.world);
            assert!((2_000..6_000).contains(&robot.f.len()), "{}", robot.f.len());
            assert!(
                (15_000..60_000).contains(&world.f.len()),
                "{}",
                world.f.len()
            );
            assert!(robot.sliver_share() > 0.05, "{}", robot.sliver_share());
            assert!(world.sliver_share() > 0.05, "{}", world.sliver_share());
            let path = h.write(dir.path()).unwrap();
            let p = Problem::load(&path).unwrap();
            for q in [p.start.clone().unwrap(), p.goal.clone().unwrap()] {
                assert!(p.is_valid(&q), "{}: {q:?} collides", path.display());
            }
        }
        assert_eq!(all().len(), NAMES.len());
        assert!(write_named(dir.path(), "no-such").unwrap().is_none());
    }
}
