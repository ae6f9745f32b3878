//! Collision checks per second on OMPL.app's meshes, planscope beside FCL (the C++ peer
//! `fcl_checks`, built by `bench/ompl/build.sh` against Debian's libfcl-dev) on the same
//! triangles and the same robot poses: this side writes both, then alternates the two.
//! FCL's side is what OMPL.app's FCLStateValidityChecker does per state (one `fcl::collide`
//! of `BVHModel<OBBRSS>`s); planscope's is `Problem::collision_free` (pose from the state,
//! check counting, the world query).

use super::peers::{self, median, write_triangles};
use super::time;
use anyhow::Context;
use parry3d_f64::math::Pose;
use planscope_recorder::Problem;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// OMPL.app problems (.cfg); default: every one under --ompl, then the heavy problems of
    /// `planscope-bench heavy` (written to a temporary folder).
    #[arg(long)]
    problem: Vec<PathBuf>,
    /// OMPL.app resources folder.
    #[arg(long, default_value = "../shared/ompl-resources")]
    ompl: PathBuf,
    /// States per problem.
    #[arg(long, default_value_t = 2000)]
    states: usize,
    /// Rounds (alternating the two sides); medians are reported.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// The FCL peer built by bench/ompl/build.sh.
    #[arg(long, default_value = "target/ompl-peers/fcl_checks")]
    peer: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut problems = a.problem.clone();
    if problems.is_empty() {
        for d in ["2D", "3D"] {
            let dir = a.ompl.join(d);
            let rd = std::fs::read_dir(&dir).with_context(|| format!("{}", dir.display()))?;
            let mut v: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "cfg"))
                .collect();
            v.sort();
            problems.extend(v);
        }
    }
    let dir = tempfile::tempdir()?;
    if a.problem.is_empty() {
        problems.extend(super::heavy::write_all(&dir.path().join("heavy"))?);
    }
    println!("| problem | robot / world triangles | states | load s | checks/s planscope | checks/s FCL | planscope/FCL | collisions (both) |");
    println!("|---|---|---|---|---|---|---|---|");
    for path in &problems {
        let (load, p) = time(|| Problem::load(path));
        let p = p?;
        let name = p.name.clone();
        let [robot, world] = [dir.path().join("r.txt"), dir.path().join("w.txt")];
        let nr = write_triangles(p.checker.robot.links[0].shape.as_ref(), &robot)?;
        let nw = write_triangles(p.checker.world.meshes[0].shape.as_ref(), &world)?;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let uniform: Vec<Vec<f64>> = (0..a.states).map(|_| p.sample(&mut rng)).collect();
        // Collision-free states are the expensive ones (no early exit) and most of what a
        // planner checks along its motions; the first `states` free samples, bounded tries.
        let free: Vec<Vec<f64>> = (0..200 * a.states)
            .map(|_| p.sample(&mut rng))
            .filter(|q| p.collision_free(q))
            .take(a.states)
            .collect();
        for (set, states) in [("uniform", &uniform), ("free", &free)] {
            if states.is_empty() {
                continue;
            }
            let sides = Sides {
                robot: &robot,
                world: &world,
                poses: &dir.path().join("p.txt"),
                pairs: nr * nw,
            };
            let (o, t, hits_ours, hits_fcl) = sides.rates(&a, &p, states)?;
            println!(
                "| {name} | {nr} / {nw} | {set} {} | {:.2} | {o:.0} | {t:.0} | {:.2} | {hits_ours} / {hits_fcl} |",
                states.len(),
                load.as_secs_f64(),
                o / t
            );
        }
    }
    Ok(())
}

/// The files both sides read for one problem, and its triangle pairs (robot x world).
struct Sides<'a> {
    robot: &'a std::path::Path,
    world: &'a std::path::Path,
    poses: &'a std::path::Path,
    pairs: usize,
}

impl Sides<'_> {
    /// Checks per second of planscope and of FCL on `states` (medians of `a.rounds`
    /// alternating rounds), and the collisions each found.
    fn rates(
        &self,
        a: &Args,
        p: &Problem,
        states: &[Vec<f64>],
    ) -> anyhow::Result<(f64, f64, usize, usize)> {
        let mut poses_txt = String::new();
        let mut poses: Vec<Pose> = Vec::new();
        for q in states {
            p.placement(q, &mut poses);
            let (t, r) = (poses[0].translation, poses[0].rotation);
            let _ = writeln!(
                poses_txt,
                "{:?} {:?} {:?} {:?} {:?} {:?} {:?}",
                t.x, t.y, t.z, r.x, r.y, r.z, r.w
            );
        }
        std::fs::write(self.poses, poses_txt)?;
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        let (mut hits_ours, mut hits_fcl) = (0, 0);
        // Enough repetitions for ~0.2 s a side.
        let reps = 1 + 200_000 / (states.len() * (1 + self.pairs / 100_000)).max(1);
        let reps_text = reps.to_string();
        for _ in 0..a.rounds {
            let (d, h) = time(|| {
                let mut h = 0;
                for _ in 0..reps {
                    h = states.iter().filter(|q| !p.collision_free(q)).count();
                }
                h
            });
            hits_ours = h;
            ours.push((reps * states.len()) as f64 / d.as_secs_f64());
            let args = [
                self.robot.as_os_str(),
                self.world.as_os_str(),
                self.poses.as_os_str(),
                reps_text.as_ref(),
            ];
            let text = peers::run(&a.peer, &args)?;
            let mut it = text.split_whitespace();
            theirs.push(it.next().unwrap_or("0").parse()?);
            hits_fcl = it.next().unwrap_or("0").parse()?;
        }
        Ok((median(&mut ours), median(&mut theirs), hits_ours, hits_fcl))
    }
}
