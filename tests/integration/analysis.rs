//! `planscope analyze` end to end: config files and overrides, sweep against exact diameters on
//! bundled problems, several logs, bad configs.

use super::{fails, ok, record};

fn summary(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn sample_config_is_the_default() {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = std::path::Path::new(root).join("samples/analysis.toml");
    let c = planscope_analyzer::config::Config::load(Some(&file), &[]).unwrap();
    assert_eq!(c, planscope_analyzer::config::Config::default());
}

#[test]
fn config_and_overrides_reach_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let log = record(dir.path(), "planar-point", "basic-prm", 80, &[]);
    let cfg = dir.path().join("a.toml");
    std::fs::write(&cfg, "bin_size = 10\n[node]\nexpansion_threshold = 0.7\n").unwrap();
    let out = dir.path().join("o");
    let (l, c, o) = (
        log.to_str().unwrap(),
        cfg.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    ok(&[
        "analyze",
        l,
        "--config",
        c,
        "--set",
        "global.window=2",
        "--out",
        o,
    ]);
    let s = summary(&out);
    assert_eq!(s["config"]["bin_size"], 10);
    assert_eq!(s["config"]["node"]["expansion_threshold"], 0.7);
    assert_eq!(s["config"]["global"]["window"], 2);
    let bins = std::fs::read_to_string(out.join("bins.csv")).unwrap();
    assert_eq!(bins.lines().count(), 1 + 8);
    // Class counts add up to the nodes.
    let total: u64 = ["cc-create", "cc-merge", "cc-expand", "cc-oversample"]
        .iter()
        .map(|k| s["classes"][k]["count"].as_u64().unwrap())
        .sum();
    assert_eq!(total, 80);
    // JSON on stdout is the summary.
    let j: serde_json::Value =
        serde_json::from_str(&ok(&["analyze", l, "--format", "json"])).unwrap();
    assert_eq!(j["nodes"], 80);
}

#[test]
fn sweep_diameters_bracket_exact_on_bundled_roadmaps() {
    let dir = tempfile::tempdir().unwrap();
    for (problem, planner) in [
        ("planar-point", "basic-prm"),
        ("rigid-windows", "obprm"),
        ("planar-box", "rrt-connect"),
        ("serial-hook-5", "gauss-prm"),
    ] {
        let log = record(dir.path(), problem, planner, 150, &[]);
        let l = log.to_str().unwrap();
        let mut csvs = vec![];
        for (mode, weight) in [
            ("sweep", "hops"),
            ("exact", "hops"),
            ("sweep", "length"),
            ("exact", "length"),
        ] {
            let out = dir.path().join(format!("{problem}-{mode}-{weight}"));
            ok(&[
                "analyze",
                l,
                "--set",
                &format!("global.diameter={mode}"),
                "--set",
                &format!("global.diameter_weight={weight}"),
                "--out",
                out.to_str().unwrap(),
            ]);
            csvs.push(std::fs::read_to_string(out.join("bins.csv")).unwrap());
        }
        // (max, sum, max upper, sum upper, exact) of each bin.
        let cols = |csv: &str| -> Vec<[f64; 5]> {
            let mut lines = csv.lines();
            let head: Vec<&str> = lines.next().unwrap().split(',').collect();
            let at = |name: &str| head.iter().position(|h| *h == name).unwrap();
            let idx = [
                "max_diameter",
                "sum_diameter",
                "max_diameter_upper",
                "sum_diameter_upper",
                "diameter_exact",
            ]
            .map(at);
            lines
                .map(|r| {
                    let f: Vec<&str> = r.split(',').collect();
                    idx.map(|i| f[i].parse().unwrap())
                })
                .collect()
        };
        // The sweep is a proven interval around the exact values, a point where it says so
        // (`diameter_exact`). Its lower bounds are often the exact values unproven: no count.
        for (w, (sweep, exact)) in [(&csvs[0], &csvs[1]), (&csvs[2], &csvs[3])]
            .into_iter()
            .enumerate()
        {
            let (s, e) = (cols(sweep), cols(exact));
            assert_eq!(s.len(), e.len());
            for (b, (s, e)) in s.iter().zip(&e).enumerate() {
                assert_eq!(e[4], 1.0, "{problem}: exact proves bin {b}");
                for k in 0..2 {
                    assert!(
                        s[k] <= e[k] + 1e-9 && e[k] <= s[k + 2] + 1e-9,
                        "{problem} weight {w} bin {b}: sweep {s:?} exact {e:?}"
                    );
                }
                if s[4] == 1.0 {
                    assert_eq!(&s[..2], &e[..2], "{problem} weight {w} bin {b}");
                }
            }
        }
        assert_ne!(
            cols(&csvs[0]),
            cols(&csvs[2]),
            "{problem}: weights must matter"
        );
    }
}

#[test]
fn several_logs_one_report_each() {
    let dir = tempfile::tempdir().unwrap();
    let a = record(dir.path(), "planar-point", "basic-prm", 30, &[]);
    let b = record(dir.path(), "planar-box", "rrt-expand", 30, &[]);
    let out = dir.path().join("o");
    let text = ok(&[
        "analyze",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        text.contains("basic-prm on planar-point") && text.contains("rrt-expand on planar-box"),
        "{text}"
    );
    for log in [&a, &b] {
        let stem = log.file_stem().unwrap();
        assert_eq!(summary(&out.join(stem))["nodes"], 30);
    }
}

#[test]
fn bad_configs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = record(dir.path(), "planar-point", "basic-prm", 5, &[]);
    let l = log.to_str().unwrap();
    fails(
        &["analyze", l, "--set", "node.expansion_probability=1.5"],
        &["node.expansion_probability", "1.5"],
    );
    fails(
        &["analyze", l, "--set", "global.diameter=fast"],
        &["--set", "fast"],
    );
    fails(
        &["analyze", l, "--set", "bin_size"],
        &["--set bin_size", "key=value"],
    );
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "bin_size = \n").unwrap();
    fails(
        &["analyze", l, "--config", cfg.to_str().unwrap()],
        &["bad.toml"],
    );
    fails(
        &["analyze", l, "--config", "/nonexistent/c.toml"],
        &["/nonexistent/c.toml"],
    );
}

/// The long tables hold exactly the lists of `nodes.csv` and `regions.csv`, one item a row.
#[test]
fn long_tables_spell_out_every_list_cell() {
    let dir = tempfile::tempdir().unwrap();
    let log = super::record(dir.path(), "planar-box", "rrt-connect", 150, &[]);
    let l = log.to_str().unwrap();
    let out = dir.path().join("a");
    crate::succeeds(&["analyze", l, "--out", out.to_str().unwrap()]);
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    let (nodes, members) = (read("nodes.csv"), read("memberships.csv"));
    let header: Vec<&str> = nodes.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut want = Vec::new();
    for row in nodes.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        for (fam, c) in [
            ("feature", "feature_region"),
            ("coverage", "coverage_regions"),
        ] {
            for r in f[col(c)].split(';').filter(|r| !r.is_empty()) {
                want.push(format!("{},{fam},{r}", f[0]));
            }
        }
    }
    let got: Vec<&str> = members
        .lines()
        .skip(1)
        .filter(|l| l.contains(",feature,") || l.contains(",coverage,"))
        .collect();
    assert!(want.len() > 150, "{}", want.len());
    assert_eq!(got, want);
    let (regions, dofs) = (read("regions.csv"), read("region_dofs.csv"));
    let rh: Vec<&str> = regions.lines().next().unwrap().split(',').collect();
    let at = |name: &str| rh.iter().position(|h| *h == name).unwrap();
    let (std_col, rank_col) = (at("dof_std"), at("constrained"));
    // Row for row, in order: each regions.csv row's spreads and constrained order, one item a
    // line, each under its own row's bin, family and region (most regions keep their spreads
    // from bin to bin, and their lines are written once and copied: each copy must still be
    // its own bin's).
    let got: Vec<Vec<&str>> = dofs
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert!(got.iter().all(|l| l.len() == 7), "{dofs}");
    let mut lines = got.iter();
    let mut bins_seen = std::collections::BTreeSet::new();
    for r in regions.lines().skip(1) {
        let f: Vec<&str> = r.split(',').collect();
        let stds: Vec<&str> = f[std_col].split(';').filter(|x| !x.is_empty()).collect();
        let names: Vec<&str> = f[rank_col].split(';').filter(|x| !x.is_empty()).collect();
        for (rank, name) in names.iter().enumerate() {
            let l = lines.next().unwrap();
            assert_eq!(&l[..3], &f[..3], "{r}");
            assert_eq!(l[3], *name, "{r}");
            assert_eq!(l[6], rank.to_string(), "{r}");
            let dof: usize = l[4].parse().unwrap();
            assert_eq!(l[5], stds[dof], "{r}");
            bins_seen.insert(f[0]);
        }
    }
    assert!(
        lines.next().is_none(),
        "region_dofs.csv has rows no regions.csv row lists"
    );
    assert!(bins_seen.len() > 2, "{bins_seen:?}");
}
