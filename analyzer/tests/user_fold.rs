//! `Replay::with_fold` as a user's seam: a fold of one's own adds columns to `bins.csv` after
//! planscope's, which stay byte for byte what they were.

use planscope_analyzer::config::Config;
use planscope_analyzer::fold::{Fold, Model, Step, StepKind};
use planscope_analyzer::replay::{analyze, analyze_with_folds};
use planscope_analyzer::rows::{Bin, ExtraColumn};
use std::path::{Path, PathBuf};

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../schemas/golden/2.3")
        .join(name)
}

fn column(name: &str) -> ExtraColumn {
    ExtraColumn {
        name: name.into(),
        unit: "count".into(),
        meaning: "test".into(),
    }
}

/// Counts the samples it is shown; writes `pushes` values a bin (its columns: `declared`).
struct Samples {
    seen: u64,
    declared: usize,
    pushes: usize,
}

impl Fold for Samples {
    fn steps(&self) -> &'static [StepKind] {
        &[StepKind::Sample]
    }

    fn step(&mut self, _: &mut Model, step: Step<'_>) {
        if let Step::Sample(_) = step {
            self.seen += 1;
        }
    }

    fn columns(&self) -> Vec<ExtraColumn> {
        (0..self.declared)
            .map(|i| column(&format!("samples_{i}")))
            .collect()
    }

    fn close_bin(&mut self, _: &mut Model, bin: &mut Bin, _: bool) {
        for _ in 0..self.pushes {
            bin.extra.push(self.seen as f64);
        }
    }
}

#[test]
fn a_users_columns_follow_planscopes_which_stay_as_they_were() {
    for log in [
        "rigid-windows-basic-prm.mcap",
        "planar-box-rrt-connect.mcap",
    ] {
        let log = golden(log);
        let config = Config::default();
        let plain = analyze(&log, &config).unwrap().bins_csv();
        let folds: Vec<Box<dyn Fold>> = vec![
            Box::new(Samples {
                seen: 0,
                declared: 1,
                pushes: 1,
            }),
            // Declares two, writes none: empty cells.
            Box::new(Samples {
                seen: 0,
                declared: 2,
                pushes: 0,
            }),
            // Declares one, writes three: the extra two are dropped, the next fold's cell stays
            // under its own column.
            Box::new(Samples {
                seen: 0,
                declared: 1,
                pushes: 3,
            }),
        ];
        let report = analyze_with_folds(&log, &config, folds).unwrap();
        let ours = report.bins_csv();
        let (plain_lines, our_lines): (Vec<&str>, Vec<&str>) =
            (plain.lines().collect(), ours.lines().collect());
        assert_eq!(plain_lines.len(), our_lines.len());
        assert_eq!(
            our_lines[0],
            format!("{},samples_0,samples_0,samples_1,samples_0", plain_lines[0])
        );
        let samples_col = plain_lines[0]
            .split(',')
            .position(|h| h == "samples")
            .unwrap();
        for (p, o) in plain_lines[1..].iter().zip(&our_lines[1..]) {
            let rest = o
                .strip_prefix(p)
                .unwrap_or_else(|| panic!("{o} does not start with {p}"));
            let samples = p.split(',').nth(samples_col).unwrap();
            assert_eq!(rest, format!(",{samples},,,{samples}"), "{log:?}");
        }
    }
}
