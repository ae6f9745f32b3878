//! The box rules' tests: presorted boxes against boxes sorted from scratch, the ranked gain
//! search against the plain one, orders extended in pieces, ties.

use super::*;

/// Splits (configuration, valid) pairs into the two slices `build` takes.
fn split(s: &[(Vec<f64>, bool)]) -> (Vec<Vec<f64>>, Vec<bool>) {
    s.iter().cloned().unzip()
}

fn tree(s: &[(Vec<f64>, bool)], split_by: Split, depth: u32, min: u64) -> Tree {
    let (configs, valid) = split(s);
    let samples = Samples {
        configs: &configs,
        valid: &valid,
    };
    build(
        samples,
        &Order::new(samples),
        Rule {
            split: split_by,
            names: &names(),
            widths: &[10.0, 10.0],
            depth,
            min_samples: min,
        },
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

/// Sorts `ids` along every coordinate from scratch: what each box's lists must equal.
fn sorted_from_scratch(samples: Samples<'_>, ids: &[u32]) -> Vec<Vec<Key>> {
    (0..coords(samples))
        .map(|c| {
            let mut v = ids.to_vec();
            v.sort_by(|&i, &j| samples.q(i)[c].total_cmp(&samples.q(j)[c]).then(i.cmp(&j)));
            v.into_iter()
                .map(|i| Key {
                    v: samples.q(i)[c],
                    id: i,
                    ok: samples.ok(i),
                })
                .collect()
        })
        .collect()
}

/// The information-gain cut as first written: every candidate's gain from the entropies,
/// no ranking table; with the number of candidates whose gain equals the best exactly.
fn plain_gain_cut(sorted: &[Vec<Key>], min: u64) -> (Option<(usize, f64)>, usize) {
    let Some(keys) = sorted.first() else {
        return (None, 0);
    };
    let n = keys.len() as u64;
    let valid = keys.iter().filter(|k| k.ok).count() as u64;
    let h = entropy(valid, n);
    if h == 0.0 {
        return (None, 0);
    }
    let mut best: Option<(f64, usize, f64)> = None;
    let mut gains = Vec::new();
    each_candidate(sorted, min, |c, left, lv, cut| {
        let after = (left as f64 * entropy(lv, left)
            + (n - left) as f64 * entropy(valid - lv, n - left))
            / n as f64;
        let gain = h - after;
        gains.push(gain);
        if gain > 1e-12 && best.is_none_or(|b| gain > b.0) {
            best = Some((gain, c, cut));
        }
    });
    let shared = best.map_or(0, |b| gains.iter().filter(|&&g| g == b.0).count());
    (best.map(|(_, c, cut)| (c, cut)), shared)
}

/// `k log2 k` up to `n`, as [`Order`] keeps it.
fn xlog(n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                k as f64 * (k as f64).log2()
            }
        })
        .collect()
}

/// The cells a tree gets when every box sorts its own samples (no presort) and gain cuts
/// are chosen by the gain alone (no ranking).
fn reference(
    samples: Samples<'_>,
    ids: Vec<u32>,
    split: Split,
    depth: u32,
    out: &mut Vec<(usize, f64)>,
) {
    let sorted = sorted_from_scratch(samples, &ids);
    if depth == 0 || (ids.len() as u64) < 2 {
        return;
    }
    let cut = match split {
        Split::Gap => gap_cut(&sorted, &[10.0, 10.0]),
        Split::Gain => plain_gain_cut(&sorted, 1).0,
    };
    let Some((c, v)) = cut else { return };
    out.push((c, v));
    let (l, r): (Vec<u32>, Vec<u32>) = ids.into_iter().partition(|&i| samples.q(i)[c] < v);
    reference(samples, l, split, depth - 1, out);
    reference(samples, r, split, depth - 1, out);
}

#[test]
fn ranked_gain_cuts_equal_the_plain_ones() {
    // Few distinct values and labels that follow simple rules make exact ties between
    // candidates on different coordinates and cuts, where the first must win.
    let mut z = 11u64;
    let mut next = move |m: u64| {
        z = z
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (z >> 33) % m
    };
    let mut tied = 0;
    for case in 0..300 {
        let n = 2 + next(120) as usize;
        let levels = 2 + next(6);
        let s: Vec<(Vec<f64>, bool)> = (0..n)
            .map(|_| {
                let q: Vec<f64> = (0..3).map(|_| next(levels) as f64).collect();
                let ok = match case % 3 {
                    0 => q[0] < q[1],
                    1 => ((q[0] + q[2]) as u64).is_multiple_of(2),
                    _ => next(2) == 0,
                };
                (q, ok)
            })
            .collect();
        let (configs, valid) = split(&s);
        let samples = Samples {
            configs: &configs,
            valid: &valid,
        };
        let ids: Vec<u32> = (0..n as u32).collect();
        let sorted = sorted_from_scratch(samples, &ids);
        let min = 1 + next(4);
        let (want, shared) = plain_gain_cut(&sorted, min);
        assert_eq!(gain_cut(&sorted, min, &xlog(n)), want, "case {case}");
        tied += (shared > 1) as u32;
    }
    // The tie rule (the first of equal gains wins) was exercised.
    assert!(tied > 0);
}

fn cuts(t: &Tree) -> Vec<(usize, f64)> {
    t.cells
        .iter()
        .filter_map(|c| match c {
            Cell::Split { coord, cut, .. } => Some((*coord, *cut)),
            Cell::Leaf(..) => None,
        })
        .collect()
}

/// Samples on a coarse grid (many ties), valid by a noisy rule.
fn gridded(n: u64, seed: u64) -> Vec<(Vec<f64>, bool)> {
    let mut z = seed;
    let mut next = move || {
        z = z
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        z >> 33
    };
    (0..n)
        .map(|_| {
            let (x, y) = ((next() % 11) as f64, (next() % 7) as f64 * 1.5);
            let valid = (x + y > 8.0) ^ (next() % 9 == 0);
            (vec![x, y], valid)
        })
        .collect()
}

#[test]
fn presorted_boxes_match_boxes_sorted_from_scratch() {
    for seed in 1..6 {
        let s = gridded(400, seed);
        for rule in [Split::Gap, Split::Gain] {
            let t = tree(&s, rule, 4, 1);
            let (configs, valid) = split(&s);
            let samples = Samples {
                configs: &configs,
                valid: &valid,
            };
            let mut want = Vec::new();
            reference(samples, (0..s.len() as u32).collect(), rule, 4, &mut want);
            assert_eq!(cuts(&t), want, "seed {seed} {rule:?}");
            assert!(!want.is_empty());
        }
    }
}

#[test]
fn orders_extended_in_pieces_equal_one_sort() {
    let s = gridded(500, 7);
    let (configs, valid) = split(&s);
    let all = Samples {
        configs: &configs,
        valid: &valid,
    };
    let want = Order::new(all);
    let mut o = Order::default();
    for end in [0, 1, 40, 41, 200, 333, 500, 500] {
        o.extend(Samples {
            configs: &configs[..end],
            valid: &valid[..end],
        });
    }
    assert_eq!(o.lists, want.lists);
    assert_eq!(o.covered, 500);
    assert_eq!(o.xlog, xlog(500));
    for (c, list) in want.lists.iter().enumerate() {
        assert!(list
            .iter()
            .all(|k| k.v == configs[k.id as usize][c] && k.ok == valid[k.id as usize]));
        assert!(list.windows(2).all(|w| {
            let (a, b) = (w[0], w[1]);
            a.v.total_cmp(&b.v).then(a.id.cmp(&b.id)).is_lt()
        }));
    }
}

#[test]
fn gain_cuts_do_not_depend_on_sample_order() {
    for seed in 1..6 {
        let s = gridded(300, seed);
        let mut rev = s.clone();
        rev.reverse();
        let (a, b) = (tree(&s, Split::Gain, 3, 2), tree(&rev, Split::Gain, 3, 2));
        assert_eq!(cuts(&a), cuts(&b), "seed {seed}");
        assert_eq!(a.leaves, b.leaves);
    }
}
