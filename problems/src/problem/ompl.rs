//! OMPL.app `.cfg` problems with their COLLADA meshes, under OMPL.app's conventions
//! (see `../shared/ompl-resources/NOTES.md`): Z_UP files turned Y-up, the robot's origin moved to
//! the mean of its distinct vertices (x and y only for 2D), SE(2) when only `theta` is given,
//! else SE(3) from `theta` about `axis`.

use super::{Problem, ProblemFiles, WitnessQuery};
use crate::collision::{trimesh_shape, Checker, Link, Robot, World, WorldMesh};
use crate::cspace::{CSpace, Metric, Rotation};
use crate::error::{Error, Result};
use crate::local_planner::LocalPlanner;
use crate::mesh;
use parry3d_f64::math::Vector;
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

/// The environment variable naming OMPL.app's `resources` folder (the one holding `2D/` and
/// `3D/`), for the tests, benchmarks and CI checks that use OMPL.app's problems.
pub const OMPL_RESOURCES_ENV: &str = "PLANSCOPE_OMPL_RESOURCES";

/// How to get OMPL.app's problems, for messages that need them.
pub const OMPL_RESOURCES_HOWTO: &str = "OMPL.app's problems are not in this repository: \
    `git clone --depth 1 https://github.com/ompl/omplapp` and set \
    PLANSCOPE_OMPL_RESOURCES=<that clone>/resources (or place them at ../shared/ompl-resources \
    beside this clone)";

/// Where OMPL.app's `resources` folder is: `$PLANSCOPE_OMPL_RESOURCES` when set, else
/// `shared/ompl-resources` beside `workspace` (the repository's folder), which may not exist.
pub fn ompl_resources(workspace: &std::path::Path) -> std::path::PathBuf {
    match std::env::var_os(OMPL_RESOURCES_ENV) {
        Some(d) if !d.is_empty() => d.into(),
        _ => workspace.join("../shared/ompl-resources"),
    }
}

/// For tests that need OMPL.app's problems: the folder, or `None` after a line on stderr
/// saying `test` is skipped and how to get them (written to stderr itself, which the test
/// harness does not capture, so it shows). Under `CI` a missing folder panics: there the
/// problems are always beside the clone, and a skip would pass for a success.
pub fn ompl_resources_or_skip(
    workspace: &std::path::Path,
    test: &str,
) -> Option<std::path::PathBuf> {
    use std::io::Write;
    let d = ompl_resources(workspace);
    if d.is_dir() {
        return Some(d);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is missing (CI=true): {OMPL_RESOURCES_HOWTO}",
        d.display()
    );
    let _ = writeln!(
        std::io::stderr(),
        "skipping {test}: {} is missing. {OMPL_RESOURCES_HOWTO}",
        d.display()
    );
    None
}

/// `section.key` -> (value, line). Repeated keys keep the first value, as OMPL.app's reader
/// tolerates repeats.
fn parse_ini(path: &Path, text: &str) -> Result<BTreeMap<String, (String, usize)>> {
    let mut out = BTreeMap::new();
    let mut section = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with(';') {
            continue;
        }
        if let Some(s) = line.strip_prefix('[') {
            let name = s.strip_suffix(']').ok_or_else(|| {
                Error::problem(path, format!("line {}: unclosed section header", i + 1))
            })?;
            section = name.trim().to_string();
            continue;
        }
        let (k, v) = line
            .split_once('=')
            .ok_or_else(|| Error::problem(path, format!("line {}: expected key = value", i + 1)))?;
        out.entry(format!("{section}.{}", k.trim()))
            .or_insert((v.trim().to_string(), i + 1));
    }
    Ok(out)
}

/// OMPL's default longest valid segment, as a fraction of the space's extent.
pub const OMPL_RESOLUTION: f64 = 0.01;
/// OMPL's default range of its tree planners (`configurePlannerRange`), the same way.
pub const OMPL_RANGE: f64 = 0.2;

fn is_dae(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"))
}

/// The mean of a mesh's distinct vertex positions.
fn distinct_mean(m: &mesh::Mesh) -> Vector {
    let distinct: HashSet<[u64; 3]> = m
        .triangles
        .iter()
        .flatten()
        .map(|i| m.vertices[*i as usize])
        .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
        .collect();
    let mut mean = Vector::ZERO;
    for k in &distinct {
        mean += Vector::new(
            f64::from_bits(k[0]),
            f64::from_bits(k[1]),
            f64::from_bits(k[2]),
        );
    }
    mean / distinct.len().max(1) as f64
}

pub(super) fn parse(
    path: &Path,
    text: &str,
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>>,
) -> Result<Problem> {
    let ini = parse_ini(path, text)?;
    let get = |k: &str| ini.get(&format!("problem.{k}"));
    let num = |k: &str| -> Result<Option<f64>> {
        match get(k) {
            None => Ok(None),
            Some((v, line)) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    Error::problem(
                        path,
                        format!("line {line}: problem.{k} = '{v}' is not a finite number"),
                    )
                }),
        }
    };
    let need = |k: &str| -> Result<f64> {
        num(k)?.ok_or_else(|| Error::problem(path, format!("[problem] {k}: missing")))
    };
    let file = |k: &str| -> Result<String> {
        get(k)
            .map(|(v, _)| v.clone())
            .ok_or_else(|| Error::problem(path, format!("[problem] {k}: missing")))
    };
    let robot_file = file("robot")?;
    let world_file = file("world")?;
    let planar = num("start.z")?.is_none() && num("start.axis.x")?.is_none();
    let robot_bytes = read(&robot_file)?;
    let robot_path = Path::new(&robot_file);
    // OMPL.app puts the robot's origin at the mean of the vertices assimp imports (see
    // `collada::Collada::vertex_mean`); other formats: the mean of the distinct positions.
    let (mut robot_mesh, assimp_mean) = if is_dae(robot_path) {
        let c = crate::mesh::collada::parse(robot_path, &String::from_utf8_lossy(&robot_bytes))?;
        mesh::check_mesh(robot_path, &c.mesh)?;
        (c.mesh, c.vertex_mean)
    } else {
        (mesh::parse(robot_path, &robot_bytes)?, None)
    };
    let world_mesh = mesh::parse(Path::new(&world_file), &read(&world_file)?)?;
    let mut mean = assimp_mean.unwrap_or_else(|| distinct_mean(&robot_mesh));
    if planar {
        mean.z = 0.0;
    }
    robot_mesh.vertices.iter_mut().for_each(|v| *v -= mean);
    // Surfaces, as FCL treats meshes in OMPL.app.
    let robot_shape = trimesh_shape(&robot_mesh, false)
        .map_err(|_| Error::problem(robot_path, "robot mesh could not be built"))?;
    let world_shape = trimesh_shape(&world_mesh, false)
        .map_err(|_| Error::problem(Path::new(&world_file), "world mesh could not be built"))?;
    let robot = Robot {
        links: vec![Link {
            shape: robot_shape,
            probe: robot_mesh.vertices[0],
            radius: robot_mesh.radius(),
        }],
        joints: vec![],
    };
    let world = World {
        primitives: None,
        meshes: vec![WorldMesh {
            shape: world_shape,
            solid: false,
            name: world_file.clone(),
        }],
        count: 1,
        primitive_names: Vec::new(),
    };
    let axes: &[&str] = if planar {
        &["x", "y"]
    } else {
        &["x", "y", "z"]
    };
    let mut translation = Vec::new();
    for a in axes {
        let (lo, hi) = (
            need(&format!("volume.min.{a}"))?,
            need(&format!("volume.max.{a}"))?,
        );
        if lo > hi {
            return Err(Error::problem(
                path,
                format!("volume.{{min,max}}.{a}: bounds are inverted ([{lo}, {hi}])"),
            ));
        }
        translation.push([lo, hi]);
    }
    let state = |which: &str| -> Result<Vec<f64>> {
        let mut q: Vec<f64> = axes
            .iter()
            .map(|a| need(&format!("{which}.{a}")))
            .collect::<Result<_>>()?;
        let theta = num(&format!("{which}.theta"))?.unwrap_or(0.0);
        if planar {
            q.push(theta);
        } else {
            let axis = Vector::new(
                num(&format!("{which}.axis.x"))?.unwrap_or(1.0),
                num(&format!("{which}.axis.y"))?.unwrap_or(0.0),
                num(&format!("{which}.axis.z"))?.unwrap_or(0.0),
            );
            let axis = if axis.length() > 0.0 {
                axis.normalize()
            } else {
                Vector::X
            };
            let s = (theta / 2.0).sin();
            q.extend([axis.x * s, axis.y * s, axis.z * s, (theta / 2.0).cos()]);
        }
        Ok(q)
    };
    let (start, goal) = (state("start")?, state("goal")?);
    let cspace = CSpace {
        translation,
        rotation: if planar { Rotation::So2 } else { Rotation::So3 },
        joints: vec![],
        metric: Metric::SCALED_DEFAULT,
        robot_radius: robot.radius(),
    };
    // OMPL's conventions, so that both do the same work: motions checked every 1 % and trees
    // grown by at most 20 % of the longest extent (OMPL's SE(n) extent adds the rotation's
    // pi/2 to the translation's diagonal, a rounding at OMPL.app's scales).
    let resolution = (OMPL_RESOLUTION * cspace.translation_diagonal()).max(1e-6);
    super::check_resolution(path, &cspace, resolution)?;
    let name = get("name").map(|(v, _)| v.clone()).unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    Ok(Problem {
        description: format!("OMPL.app problem {name}"),
        name,
        cspace,
        checker: Checker::new(robot, world),
        start: Some(start.clone()),
        goal: Some(goal.clone()),
        queries: vec![WitnessQuery {
            name: "start-goal".into(),
            start,
            goal,
        }],
        planner_defaults: BTreeMap::from([("q".to_string(), OMPL_RANGE)]),
        planner_own: BTreeMap::new(),
        local_planner: LocalPlanner { resolution },
        goal_region: None,
        files: ProblemFiles::default(),
        planar,
    })
}
