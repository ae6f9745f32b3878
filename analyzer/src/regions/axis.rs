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

/// Builds the tree over `samples`.
pub fn build(
    samples: Samples<'_>,
    split: Split,
    names: &[String],
    widths: &[f64],
    depth: u32,
    min_samples: u64,
) -> Tree {
    let mut t = Tree {
        cells: Vec::new(),
        leaves: Vec::new(),
    };
    let all: Vec<u32> = (0..samples.configs.len() as u32).collect();
    grow(
        &mut t,
        samples,
        all,
        split,
        names,
        widths,
        depth,
        min_samples.max(1),
        String::new(),
    );
    t
}

#[allow(clippy::too_many_arguments)]
fn grow(
    t: &mut Tree,
    samples: Samples<'_>,
    ids: Vec<u32>,
    split: Split,
    names: &[String],
    widths: &[f64],
    depth: u32,
    min: u64,
    name: String,
) -> usize {
    let me = t.cells.len();
    t.cells.push(Cell::Leaf(0, String::new()));
    let choice = if depth == 0 || (ids.len() as u64) < 2 * min {
        None
    } else {
        match split {
            Split::Gap => gap_cut(samples, &ids, widths),
            Split::Gain => gain_cut(samples, &ids, min),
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
    let (l, r): (Vec<u32>, Vec<u32>) = ids.into_iter().partition(|&i| samples.q(i)[coord] < cut);
    let join = |extra: String| {
        if name.is_empty() {
            extra
        } else {
            format!("{name}&{extra}")
        }
    };
    let coord_name = names
        .get(coord)
        .cloned()
        .unwrap_or_else(|| format!("q{coord}"));
    let left = grow(
        t,
        samples,
        l,
        split,
        names,
        widths,
        depth - 1,
        min,
        join(format!("{coord_name}<{cut:.4}")),
    );
    let right = grow(
        t,
        samples,
        r,
        split,
        names,
        widths,
        depth - 1,
        min,
        join(format!("{coord_name}>={cut:.4}")),
    );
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
fn gap_cut(samples: Samples<'_>, ids: &[u32], widths: &[f64]) -> Option<(usize, f64)> {
    let mut best: Option<(f64, usize, f64)> = None;
    let mut vals = Vec::new();
    for c in 0..coords(samples) {
        vals.clear();
        vals.extend(
            ids.iter()
                .filter(|&&i| samples.ok(i))
                .map(|&i| samples.q(i)[c]),
        );
        if vals.len() < 2 {
            continue;
        }
        vals.sort_unstable_by(f64::total_cmp);
        let w = widths.get(c).copied().filter(|w| *w > 0.0).unwrap_or(1.0);
        for p in vals.windows(2) {
            let gap = (p[1] - p[0]) / w;
            if gap > 0.0 && best.is_none_or(|b| gap > b.0) {
                best = Some((gap, c, 0.5 * (p[0] + p[1])));
            }
        }
    }
    best.map(|(_, c, cut)| (c, cut))
}

/// The cut with the largest information gain, with at least `min` samples on each side.
fn gain_cut(samples: Samples<'_>, ids: &[u32], min: u64) -> Option<(usize, f64)> {
    let n = ids.len() as u64;
    let valid = ids.iter().filter(|&&i| samples.ok(i)).count() as u64;
    let h = entropy(valid, n);
    if h == 0.0 {
        return None;
    }
    let mut best: Option<(f64, usize, f64)> = None;
    let mut vals: Vec<(f64, bool)> = Vec::new();
    for c in 0..coords(samples) {
        vals.clear();
        vals.extend(ids.iter().map(|&i| (samples.q(i)[c], samples.ok(i))));
        // Order within equal values does not matter (no cut is placed between them), so the
        // in-place unstable sort gives the same cuts without a scratch allocation.
        vals.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut left_valid = 0u64;
        for k in 0..vals.len() - 1 {
            left_valid += vals[k].1 as u64;
            let left = k as u64 + 1;
            if vals[k].0 == vals[k + 1].0
                || vals[k].1 == vals[k + 1].1
                || left < min
                || n - left < min
            {
                continue;
            }
            let after = (left as f64 * entropy(left_valid, left)
                + (n - left) as f64 * entropy(valid - left_valid, n - left))
                / n as f64;
            let gain = h - after;
            if gain > 1e-12 && best.is_none_or(|b| gain > b.0) {
                best = Some((gain, c, 0.5 * (vals[k].0 + vals[k + 1].0)));
            }
        }
    }
    best.map(|(_, c, cut)| (c, cut))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Splits (configuration, valid) pairs into the two slices `build` takes.
    fn split(s: &[(Vec<f64>, bool)]) -> (Vec<Vec<f64>>, Vec<bool>) {
        s.iter().cloned().unzip()
    }

    fn tree(s: &[(Vec<f64>, bool)], split_by: Split, depth: u32, min: u64) -> Tree {
        let (configs, valid) = split(s);
        build(
            Samples {
                configs: &configs,
                valid: &valid,
            },
            split_by,
            &names(),
            &[10.0, 10.0],
            depth,
            min,
        )
    }

    fn names() -> Vec<String> {
        vec!["x".into(), "y".into()]
    }

    #[test]
    fn gap_split_finds_the_obvious_gap() {
        // Valid samples in x in [0, 3] and [7, 10], none between; y uniform.
        let mut s = Vec::new();
        for i in 0..40 {
            let x = if i % 2 == 0 {
                (i % 7) as f64 * 0.5
            } else {
                7.0 + (i % 7) as f64 * 0.5
            };
            s.push((vec![x, (i % 10) as f64], true));
        }
        let t = tree(&s, Split::Gap, 1, 5);
        assert_eq!(
            t.leaves,
            vec!["x<5.0000".to_string(), "x>=5.0000".to_string()]
        );
        assert_eq!(t.locate(&[4.9, 0.0]), 0);
        assert_eq!(t.locate(&[5.0, 0.0]), 1);
    }

    #[test]
    fn gain_split_finds_the_label_boundary() {
        // Valid iff y < 4: the best cut is on y between 3.5 and 4.5, whatever x does.
        let s: Vec<_> = (0..100)
            .map(|i| {
                let (x, y) = ((i * 7 % 10) as f64 + 0.5, (i % 10) as f64 + 0.5);
                (vec![x, y], y < 4.0)
            })
            .collect();
        let t = tree(&s, Split::Gain, 2, 5);
        match &t.cells[0] {
            Cell::Split { coord, cut, .. } => assert_eq!((*coord, *cut), (1, 4.0)),
            other => panic!("{other:?}"),
        }
        // Both sides are pure, so neither splits again.
        assert_eq!(t.leaves.len(), 2);
        // One sample or all one label: no split at all.
        let one = tree(&s[..1], Split::Gain, 3, 1);
        assert_eq!(one.leaves, vec!["all".to_string()]);
    }
}
