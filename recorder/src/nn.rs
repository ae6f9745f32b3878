//! Nearest neighbours in the weighted C-space metric.
//!
//! Brute force: exact for any metric (rotations, wrapped angles, quaternions) and any dimension
//! from 2 to 103, with no trouble from duplicate coordinates. At the roadmap sizes of the seed
//! (a few thousand nodes) a linear scan is as fast as a metric tree; a tree is future work.

use crate::cspace::CSpace;

/// The `k` configurations of `points` nearest to `q` (ties broken by index), nearest first,
/// skipping indices for which `skip` is true.
pub fn k_nearest(
    cs: &CSpace,
    points: &[Vec<f64>],
    q: &[f64],
    k: usize,
    skip: impl Fn(usize) -> bool,
) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = points
        .iter()
        .enumerate()
        .filter(|(i, _)| !skip(*i))
        .map(|(i, p)| (i, cs.distance(p, q)))
        .collect();
    let by = |a: &(usize, f64), b: &(usize, f64)| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0));
    if all.len() > k {
        all.select_nth_unstable_by(k, by);
        all.truncate(k);
    }
    all.sort_by(by);
    all
}

/// The nearest configuration to `q` among those not skipped.
pub fn nearest(
    cs: &CSpace,
    points: &[Vec<f64>],
    q: &[f64],
    skip: impl Fn(usize) -> bool,
) -> Option<(usize, f64)> {
    k_nearest(cs, points, q, 1, skip).into_iter().next()
}
