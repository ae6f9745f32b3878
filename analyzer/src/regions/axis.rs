//! Axis-aligned regions: recursive binary splits of C-space, either by the coordinate with the
//! largest gap between valid configurations (cut in the middle of the gap) or by information
//! gain on valid vs invalid samples (C4.5-style: the candidate cuts are the midpoints between
//! consecutive values where the label changes, the best gain wins).
//!
//! The splits are rebuilt from all samples so far whenever the sample count has grown by
//! half since the last build (and at the end of the log), so rebuilding costs a constant
//! factor over one build of the final set; between rebuilds new samples and nodes are placed in
//! the current boxes.

use super::stats::entropy;
use std::borrow::Cow;

/// How boxes are split.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// The coordinate with the largest gap between valid values, relative to its bounds.
    Gap,
    /// The cut with the largest information gain on valid vs invalid samples.
    Gain,
}

/// A node of the split tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Split at `coordinate < cut` (left) / `>= cut` (right).
    Split {
        /// Coordinate index.
        coord: usize,
        /// Cut value.
        cut: f64,
        /// Child cells.
        left: usize,
        /// Child cells.
        right: usize,
    },
    /// A box, with its leaf index and name.
    Leaf(u32, String),
}

/// The split tree over C-space.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// Cells; 0 is the root.
    pub cells: Vec<Cell>,
    /// Leaves in order.
    pub leaves: Vec<String>,
}

impl Tree {
    /// The leaf holding `q`.
    pub fn locate(&self, q: &[f64]) -> u32 {
        let mut c = 0;
        loop {
            match &self.cells[c] {
                Cell::Split {
                    coord,
                    cut,
                    left,
                    right,
                } => {
                    c = if q[*coord] < *cut { *left } else { *right };
                }
                Cell::Leaf(i, _) => return *i,
            }
        }
    }
}

/// Samples as two parallel slices: configurations and validity.
#[derive(Debug, Clone, Copy)]
pub struct Samples<'a> {
    /// Configurations.
    pub configs: &'a [Vec<f64>],
    /// Whether each was valid.
    pub valid: &'a [bool],
}

impl Samples<'_> {
    fn q(&self, i: u32) -> &[f64] {
        &self.configs[i as usize]
    }
    fn ok(&self, i: u32) -> bool {
        self.valid[i as usize]
    }
}

/// One sample in a coordinate's list: its value along that coordinate beside its index and
/// validity, so the cut searches and partitions read one array, not each sample's
/// configuration through a pointer.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    v: f64,
    id: u32,
    ok: bool,
}

impl Key {
    /// The lists' order as one integer: `f64::total_cmp`'s order of `v`, then `id`.
    fn rank(v: f64, id: u32) -> u128 {
        let bits = v.to_bits() as i64;
        // total_cmp's own map to a signed integer, shifted to an unsigned one.
        let ordered = (bits ^ (((bits >> 63) as u64) >> 1) as i64) as u64 ^ (1 << 63);
        (u128::from(ordered) << 32) | u128::from(id)
    }
}

/// Every coordinate's sample order, shared by both split rules: splitting a box partitions each
/// list stably, so every box sees its samples in order along every coordinate without sorting
/// again (the C4.5 presort). Kept across rebuilds: only the samples added since are sorted,
/// then merged in.
#[derive(Debug, Clone, Default)]
pub struct Order {
    lists: Vec<Vec<Key>>,
    /// Samples `0..covered` are in the lists.
    covered: usize,
    /// `k log2 k` for every count `k` up to `covered`: the information-gain search ranks its
    /// candidates with these, logarithm-free, before the exact comparison of the close ones.
    xlog: Vec<f64>,
}

impl Order {
    /// Sorts the samples along each coordinate (ties by sample index).
    pub fn new(samples: Samples<'_>) -> Self {
        let mut o = Order::default();
        o.extend(samples);
        o
    }

    /// Brings the lists up to every sample in `samples`, of which the first `covered` are
    /// the ones already ordered.
    pub fn extend(&mut self, samples: Samples<'_>) {
        let n = samples.configs.len();
        if n <= self.covered {
            return;
        }
        let d = coords(samples);
        self.lists.resize_with(d, Vec::new);
        let from = self.covered as u32;
        for (c, list) in self.lists.iter_mut().enumerate() {
            // Sorted as one integer each: the value's total order above the index.
            let mut fresh: Vec<u128> = (from..n as u32)
                .map(|i| Key::rank(samples.q(i)[c], i))
                .collect();
            fresh.sort_unstable();
            let key = |r: u128| {
                let i = r as u32;
                Key {
                    v: samples.q(i)[c],
                    id: i,
                    ok: samples.ok(i),
                }
            };
            let old = std::mem::take(list);
            let mut merged = Vec::with_capacity(n);
            let mut fresh = fresh.into_iter().peekable();
            for k in old {
                // Equal values: the older sample has the smaller index, so it goes first.
                let at = Key::rank(k.v, k.id);
                while let Some(f) = fresh.next_if(|&f| f < at) {
                    merged.push(key(f));
                }
                merged.push(k);
            }
            merged.extend(fresh.map(key));
            *list = merged;
        }
        let k0 = self.xlog.len();
        self.xlog.extend((k0..=n).map(|k| {
            let k = k as f64;
            if k == 0.0 {
                0.0
            } else {
                k * k.log2()
            }
        }));
        self.covered = n;
    }
}

/// The settings of one tree.
#[derive(Debug, Clone, Copy)]
pub struct Rule<'a> {
    /// How boxes are split.
    pub split: Split,
    /// Coordinate names, for the box names.
    pub names: &'a [String],
    /// Coordinate ranges, for the gap rule.
    pub widths: &'a [f64],
    /// Most splits from the root to a box.
    pub depth: u32,
    /// Fewest samples on either side of a split.
    pub min_samples: u64,
}

/// Builds the tree over `samples`, whose per-coordinate order is `order` (extended over
/// every one of them).
pub fn build(samples: Samples<'_>, order: &Order, rule: Rule<'_>) -> Tree {
    let mut t = Tree {
        cells: Vec::new(),
        leaves: Vec::new(),
    };
    debug_assert_eq!(order.covered, samples.configs.len(), "order not extended");
    let mut side = vec![false; samples.configs.len()];
    let min = rule.min_samples.max(1);
    let rule = Rule {
        min_samples: min,
        ..rule
    };
    grow(
        &mut t,
        &order.xlog,
        Cow::Borrowed(&order.lists),
        &rule,
        rule.depth,
        String::new(),
        &mut side,
    );
    t
}

fn grow(
    t: &mut Tree,
    xlog: &[f64],
    sorted: Cow<'_, [Vec<Key>]>,
    rule: &Rule<'_>,
    depth: u32,
    name: String,
    side: &mut [bool],
) -> usize {
    let me = t.cells.len();
    t.cells.push(Cell::Leaf(0, String::new()));
    let count = sorted.first().map_or(0, Vec::len) as u64;
    let choice = if depth == 0 || count < 2 * rule.min_samples {
        None
    } else {
        match rule.split {
            Split::Gap => gap_cut(&sorted, rule.widths),
            Split::Gain => gain_cut(&sorted, rule.min_samples, xlog),
        }
    };
    let Some((coord, cut)) = choice else {
        let leaf = t.leaves.len() as u32;
        let name = if name.is_empty() {
            "all".to_string()
        } else {
            name
        };
        t.leaves.push(name.clone());
        t.cells[me] = Cell::Leaf(leaf, name);
        return me;
    };
    let mut left_count = 0;
    for k in &sorted[coord] {
        side[k.id as usize] = k.v < cut;
        left_count += (k.v < cut) as usize;
    }
    // Boxes at the last level need no lists (they are not cut); the others get each list split
    // stably: in place where the list is this box's own (its left part stays, its right part
    // moves to a list sized for it), into two new lists from the shared order at the root.
    let (l, r): (Vec<Vec<Key>>, Vec<Vec<Key>>) = if depth == 1 {
        (Vec::new(), Vec::new())
    } else {
        match sorted {
            Cow::Borrowed(lists) => lists
                .iter()
                .map(|keys| {
                    let mut left = Vec::with_capacity(left_count);
                    let mut right = Vec::with_capacity(keys.len() - left_count);
                    for &k in keys {
                        if side[k.id as usize] {
                            left.push(k);
                        } else {
                            right.push(k);
                        }
                    }
                    (left, right)
                })
                .unzip(),
            Cow::Owned(lists) => lists
                .into_iter()
                .map(|mut keys| {
                    let mut right = Vec::with_capacity(keys.len() - left_count);
                    let mut kept = 0;
                    for i in 0..keys.len() {
                        let k = keys[i];
                        if side[k.id as usize] {
                            keys[kept] = k;
                            kept += 1;
                        } else {
                            right.push(k);
                        }
                    }
                    keys.truncate(kept);
                    (keys, right)
                })
                .unzip(),
        }
    };
    let join = |extra: String| {
        if name.is_empty() {
            extra
        } else {
            format!("{name}&{extra}")
        }
    };
    let coord_name = rule
        .names
        .get(coord)
        .cloned()
        .unwrap_or_else(|| format!("q{coord}"));
    let lname = join(format!("{coord_name}<{cut:.4}"));
    let rname = join(format!("{coord_name}>={cut:.4}"));
    let left = grow(t, xlog, Cow::Owned(l), rule, depth - 1, lname, side);
    let right = grow(t, xlog, Cow::Owned(r), rule, depth - 1, rname, side);
    t.cells[me] = Cell::Split {
        coord,
        cut,
        left,
        right,
    };
    me
}

fn coords(samples: Samples<'_>) -> usize {
    samples.configs.first().map(Vec::len).unwrap_or(0)
}

/// The coordinate with the largest gap between consecutive valid values (relative to the
/// coordinate's bounds), and the gap's middle.
fn gap_cut(sorted: &[Vec<Key>], widths: &[f64]) -> Option<(usize, f64)> {
    let mut best: Option<(f64, usize, f64)> = None;
    for (c, keys) in sorted.iter().enumerate() {
        let w = widths.get(c).copied().filter(|w| *w > 0.0).unwrap_or(1.0);
        let mut prev: Option<f64> = None;
        for k in keys.iter().filter(|k| k.ok) {
            let v = k.v;
            if let Some(p) = prev {
                let gap = (v - p) / w;
                if gap > 0.0 && best.is_none_or(|b| gap > b.0) {
                    best = Some((gap, c, 0.5 * (p + v)));
                }
            }
            prev = Some(v);
        }
    }
    best.map(|(_, c, cut)| (c, cut))
}

/// A candidate cut of [`gain_cut`]: its coordinate, the samples and valid ones left of it,
/// the cut value, and its rank (the two sides' entropies weighted by their counts, from
/// the `k log2 k` table).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    rank: f64,
    coord: usize,
    left: u64,
    left_valid: u64,
    cut: f64,
}

/// Calls `f(coordinate, samples left, valid ones left, cut)` for every candidate cut of the
/// box's `sorted` lists, coordinate by coordinate and along each in order: the boundaries
/// between runs of equal values with at least `min` samples on each side, except where both
/// runs are pure with the same label (no such cut can be best, Fayyad and Irani).
// Inlined into each caller: the callback is the candidate loop's body (called on its own it
// cost 9 M instructions more at 3,000 nodes).
#[inline(always)]
fn each_candidate(sorted: &[Vec<Key>], min: u64, mut f: impl FnMut(usize, u64, u64, f64)) {
    let n = sorted.first().map_or(0, Vec::len) as u64;
    // Runs of equal values: (value, samples, valid samples).
    let mut runs: Vec<(f64, u64, u64)> = Vec::new();
    for (c, keys) in sorted.iter().enumerate() {
        runs.clear();
        for k in keys {
            match runs.last_mut() {
                Some(run) if run.0 == k.v => {
                    run.1 += 1;
                    run.2 += k.ok as u64;
                }
                _ => runs.push((k.v, 1, k.ok as u64)),
            }
        }
        let pure = |r: &(f64, u64, u64)| r.2 == 0 || r.2 == r.1;
        let (mut left, mut left_valid) = (0u64, 0u64);
        for k in 0..runs.len().saturating_sub(1) {
            let (a, b) = (runs[k], runs[k + 1]);
            left += a.1;
            left_valid += a.2;
            if (pure(&a) && pure(&b) && (a.2 == 0) == (b.2 == 0)) || left < min || n - left < min {
                continue;
            }
            f(c, left, left_valid, 0.5 * (a.0 + b.0));
        }
    }
}

/// The cut with the largest information gain among [`each_candidate`]'s (deciding purity per
/// run rather than per neighbouring pair makes the answer independent of the order within a
/// run).
///
/// The gain of a cut leaving `l` samples (`a` valid) of `n` on its left is
/// `H - (l H_l + r H_r) / n`, and `l H_l = l log l - a log a - (l - a) log(l - a)`: the
/// candidates are ranked by that from `xlog` (no logarithm), and only those within a rounding
/// margin of the best rank are compared by the gain itself, as every candidate once was, in
/// the same order; so the cut chosen is the one the gain alone chooses, bit for bit.
fn gain_cut(sorted: &[Vec<Key>], min: u64, xlog: &[f64]) -> Option<(usize, f64)> {
    let keys = sorted.first()?;
    let n = keys.len() as u64;
    let valid = keys.iter().filter(|k| k.ok).count() as u64;
    let h = entropy(valid, n);
    if h == 0.0 {
        return None;
    }
    let weighted = |l: u64, a: u64| xlog[l as usize] - xlog[a as usize] - xlog[(l - a) as usize];
    // The table's rounding is a few units in the last place of n log2 n; the margin is a
    // million times that.
    let margin = 1e-9 * xlog[n as usize] + 1e-9;
    let mut best_rank = f64::INFINITY;
    let mut close: Vec<Candidate> = Vec::new();
    each_candidate(sorted, min, |coord, left, left_valid, cut| {
        let rank = weighted(left, left_valid) + weighted(n - left, valid - left_valid);
        if rank > best_rank + margin {
            return;
        }
        if rank < best_rank {
            best_rank = rank;
            close.retain(|x| x.rank <= rank + margin);
        }
        close.push(Candidate {
            rank,
            coord,
            left,
            left_valid,
            cut,
        });
    });
    let mut best: Option<(f64, usize, f64)> = None;
    for x in close.iter().filter(|x| x.rank <= best_rank + margin) {
        let (left, left_valid) = (x.left, x.left_valid);
        let after = (left as f64 * entropy(left_valid, left)
            + (n - left) as f64 * entropy(valid - left_valid, n - left))
            / n as f64;
        let gain = h - after;
        if gain > 1e-12 && best.is_none_or(|b| gain > b.0) {
            best = Some((gain, x.coord, x.cut));
        }
    }
    best.map(|(_, c, cut)| (c, cut))
}

#[cfg(test)]
mod tests;
