//! Motion-planning problems: a C-space, a robot, obstacles, start, goal and witness queries,
//! loaded from planscope TOML files or OMPL.app `.cfg` files.
//!
//! The API the planners and the analyzer use is small: [`Problem::is_valid`],
//! [`Problem::motion`] (a straight motion through the local planner), [`Problem::distance`],
//! [`Problem::interpolate`], [`Problem::sample`], [`Problem::clearance`] and
//! [`Problem::penetration`].

mod bundled;
mod ompl;
mod spec;

pub use bundled::{bundled, bundled_names};
pub use ompl::{ompl_resources, ompl_resources_or_skip, OMPL_RESOURCES_ENV, OMPL_RESOURCES_HOWTO};

use crate::collision::Checker;
use crate::cspace::{CSpace, Rotation};
use crate::error::{Error, Result};
use crate::local_planner::{LocalPlanner, Motion};
use parry3d_f64::math::{Pose, Rotation as Rot3, Vector};
use rand::Rng;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A named start-goal pair whose solution the planners try during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct WitnessQuery {
    /// Name (the problem's own start-goal pair is `start-goal`).
    pub name: String,
    /// Start configuration.
    pub start: Vec<f64>,
    /// Goal configuration.
    pub goal: Vec<f64>,
}

/// A ball in C-space (translation coordinates only) around the goal, for samples-to-goal metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalRegion {
    /// Centre (translation coordinates).
    pub center: Vec<f64>,
    /// Radius.
    pub radius: f64,
}

/// The files a problem was read from, embedded in logs so that a log alone is enough.
#[derive(Debug, Clone, Default)]
pub struct ProblemFiles {
    /// Name of the main file (e.g. `rigid-windows.toml`, `Twistycool.cfg`).
    pub main: String,
    /// Every file by its name relative to the main file's folder, the main file included.
    pub files: BTreeMap<String, Vec<u8>>,
}

/// A loaded problem.
#[derive(Clone)]
pub struct Problem {
    /// Problem name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The C-space.
    pub cspace: CSpace,
    /// Collision queries.
    pub checker: Checker,
    /// Start configuration, if given.
    pub start: Option<Vec<f64>>,
    /// Goal configuration, if given.
    pub goal: Option<Vec<f64>>,
    /// Witness queries (start-goal first when both are given).
    pub queries: Vec<WitnessQuery>,
    /// Default planner parameters for this problem, shared by every planner.
    pub planner_defaults: BTreeMap<String, f64>,
    /// Parameters of one planner on this problem (`[planner.NAME]`), by planner name: they win
    /// over [`Problem::planner_defaults`].
    pub planner_own: BTreeMap<String, BTreeMap<String, f64>>,
    /// The straight-line local planner with this problem's resolution.
    pub local_planner: LocalPlanner,
    /// Goal region, if given.
    pub goal_region: Option<GoalRegion>,
    /// Where the problem came from.
    pub files: ProblemFiles,
    /// Planar problems (robot in the z = 0 plane).
    pub planar: bool,
}

impl Problem {
    /// Loads a problem file (`.toml` or OMPL.app `.cfg`), reading meshes beside it.
    pub fn load(path: &Path) -> Result<Problem> {
        let p = Self::load_unchecked(path)?;
        p.check_endpoints(path)?;
        Ok(p)
    }

    /// Like [`Problem::open`], but a start or goal that is out of bounds or in collision is
    /// returned as a message instead of refusing the problem (for `planscope check`, which
    /// must be able to say what is wrong with it).
    pub fn open_lenient(name_or_path: &str) -> Result<(Problem, Vec<String>)> {
        if let Some(p) = bundled(name_or_path) {
            return p.map(|p| (p, Vec::new()));
        }
        let path = Self::existing(name_or_path)?;
        let p = Self::load_unchecked(path)?;
        let issues = p.endpoint_issues(path)?;
        Ok((p, issues))
    }

    fn existing(name_or_path: &str) -> Result<&Path> {
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(Error::problem(
                path,
                format!(
                    "no such problem file, and not a bundled problem (bundled: {})",
                    bundled_names().join(", ")
                ),
            ));
        }
        Ok(path)
    }

    fn load_unchecked(path: &Path) -> Result<Problem> {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let main = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .ok_or_else(|| Error::problem(path, "not a file name"))?;
        let read = |rel: &str| -> Result<Vec<u8>> {
            let p = dir.join(rel);
            crate::files::read_file(&p).map_err(|e| Error::io(p, e))
        };
        Self::from_source(&main, path, &read)
    }

    /// Loads a problem by bundled name or by path.
    pub fn open(name_or_path: &str) -> Result<Problem> {
        if let Some(p) = bundled(name_or_path) {
            return p;
        }
        Self::load(Self::existing(name_or_path)?)
    }

    /// Rebuilds a problem from embedded files (as read back from a log's attachments).
    pub fn from_files(files: &ProblemFiles) -> Result<Problem> {
        let read = |rel: &str| -> Result<Vec<u8>> {
            files
                .files
                .get(rel)
                .cloned()
                .ok_or_else(|| Error::problem(rel, "file not embedded with the problem"))
        };
        let p = Self::from_source(&files.main, Path::new(&files.main), &read)?;
        p.check_endpoints(Path::new(&files.main))?;
        Ok(p)
    }

    fn from_source(
        main: &str,
        shown: &Path,
        read: &dyn Fn(&str) -> Result<Vec<u8>>,
    ) -> Result<Problem> {
        let bytes = read(main).map_err(|e| match e {
            Error::Io { source, .. } => Error::io(shown, source),
            other => other,
        })?;
        let mut files = ProblemFiles {
            main: main.to_string(),
            files: BTreeMap::new(),
        };
        files.files.insert(main.to_string(), bytes.clone());
        let text = String::from_utf8(bytes).map_err(|_| Error::problem(shown, "not UTF-8 text"))?;
        let mut reader = |rel: &str| -> Result<Vec<u8>> {
            let data = read(rel)?;
            files.files.insert(rel.to_string(), data.clone());
            Ok(data)
        };
        let ext = shown.extension().and_then(|e| e.to_str()).unwrap_or("");
        let mut problem = match ext {
            "cfg" => ompl::parse(shown, &text, &mut reader)?,
            "toml" => spec::parse(shown, &text, &mut reader)?,
            other => {
                return Err(Error::problem(
                    shown,
                    format!("unknown problem format '.{other}' (expected .toml or .cfg)"),
                ))
            }
        };
        problem.files = files;
        Ok(problem)
    }

    fn check_endpoints(&self, path: &Path) -> Result<()> {
        match self.endpoint_issues(path)?.into_iter().next() {
            Some(issue) => Err(Error::problem(path, issue)),
            None => Ok(()),
        }
    }

    /// Starts and goals out of bounds or in collision, one message each; a start or goal of
    /// the wrong length is an error.
    fn endpoint_issues(&self, path: &Path) -> Result<Vec<String>> {
        let mut issues = Vec::new();
        for q in &self.queries {
            for (what, c) in [("start", &q.start), ("goal", &q.goal)] {
                if c.len() != self.cspace.coords() {
                    return Err(Error::problem(
                        path,
                        format!(
                            "query '{}': {what} has {} coordinates, the C-space has {} ({})",
                            q.name,
                            c.len(),
                            self.cspace.coords(),
                            self.cspace.coord_names().join(" ")
                        ),
                    ));
                }
                if !self.cspace.in_bounds(c) {
                    issues.push(format!("query '{}': {what} is out of bounds", q.name));
                } else if !self.is_valid(c) {
                    issues.push(format!("query '{}': {what} is in collision", q.name));
                }
            }
        }
        Ok(issues)
    }

    /// World poses of the robot's links at configuration `q` (base pose, then forward
    /// kinematics along the joints).
    pub fn placement(&self, q: &[f64], poses: &mut Vec<Pose>) {
        let (base, rest) = self.base_pose(q);
        self.checker.link_poses(base, &q[rest..], poses);
    }

    /// The base pose of `q`, and where its joint angles start.
    fn base_pose(&self, q: &[f64]) -> (Pose, usize) {
        let cs = &self.cspace;
        let t = cs.translation.len();
        let tr = Vector::new(q[0], q[1], if t > 2 { q[2] } else { 0.0 });
        let (rot, rest) = match cs.rotation {
            Rotation::None => (Rot3::IDENTITY, t),
            Rotation::So2 => (crate::trig::axis_angle(Vector::Z, q[t]), t + 1),
            Rotation::So3 => (
                Rot3::from_xyzw(q[t], q[t + 1], q[t + 2], q[t + 3]).normalize(),
                t + 4,
            ),
        };
        (Pose::from_parts(tr, rot), rest)
    }

    /// Whether the robot is one rigid body (no joints).
    pub(crate) fn is_rigid(&self) -> bool {
        self.checker.robot.joints.is_empty()
    }

    /// The pose of a rigid robot at `q`.
    pub(crate) fn rigid_pose(&self, q: &[f64]) -> Pose {
        self.base_pose(q).0
    }

    /// Whether a rigid robot placed at `pose` is collision-free: one check.
    pub(crate) fn rigid_free(&self, pose: &Pose) -> bool {
        !self.checker.collides(std::slice::from_ref(pose))
    }

    /// Whether `q` is within bounds and collision-free (one collision check when in bounds).
    pub fn is_valid(&self, q: &[f64]) -> bool {
        self.cspace.in_bounds(q) && self.collision_free(q)
    }

    /// Whether the robot at `q` (taken as within bounds) is collision-free: one check.
    pub fn collision_free(&self, q: &[f64]) -> bool {
        if self.is_rigid() {
            // Rigid bodies, the common case: no kinematic chain, no scratch buffer.
            return self.rigid_free(&self.rigid_pose(q));
        }
        POSES.with(|p| {
            let mut p = p.borrow_mut();
            self.placement(q, &mut p);
            !self.checker.collides(&p)
        })
    }

    /// Distance from the robot at `q` to the nearest obstacle, 0 in collision.
    pub fn clearance(&self, q: &[f64]) -> f64 {
        POSES.with(|p| {
            let mut p = p.borrow_mut();
            self.placement(q, &mut p);
            self.checker.clearance(&p)
        })
    }

    /// Every contact of the robot at `q` with the obstacles or itself (empty when free).
    pub fn contacts(&self, q: &[f64]) -> Vec<crate::collision::Contact> {
        POSES.with(|p| {
            let mut p = p.borrow_mut();
            self.placement(q, &mut p);
            self.checker.contacts(&p)
        })
    }

    /// Estimated penetration depth at `q`, 0 when free.
    pub fn penetration(&self, q: &[f64]) -> f64 {
        POSES.with(|p| {
            let mut p = p.borrow_mut();
            self.placement(q, &mut p);
            self.checker.penetration(&p)
        })
    }

    /// [`Problem::is_valid`] with the collision checks it made: one when `q` is within
    /// bounds, none otherwise. The count is returned rather than kept in the problem, so one
    /// problem serves many threads (`Problem: Sync`).
    pub fn check(&self, q: &[f64]) -> (bool, u64) {
        if !self.cspace.in_bounds(q) {
            return (false, 0);
        }
        (self.collision_free(q), 1)
    }

    /// Distance between configurations.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.cspace.distance(a, b)
    }

    /// Configuration a fraction `s` of the way from `a` to `b`.
    pub fn interpolate(&self, a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(a.len());
        self.cspace.interpolate(a, b, s, &mut out);
        out
    }

    /// A uniformly drawn configuration (not checked).
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.cspace.sample(rng)
    }

    /// Checks the straight motion from `a` to `b` with the problem's local planner.
    pub fn motion(&self, a: &[f64], b: &[f64]) -> Motion {
        self.local_planner.check(self, a, b)
    }

    /// [`Problem::motion`], given up (`Err`, with the checks spent) once `stop` says so; see
    /// [`crate::local_planner::LocalPlanner::check_until`].
    pub fn motion_until(
        &self,
        a: &[f64],
        b: &[f64],
        stop: impl FnMut() -> bool,
    ) -> Result<Motion, Motion> {
        self.local_planner.check_until(self, a, b, stop)
    }

    /// Path of the main file, for messages.
    pub fn source_path(&self) -> PathBuf {
        PathBuf::from(&self.files.main)
    }

    /// Number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.checker.world.count
    }

    /// Short description of the robot, e.g. `rigid body (so3)` or `chain of 5 links`.
    pub fn robot_kind(&self) -> String {
        let rot = match self.cspace.rotation {
            Rotation::None => "translating",
            Rotation::So2 => "SE(2)",
            Rotation::So3 => "SE(3)",
        };
        match self.checker.robot.links.len() {
            1 => format!("rigid body, {rot}"),
            n => format!("chain of {n} links, {rot} base"),
        }
    }
}

/// A problem is OMPL's state validity checker for its own C-space: bounds, then its robot
/// against its obstacles.
impl crate::validity::StateValidity for Problem {
    fn cspace(&self) -> &CSpace {
        &self.cspace
    }

    fn collision_free(&self, q: &[f64]) -> bool {
        Problem::collision_free(self, q)
    }

    fn is_valid(&self, q: &[f64]) -> bool {
        Problem::is_valid(self, q)
    }

    fn is_rigid(&self) -> bool {
        Problem::is_rigid(self)
    }

    fn rigid_free(&self, pose: &Pose) -> bool {
        Problem::rigid_free(self, pose)
    }
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("name", &self.name)
            .field("dof", &self.cspace.dof())
            .field("robot", &self.robot_kind())
            .field("obstacles", &self.obstacle_count())
            .finish_non_exhaustive()
    }
}

thread_local! {
    static POSES: std::cell::RefCell<Vec<Pose>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Motion steps a local-planner call may take at most: a resolution finer than the longest
/// possible motion's extent over this is refused, so no motion check runs (nearly) forever.
pub const MAX_STEPS_PER_MOTION: f64 = 1e6;

/// The longest workspace displacement any straight motion can make: the translation bounds'
/// diagonal plus the robot's reach times the largest rotation (half a turn of the base, every
/// joint across its range), as [`CSpace::motion_extent`] bounds it.
fn longest_motion(cs: &CSpace) -> f64 {
    let base = match cs.rotation {
        crate::cspace::Rotation::None => 0.0,
        _ => std::f64::consts::PI,
    };
    let joints: f64 = cs.joints.iter().map(|[lo, hi]| hi - lo).sum();
    cs.translation_diagonal() + cs.robot_radius * (base + joints)
}

/// Checks that the bounds, the robot's reach and the joint ranges are finite and that
/// `resolution` is positive, finite and no finer than the longest motion over
/// [`MAX_STEPS_PER_MOTION`].
pub(crate) fn check_resolution(path: &Path, cs: &CSpace, resolution: f64) -> Result<()> {
    let d = cs.translation_diagonal();
    if !d.is_finite() {
        return Err(Error::problem(
            path,
            "bounds: the diagonal of the translation bounds is not finite",
        ));
    }
    let longest = longest_motion(cs);
    if !longest.is_finite() {
        return Err(Error::problem(
            path,
            format!(
                "the robot's reach ({:e}) times its joint ranges is not finite",
                cs.robot_radius
            ),
        ));
    }
    let min = (longest / MAX_STEPS_PER_MOTION).max(1e-12);
    if !(resolution.is_finite() && resolution >= min) {
        return Err(Error::problem(
            path,
            format!(
                "local_planner.resolution = {resolution:e}: must be at least {min:e} (the longest motion, {longest:e}: the bounds' diagonal plus the robot's reach {:e} times its rotation ranges, over {MAX_STEPS_PER_MOTION:e}), or one motion check takes more than {MAX_STEPS_PER_MOTION:e} steps",
                cs.robot_radius
            ),
        ));
    }
    Ok(())
}

impl Problem {
    /// Refuses a local-planner `resolution` (a log's) under which one motion check of this
    /// problem could take more than [`MAX_STEPS_PER_MOTION`] steps.
    pub fn check_resolution(&self, resolution: f64) -> Result<()> {
        check_resolution(Path::new(&self.name), &self.cspace, resolution)
    }
}

/// Default local-planner resolution: 0.5 % of the diagonal of the translation bounds.
pub(crate) fn default_resolution(cs: &CSpace) -> f64 {
    (cs.translation_diagonal() * 0.005).max(1e-6)
}

#[cfg(test)]
mod sync_tests {
    /// Sweep workers share one loaded problem: it must stay `Sync` (no interior counters).
    #[test]
    fn a_problem_is_shared_between_threads() {
        fn shared<T: Sync + Send>() {}
        shared::<super::Problem>();
        let p = super::Problem::open("rigid-windows").unwrap();
        let q: Vec<f64> = p
            .cspace
            .coord_bounds()
            .iter()
            .map(|[lo, hi]| (lo + hi) / 2.0)
            .collect();
        let here = p.check(&q);
        let there = std::thread::scope(|s| s.spawn(|| p.check(&q)).join().unwrap());
        assert_eq!(here, there);
        assert_eq!(here.1, 1, "one check within bounds");
        let outside: Vec<f64> = q.iter().map(|x| x + 1e9).collect();
        assert_eq!(p.check(&outside), (false, 0), "none outside them");
    }
}
