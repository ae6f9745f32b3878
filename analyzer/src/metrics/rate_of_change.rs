//! Rate of change of a per-bin feature (seed, equation 6.1) and the learning stages (chapter
//! VIII) found from the rates of change of the two diameters.

use crate::config::StageRule;
use crate::fold::{Findings, Fold, Model, StepKind};
use crate::rows::Bin;
use planscope_schemas::Stage;

/// Delta(i, k) = sum over j in 0..k of |A(i-j) - A(i-j-1)| / A(i-j-1), over the terms that exist
/// (bin 0 has none, so its rate is 0). When A(i-j-1) = 0 the term is 0 if A(i-j) = 0 too, and
/// 1 otherwise: a feature appearing from nothing counts as a 100 % change.
pub fn rate_of_change(series: &[f64], i: usize, k: usize) -> f64 {
    (0..k)
        .filter(|&j| j < i)
        .map(|j| {
            let (now, before) = (series[i - j], series[i - j - 1]);
            if before == 0.0 {
                if now == 0.0 {
                    0.0
                } else {
                    1.0
                }
            } else {
                (now - before).abs() / before.abs()
            }
        })
        // A fold from +0.0: an empty float sum is -0.0, which would print as "-0".
        .fold(0.0, |a, b| a + b)
}

/// Rates of change of every bin of a series.
pub fn rates(series: &[f64], k: usize) -> Vec<f64> {
    (0..series.len())
        .map(|i| rate_of_change(series, i, k))
        .collect()
}

/// For each threshold, the first bin i >= `window` at which both rates are below it (`None`:
/// never). Bins before the window is full have rates over fewer terms, so they do not count.
/// This is the seed's "moment when the rate of change of both diameters fall below" the
/// threshold: it needs no later bin, so a planner can act on it while it plans.
pub fn first_fall(
    a: &[f64],
    b: &[f64],
    window: usize,
    thresholds: &[f64; 3],
) -> [Option<usize>; 3] {
    thresholds.map(|t| (window..a.len()).find(|&i| a[i] < t && b[i] < t))
}

/// The stage crossings by `rule`.
pub fn crossings_by(
    rule: StageRule,
    a: &[f64],
    b: &[f64],
    window: usize,
    thresholds: &[f64; 3],
) -> [Option<usize>; 3] {
    match rule {
        StageRule::FirstFall => first_fall(a, b, window, thresholds),
        StageRule::StayBelow => crossings(a, b, thresholds),
    }
}

/// For each threshold, the first bin from which on both rates stay below it (`None`: they do
/// not by the end of the log).
pub fn crossings(a: &[f64], b: &[f64], thresholds: &[f64; 3]) -> [Option<usize>; 3] {
    thresholds.map(|t| {
        let last_bad = (0..a.len()).rev().find(|&i| a[i] >= t || b[i] >= t);
        match last_bad {
            None => Some(0),
            Some(i) if i + 1 < a.len() => Some(i + 1),
            Some(_) => None,
        }
    })
}

/// The learning stage of a bin from the crossings: quick learning until the t_hg crossing,
/// model enhancement until the t_lw crossing, learning decay after.
pub fn stage(bin: usize, c: &[Option<usize>; 3]) -> Stage {
    match (c[0], c[2]) {
        (Some(hg), _) if bin < hg => Stage::QuickLearning,
        (None, _) => Stage::QuickLearning,
        (_, Some(lw)) if bin >= lw => Stage::LearningDecay,
        _ => Stage::ModelEnhancement,
    }
}

/// The stage fold: each bin's rates of change of the two diameters as it closes (they look
/// back only), and at the end the stage crossings and each bin's stage.
#[derive(Debug)]
pub struct Stages {
    window: usize,
    thresholds: [f64; 3],
    rule: StageRule,
    max: Vec<f64>,
    sum: Vec<f64>,
    dmax: Vec<f64>,
    dsum: Vec<f64>,
}

impl Stages {
    /// Rates over `window` bins, stages at `thresholds` (t_hg, t_md, t_lw) by `rule`.
    pub fn new(window: usize, thresholds: [f64; 3], rule: StageRule) -> Self {
        Stages {
            window,
            thresholds,
            rule,
            max: Vec::new(),
            sum: Vec::new(),
            dmax: Vec::new(),
            dsum: Vec::new(),
        }
    }
}

impl Fold for Stages {
    fn steps(&self) -> &'static [StepKind] {
        &[]
    }

    fn close_bin(&mut self, _: &mut Model, bin: &mut Bin, _: bool) {
        self.max.push(bin.max_diameter);
        self.sum.push(bin.sum_diameter);
        let i = self.max.len() - 1;
        bin.delta_max_diameter = rate_of_change(&self.max, i, self.window);
        bin.delta_sum_diameter = rate_of_change(&self.sum, i, self.window);
        self.dmax.push(bin.delta_max_diameter);
        self.dsum.push(bin.delta_sum_diameter);
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        // Both rules are reported; the stay-below one needs the whole series.
        let ff = first_fall(&self.dmax, &self.dsum, self.window, &self.thresholds);
        let sb = crossings(&self.dmax, &self.dsum, &self.thresholds);
        let chosen = match self.rule {
            StageRule::FirstFall => ff,
            StageRule::StayBelow => sb,
        };
        for (i, b) in out.bins.iter_mut().enumerate() {
            b.stage = Some(stage(i, &chosen));
            b.stage_first_fall = Some(stage(i, &ff));
            b.stage_stay_below = Some(stage(i, &sb));
        }
        out.crossings = chosen;
        out.crossings_first_fall = ff;
        out.crossings_stay_below = sb;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delta_with_zeros_and_window() {
        let s = [0.0, 0.0, 2.0, 4.0, 4.0, 5.0];
        assert_eq!(rate_of_change(&s, 0, 4), 0.0);
        assert_eq!(rate_of_change(&s, 1, 4), 0.0);
        assert_eq!(rate_of_change(&s, 2, 4), 1.0);
        assert_eq!(rate_of_change(&s, 3, 4), 2.0);
        assert_eq!(rate_of_change(&s, 5, 2), 0.25);
        assert_eq!(rate_of_change(&s, 5, 4), 0.25 + 0.0 + 1.0 + 1.0);
    }

    #[test]
    fn first_fall_takes_the_first_bin_below_after_the_window() {
        let a = [0.0, 0.5, 0.08, 0.2, 0.04, 0.01, 0.3];
        let b = [0.0, 0.5, 0.01, 0.01, 0.01, 0.01, 0.015];
        // Bin 0 has no terms and does not count; bin 2 is the first at or after k = 2 with
        // both rates below 0.1.
        assert_eq!(
            first_fall(&a, &b, 2, &[0.1, 0.05, 0.02]),
            [Some(2), Some(4), Some(5)]
        );
        // The stay-below rule waits for the end: bin 6 jumps back up.
        assert_eq!(crossings(&a, &b, &[0.1, 0.05, 0.02]), [None, None, None]);
        // A window longer than the log: never.
        assert_eq!(first_fall(&a, &b, 9, &[0.1, 0.05, 0.02]), [None; 3]);
    }

    #[test]
    fn crossings_and_labels() {
        let a = [1.0, 0.5, 0.08, 0.2, 0.04, 0.01, 0.01];
        let b = [1.0, 0.5, 0.01, 0.01, 0.01, 0.01, 0.015];
        let c = crossings(&a, &b, &[0.1, 0.05, 0.02]);
        assert_eq!(c, [Some(4), Some(4), Some(5)]);
        let labels: Vec<_> = (0..7).map(|i| stage(i, &c)).collect();
        assert_eq!(labels[3], Stage::QuickLearning);
        assert_eq!(labels[4], Stage::ModelEnhancement);
        assert_eq!(labels[5], Stage::LearningDecay);
        // Never settling: all quick learning.
        let c = crossings(&[1.0, 1.0], &[0.0, 0.0], &[0.1, 0.05, 0.02]);
        assert_eq!(c, [None; 3]);
        assert_eq!(stage(1, &c), Stage::QuickLearning);
    }
}
