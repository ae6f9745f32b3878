//! Nearest neighbours in the weighted C-space metric.
//!
//! [`NnIndex`] is a forest of vantage-point trees grown by doubling (Bentley-Saxe): new points
//! wait in a small buffer that is scanned linearly; a full buffer becomes a tree, and trees of
//! equal size are rebuilt into one. VP-trees need only the triangle inequality, which the
//! C-space distance satisfies (an l2 combination of the Euclidean, circle and quaternion-angle
//! metrics), so they are exact for rotations, wrapped angles and any dimension. Results equal
//! [`k_nearest`]'s brute force exactly, ties broken by index. In high dimension or on few points
//! a metric tree prunes little and the linear scan is faster, so the index falls back to it
//! there.

use crate::cspace::CSpace;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The `k` configurations of `points` nearest to `q` (ties broken by index), nearest first,
/// skipping indices for which `skip` is true. Brute force.
pub fn k_nearest(
    cs: &CSpace,
    points: &[Vec<f64>],
    q: &[f64],
    k: usize,
    skip: impl Fn(usize) -> bool,
) -> Vec<(usize, f64)> {
    brute_force(cs, points, 0..points.len(), q, k, skip)
}

/// The `k` of `ids` nearest to `q`, by distance then index.
fn brute_force(
    cs: &CSpace,
    points: &[Vec<f64>],
    ids: impl Iterator<Item = usize>,
    q: &[f64],
    k: usize,
    skip: impl Fn(usize) -> bool,
) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = ids
        .filter(|&i| !skip(i))
        .map(|i| (i, cs.distance(&points[i], q)))
        .collect();
    let by = |a: &(usize, f64), b: &(usize, f64)| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0));
    if all.len() > k {
        all.select_nth_unstable_by(k, by);
        all.truncate(k);
    }
    all.sort_by(by);
    all
}

/// Below this many points, or above this many coordinates, the index scans linearly.
const MIN_TREE_POINTS: usize = 64;
const MAX_TREE_COORDS: usize = 16;
/// Points waiting for a tree.
const BUFFER: usize = 64;
const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct VpNode {
    point: u32,
    /// Median distance from `point` of the points below it: inner ones are at most `mu` away.
    mu: f64,
    inner: u32,
    outer: u32,
}

#[derive(Debug, Clone, Default)]
struct VpTree {
    nodes: Vec<VpNode>,
    /// The nodes' configurations, `dim` numbers each in node order: a search reads them in
    /// sequence instead of chasing one allocation per point.
    coords: Vec<f64>,
    dim: usize,
    root: u32,
    len: usize,
}

impl VpTree {
    fn coords_of(&self, n: u32) -> &[f64] {
        let at = n as usize * self.dim;
        &self.coords[at..at + self.dim]
    }
}

impl VpTree {
    fn build(cs: &CSpace, points: &[Vec<f64>], mut ids: Vec<u32>) -> VpTree {
        let mut t = VpTree {
            nodes: Vec::with_capacity(ids.len()),
            root: NONE,
            len: ids.len(),
            ..VpTree::default()
        };
        let mut scratch = Vec::new();
        t.root = t.grow(cs, points, &mut ids, &mut scratch);
        t.dim = points.first().map_or(0, Vec::len);
        t.coords = t
            .nodes
            .iter()
            .flat_map(|n| points[n.point as usize].iter().copied())
            .collect();
        t
    }

    fn grow(
        &mut self,
        cs: &CSpace,
        points: &[Vec<f64>],
        ids: &mut [u32],
        scratch: &mut Vec<(f64, u32)>,
    ) -> u32 {
        let Some((&vp, rest)) = ids.split_first() else {
            return NONE;
        };
        let me = self.nodes.len() as u32;
        self.nodes.push(VpNode {
            point: vp,
            mu: 0.0,
            inner: NONE,
            outer: NONE,
        });
        if rest.is_empty() {
            return me;
        }
        scratch.clear();
        let p = &points[vp as usize];
        scratch.extend(
            rest.iter()
                .map(|&i| (cs.distance(p, &points[i as usize]), i)),
        );
        let mid = (scratch.len() - 1) / 2;
        scratch.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mu = scratch[mid].0;
        let mut order: Vec<u32> = scratch.iter().map(|s| s.1).collect();
        let (inner, outer) = order.split_at_mut(mid + 1);
        let i = self.grow(cs, points, inner, scratch);
        let o = self.grow(cs, points, outer, scratch);
        let n = &mut self.nodes[me as usize];
        n.mu = mu;
        n.inner = i;
        n.outer = o;
        me
    }
}

/// A candidate, ordered by (distance, index) so the heap's top is the worst kept.
#[derive(Debug, PartialEq)]
struct Cand(f64, usize);
impl Eq for Cand {}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cand {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

struct Search<'a, F> {
    cs: &'a CSpace,
    q: &'a [f64],
    k: usize,
    skip: F,
    best: BinaryHeap<Cand>,
}

impl<F: Fn(usize) -> bool> Search<'_, F> {
    fn offer(&mut self, i: usize, d: f64) {
        if (self.skip)(i) {
            return;
        }
        let c = Cand(d, i);
        if self.best.len() < self.k {
            self.best.push(c);
        } else if self.best.peek().is_some_and(|w| c < *w) {
            self.best.pop();
            self.best.push(c);
        }
    }

    fn radius(&self) -> f64 {
        if self.best.len() < self.k {
            f64::INFINITY
        } else {
            self.best.peek().map_or(f64::INFINITY, |w| w.0)
        }
    }

    fn visit(&mut self, t: &VpTree, n: u32) {
        if n == NONE {
            return;
        }
        let node = &t.nodes[n as usize];
        let p = t.coords_of(n);
        // The translational term alone bounds the distance from below: when it already puts
        // the query's ball outside this node's inner ball, the point cannot be kept and only
        // the outer side can hold anything nearer, so the rotation's atan2 is skipped (as the
        // exact test below would decide: it is increasing in d; the margin covers rounding).
        let r = self.radius();
        let wt = self.cs.weighted_translation_sq(p, self.q);
        let lb = wt.sqrt();
        if lb - r > node.mu + 1e-9 * (1.0 + node.mu.abs() + lb) + 1e-12 * (1.0 + lb + r.abs()) {
            self.visit(t, node.outer);
            return;
        }
        // Argument order as in the brute force: the distance is symmetric only up to rounding.
        let d = self.cs.distance_from(wt, p, self.q);
        self.offer(node.point as usize, d);
        // Slack for rounding, so a point exactly on the radius (a tie) is never pruned.
        let slack = 1e-9 * (1.0 + node.mu.abs() + d);
        let (first, second) = if d <= node.mu {
            (node.inner, node.outer)
        } else {
            (node.outer, node.inner)
        };
        for (child, is_inner) in [(first, first == node.inner), (second, second == node.inner)] {
            if child == NONE {
                continue;
            }
            let r = self.radius();
            let reachable = if is_inner {
                d - r <= node.mu + slack
            } else {
                d + r + slack >= node.mu
            };
            if reachable {
                self.visit(t, child);
            }
        }
    }
}

fn within_tree(cs: &CSpace, q: &[f64], r: f64, t: &VpTree, n: u32, out: &mut Vec<usize>) {
    if n == NONE {
        return;
    }
    let node = &t.nodes[n as usize];
    let p = t.coords_of(n);
    // When even the translational lower bound puts q's ball beyond the inner one, the node and
    // its inner side are out (as the exact test below would find, which is increasing in d;
    // the margin covers rounding), and only the outer side is left, without the rotation's acos.
    let wt = cs.weighted_translation_sq(p, q);
    let lb = wt.sqrt();
    let margin = 1e-12 * (1.0 + node.mu.abs() + lb + r.abs());
    if lb - r > node.mu + 1e-9 * (1.0 + node.mu.abs() + lb) + margin {
        within_tree(cs, q, r, t, node.outer, out);
        return;
    }
    let d = cs.distance_from(wt, p, q);
    if d <= r {
        out.push(node.point as usize);
    }
    let slack = 1e-9 * (1.0 + node.mu.abs() + d);
    if d - r <= node.mu + slack {
        within_tree(cs, q, r, t, node.inner, out);
    }
    if d + r + slack >= node.mu {
        within_tree(cs, q, r, t, node.outer, out);
    }
}

/// An incremental nearest-neighbour index over some of a growing list of configurations (all
/// of them, or one tree's).
#[derive(Debug, Clone, Default)]
pub struct NnIndex {
    buffer: Vec<u32>,
    trees: Vec<VpTree>,
    /// Every indexed id, in insertion order (the linear scan's list).
    ids: Vec<u32>,
}

impl NnIndex {
    /// An empty index.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `points[id]` (each id at most once).
    pub fn insert(&mut self, cs: &CSpace, points: &[Vec<f64>], id: usize) {
        self.ids.push(id as u32);
        if cs.coords() > MAX_TREE_COORDS {
            return;
        }
        self.buffer.push(id as u32);
        if self.buffer.len() < BUFFER {
            return;
        }
        let mut ids = std::mem::take(&mut self.buffer);
        // Merge trees no larger than what is being built, so sizes stay powers of two apart.
        while self.trees.last().is_some_and(|t| t.len <= ids.len()) {
            if let Some(t) = self.trees.pop() {
                ids.extend(t.nodes.iter().map(|n| n.point));
            }
        }
        ids.sort_unstable();
        self.trees.push(VpTree::build(cs, points, ids));
    }

    /// Indices of the indexed points within distance `r` of `q` (inclusive), sorted.
    pub fn within(&self, cs: &CSpace, points: &[Vec<f64>], q: &[f64], r: f64) -> Vec<usize> {
        let indexed = points;
        let mut out = Vec::new();
        if self.ids.len() < MIN_TREE_POINTS || cs.coords() > MAX_TREE_COORDS {
            out.extend(
                self.ids
                    .iter()
                    .map(|&i| i as usize)
                    .filter(|&i| cs.within(&indexed[i], q, r)),
            );
            out.sort_unstable();
            return out;
        }
        for &i in &self.buffer {
            if cs.within(&indexed[i as usize], q, r) {
                out.push(i as usize);
            }
        }
        for t in &self.trees {
            within_tree(cs, q, r, t, t.root, &mut out);
        }
        out.sort_unstable();
        out
    }

    /// Points indexed.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// The first point indexed (a tree's root).
    pub fn first(&self) -> Option<usize> {
        self.ids.first().map(|&i| i as usize)
    }

    /// No points indexed.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The `k` indexed points nearest to `q` among those not skipped, nearest first, ties by
    /// index: the same answer as [`k_nearest`] over the indexed points.
    ///
    /// A skip that rejects most points makes the search visit them all: give each subset
    /// (each tree of a tree planner) its own index instead.
    pub fn k_nearest(
        &self,
        cs: &CSpace,
        points: &[Vec<f64>],
        q: &[f64],
        k: usize,
        skip: impl Fn(usize) -> bool,
    ) -> Vec<(usize, f64)> {
        let indexed = points;
        if k == 0 {
            return Vec::new();
        }
        if self.ids.len() < MIN_TREE_POINTS || cs.coords() > MAX_TREE_COORDS {
            let ids = self.ids.iter().map(|&i| i as usize);
            return brute_force(cs, indexed, ids, q, k, skip);
        }
        let mut s = Search {
            cs,
            q,
            k,
            skip,
            best: BinaryHeap::with_capacity(k + 1),
        };
        for &i in &self.buffer {
            let d = cs.distance(&indexed[i as usize], q);
            s.offer(i as usize, d);
        }
        for t in &self.trees {
            s.visit(t, t.root);
        }
        let mut out: Vec<(usize, f64)> = s.best.into_iter().map(|c| (c.1, c.0)).collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cspace::{Metric, Rotation};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn space(t: usize, rotation: Rotation, joints: usize, metric: Metric) -> CSpace {
        CSpace {
            translation: vec![[-5.0, 5.0]; t],
            rotation,
            joints: vec![[-3.0, 3.0]; joints],
            metric,
            robot_radius: 1.0,
        }
    }

    #[test]
    fn index_equals_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let spaces = [
            space(2, Rotation::None, 0, Metric::EUCLIDEAN),
            space(2, Rotation::So2, 0, Metric::SCALED_DEFAULT),
            space(3, Rotation::So3, 0, Metric::SCALED_DEFAULT),
            space(3, Rotation::So3, 5, Metric::SCALED_DEFAULT),
            space(3, Rotation::So3, 98, Metric::SCALED_DEFAULT),
        ];
        for cs in &spaces {
            let mut points: Vec<Vec<f64>> = Vec::new();
            let mut index = NnIndex::new();
            for i in 0..1500 {
                // Every fifth point repeats an earlier one; fixed joints make duplicates common.
                let p = if i % 5 == 4 {
                    points[rng.random_range(0..points.len())].clone()
                } else {
                    let mut p = cs.sample(&mut rng);
                    if i % 7 == 0 {
                        // A coarse grid coordinate, for exact distance ties.
                        p[0] = (p[0] * 2.0).round() / 2.0;
                    }
                    p
                };
                points.push(p);
                index.insert(cs, &points, i);
                if i % 97 == 0 || i > 1400 {
                    let q = if i % 2 == 0 {
                        cs.sample(&mut rng)
                    } else {
                        points[i / 2].clone()
                    };
                    for k in [1, 5, 20] {
                        let skip = |j: usize| j % 3 == 1;
                        let r = 0.3 * k as f64;
                        let brute: Vec<usize> = (0..points.len())
                            .filter(|&j| cs.distance(&points[j], &q) <= r)
                            .collect();
                        assert_eq!(index.within(cs, &points, &q, r), brute);
                        assert_eq!(
                            index.k_nearest(cs, &points, &q, k, skip),
                            k_nearest(cs, &points, &q, k, skip),
                            "{} coords, {} points, k = {k}",
                            cs.coords(),
                            points.len()
                        );
                    }
                }
            }
            assert_eq!(index.len(), 1500);
        }
    }

    /// An index over some of the points (one tree's, as tree planners keep) answers over
    /// exactly those.
    #[test]
    fn an_index_of_a_subset_equals_brute_force_over_it() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let cs = space(3, Rotation::So3, 0, Metric::SCALED_DEFAULT);
        let points: Vec<Vec<f64>> = (0..3000).map(|_| cs.sample(&mut rng)).collect();
        let mut index = NnIndex::new();
        for i in (0..points.len()).filter(|i| i % 3 != 0) {
            index.insert(&cs, &points, i);
        }
        for _ in 0..50 {
            let q = cs.sample(&mut rng);
            for k in [1, 7] {
                let brute = k_nearest(&cs, &points, &q, k, |i| i % 3 == 0);
                assert_eq!(index.k_nearest(&cs, &points, &q, k, |_| false), brute);
            }
            let r = 0.5;
            let brute: Vec<usize> = (0..points.len())
                .filter(|&i| i % 3 != 0 && cs.distance(&points[i], &q) <= r)
                .collect();
            assert_eq!(index.within(&cs, &points, &q, r), brute);
        }
    }
}
