//! Nearest-neighbour queries of planscope's index beside OMPL's GNAT on the same points: this
//! side writes the points and queries, runs the C++ peer (`bench/ompl/build.sh` builds it
//! against Debian's libompl-dev), and times its own index on the same files, alternating.
//!
//! Each side uses its own metric (OMPL's SE(3) distance is the sum of the translation distance
//! and the quaternion angle; planscope's the weighted l2 combination): the work per distance is
//! alike, and both answer exactly.

use super::peers::{self, median};
use super::time;
use anyhow::{bail, Context};
use planscope_problems::cspace::{CSpace, Metric, Rotation};
use planscope_problems::nn::NnIndex;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Point counts.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    points: Vec<usize>,
    /// Spaces: se3, se2, r6.
    #[arg(long, value_delimiter = ',', default_value = "se3,se2,r6")]
    space: Vec<String>,
    /// Queries per round.
    #[arg(long, default_value_t = 2000)]
    queries: usize,
    /// k of the k-nearest query.
    #[arg(long, default_value_t = 10)]
    k: usize,
    /// Rounds (alternating the two sides); medians are reported.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// The OMPL peer built by bench/ompl/build.sh.
    #[arg(long, default_value = "target/ompl-peers/nn_gnat")]
    peer: PathBuf,
}

fn space(name: &str) -> anyhow::Result<CSpace> {
    let (t, rotation, joints) = match name {
        "se3" => (3, Rotation::So3, 0),
        "se2" => (2, Rotation::So2, 0),
        "r6" => (6, Rotation::None, 0),
        other => bail!("--space {other}: expected se3, se2 or r6"),
    };
    Ok(CSpace {
        translation: vec![[-10.0, 10.0]; t],
        rotation,
        joints: vec![[-10.0, 10.0]; joints],
        metric: Metric::SCALED_DEFAULT,
        robot_radius: 1.0,
    })
}

fn write_points(path: &std::path::Path, pts: &[Vec<f64>]) -> anyhow::Result<()> {
    let mut s = String::new();
    for p in pts {
        for (i, x) in p.iter().enumerate() {
            let _ = write!(s, "{}{x:?}", if i > 0 { " " } else { "" });
        }
        s.push('\n');
    }
    std::fs::write(path, s).with_context(|| format!("{}", path.display()))
}

/// ns per add, nearest, k-nearest and range query of the peer.
fn peer(a: &Args, name: &str, files: &[PathBuf; 2], r: usize) -> anyhow::Result<[f64; 4]> {
    let (k, r) = (a.k.to_string(), r.to_string());
    let args = [
        name.as_ref(),
        files[0].as_os_str(),
        files[1].as_os_str(),
        k.as_ref(),
        r.as_ref(),
    ];
    let text = peers::run(&a.peer, &args)?;
    let mut v = [0.0; 4];
    for (i, line) in text.lines().take(4).enumerate() {
        v[i] = line.split_whitespace().nth(1).unwrap_or("0").parse()?;
    }
    Ok(v)
}

/// ns per add, nearest, k-nearest and range query of planscope's index, and the range hits.
fn ours(cs: &CSpace, pts: &[Vec<f64>], qs: &[Vec<f64>], k: usize, r: usize) -> ([f64; 4], usize) {
    let mut ix = NnIndex::new();
    let (t_add, _) = time(|| {
        for i in 0..pts.len() {
            ix.insert(cs, pts, i);
        }
    });
    let per = |d: std::time::Duration, n: usize| d.as_nanos() as f64 / n as f64;
    let (t1, _) = time(|| {
        qs.iter()
            .map(|q| ix.k_nearest(cs, pts, q, 1, |_| false)[0].1)
            .sum::<f64>()
    });
    let (tk, _) = time(|| {
        qs.iter()
            .map(|q| ix.k_nearest(cs, pts, q, k, |_| false).len())
            .sum::<usize>()
    });
    let r = ix
        .k_nearest(cs, pts, &qs[0], r, |_| false)
        .last()
        .map_or(0.0, |c| c.1);
    let (tr, hits) = time(|| qs.iter().map(|q| ix.within(cs, pts, q, r).len()).sum());
    (
        [
            per(t_add, pts.len()),
            per(t1, qs.len()),
            per(tk, qs.len()),
            per(tr, qs.len()),
        ],
        hits,
    )
}

/// The range query's radius: that of query 0's this many nearest points.
const RANGE_POINTS: usize = 20;

pub fn run(a: Args) -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    println!("| space | points | query | planscope ns | OMPL GNAT ns | ratio |");
    println!("|---|---|---|---|---|---|");
    for name in &a.space {
        let cs = space(name)?;
        let omp = if name == "r6" { "rn" } else { name.as_str() };
        for &n in &a.points {
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            let pts: Vec<Vec<f64>> = (0..n).map(|_| cs.sample(&mut rng)).collect();
            let qs: Vec<Vec<f64>> = (0..a.queries).map(|_| cs.sample(&mut rng)).collect();
            let files = [dir.path().join("p.txt"), dir.path().join("q.txt")];
            write_points(&files[0], &pts)?;
            write_points(&files[1], &qs)?;
            // Each side's range query asks for the radius of query 0's 20 nearest points in
            // its own metric, so both return about as many points.
            let r = RANGE_POINTS;
            let (mut mine, mut theirs) = (vec![Vec::new(); 4], vec![Vec::new(); 4]);
            for _ in 0..a.rounds {
                let (m, _) = ours(&cs, &pts, &qs, a.k, r);
                let t = peer(&a, omp, &files, r)?;
                for i in 0..4 {
                    mine[i].push(m[i]);
                    theirs[i].push(t[i]);
                }
            }
            for (i, q) in ["add", "nearest", "k-nearest", "range"].iter().enumerate() {
                let (m, t) = (median(&mut mine[i]), median(&mut theirs[i]));
                let q = if *q == "k-nearest" {
                    format!("{}-nearest", a.k)
                } else {
                    q.to_string()
                };
                println!("| {name} | {n} | {q} | {m:.0} | {t:.0} | {:.2} |", m / t);
            }
        }
    }
    Ok(())
}
