//! What the benchmarks against OMPL and FCL share: running a C++ peer of `bench/ompl/`, the
//! files they read, and medians of plain numbers.

use anyhow::{bail, Context};
use parry3d_f64::shape::Shape;
use std::ffi::OsStr;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Runs `peer` with `args` and returns its stdout; a missing peer says how to build it.
pub fn run(peer: &Path, args: &[&OsStr]) -> anyhow::Result<String> {
    let out = Command::new(peer)
        .args(args)
        .output()
        .with_context(|| format!("{} (build it with bench/ompl/build.sh)", peer.display()))?;
    if !out.status.success() {
        bail!(
            "{}: {}",
            peer.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Writes a mesh shape's triangles, three `x y z` lines each; returns the triangle count.
pub fn write_triangles(shape: &dyn Shape, out: &Path) -> anyhow::Result<usize> {
    let Some(tm) = shape.as_trimesh() else {
        bail!("not a triangle mesh");
    };
    let mut s = String::new();
    for t in tm.triangles() {
        for v in [t.a, t.b, t.c] {
            let _ = writeln!(s, "{:?} {:?} {:?}", v.x, v.y, v.z);
        }
    }
    std::fs::write(out, s).with_context(|| format!("{}", out.display()))?;
    Ok(tm.indices().len())
}

/// The median (the mean of the two middle values for an even count).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}
