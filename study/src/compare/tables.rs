//! The comparison's files (`series.csv`, `std_thresholds.csv`, `learning_decay.csv`,
//! `goal_region.csv`, `compare.json`) and its readable tables on stdout.

use super::{Group, Skipped, Stat, SERIES, STD_THRESHOLDS};
use crate::error::{Error, Result};
use planscope_schemas::NodeClass;
use std::fmt::Write as _;
use std::path::Path;

/// What a comparison found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Tables {
    /// Logs compared.
    pub runs: usize,
    /// Groups, ordered.
    pub groups: Vec<Group>,
    /// Logs left out, with why.
    pub skipped: Vec<Skipped>,
}

fn opt(v: Option<u64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

fn q(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns every per-group row starts with: group, problem, planner.
fn key(g: &Group) -> String {
    format!("{},{},{}", q(&g.name), q(&g.problem), q(&g.planner))
}

impl Tables {
    /// `series.csv`: per group and node count, mean and std of every [`SERIES`] quantity.
    pub fn series_csv(&self) -> String {
        let mut s = String::from("group,problem,planner,nodes,runs");
        for q in SERIES.iter() {
            let n = q.name;
            let _ = write!(s, ",{n}_mean,{n}_std");
        }
        s.push('\n');
        for g in &self.groups {
            for p in &g.series {
                let _ = write!(s, "{},{},{}", key(g), p.nodes, p.runs);
                for st in &p.stats {
                    let _ = write!(s, ",{},{}", st.mean, st.std);
                }
                s.push('\n');
            }
        }
        s
    }

    /// One warning per group whose runs share a seed: they repeat each other, so means and
    /// deviations over them are not over independent runs.
    pub fn warnings(&self) -> Vec<String> {
        self.groups
            .iter()
            .filter(|g| !g.repeated_seeds.is_empty())
            .map(|g| {
                let seeds: Vec<String> = g.repeated_seeds.iter().map(u64::to_string).collect();
                format!(
                    "group {}: several runs have seed {} (they repeat each other; its deviations are not over independent runs)",
                    g.name,
                    seeds.join(", ")
                )
            })
            .collect()
    }

    /// `std_thresholds.csv` (Tables VI-IX).
    pub fn thresholds_csv(&self) -> String {
        let mut s = String::from(
            "group,problem,planner,runs,node_types_std_below_0.10,node_types_std_below_0.05,regions_std_below_0.10,regions_std_below_0.05\n",
        );
        for g in &self.groups {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                key(g),
                g.logs.len(),
                opt(g.node_types_std_below[0]),
                opt(g.node_types_std_below[1]),
                opt(g.regions_std_below[0]),
                opt(g.regions_std_below[1])
            );
        }
        s
    }

    /// `learning_decay.csv` (Tables XI-XIII).
    pub fn decay_csv(&self) -> String {
        let mut s = String::from(
            "group,problem,planner,runs,reached,nodes_mean,nodes_std,seconds_mean,seconds_std,max_diameter_mean,sum_diameter_mean,queries_solved_percent_mean,cc_create,cc_merge,cc_expand,cc_oversample,components_mean,largest_share_mean,checks_mean\n",
        );
        for g in &self.groups {
            let d = &g.decay;
            let (sm, ss) = d
                .seconds
                .map(|t| (t.mean.to_string(), t.std.to_string()))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "{},{},{},{},{},{sm},{ss},{},{},{},{},{},{},{},{},{},{}",
                key(g),
                g.logs.len(),
                d.reached,
                d.nodes.mean,
                d.nodes.std,
                d.max_diameter.mean,
                d.sum_diameter.mean,
                d.queries_solved_percent.mean,
                d.classes[NodeClass::Create].mean,
                d.classes[NodeClass::Merge].mean,
                d.classes[NodeClass::Expand].mean,
                d.classes[NodeClass::Oversample].mean,
                d.components.mean,
                d.largest_share.mean,
                d.checks.mean
            );
        }
        s
    }

    /// `goal_region.csv` (Table X).
    pub fn goal_csv(&self) -> String {
        let mut s = String::from(
            "group,problem,planner,runs,reached,samples_mean,samples_std,nodes_mean,nodes_std\n",
        );
        for g in &self.groups {
            if let Some(r) = &g.goal {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{}",
                    key(g),
                    r.runs,
                    r.reached,
                    r.samples.mean,
                    r.samples.std,
                    r.nodes.mean,
                    r.nodes.std
                );
            }
        }
        s
    }

    /// `benchmark.csv`: OMPL's benchmark answers per group.
    pub fn benchmark_csv(&self) -> String {
        let mut s = format!("{}\n", super::benchmark::HEADER);
        for g in &self.groups {
            let _ = writeln!(s, "{},{}", key(g), super::benchmark::csv_row(&g.benchmark));
        }
        s
    }

    /// `compare.json`: everything above, the groups' logs and seeds, and the skipped logs.
    pub fn json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Readable tables for stdout.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let w = self
            .groups
            .iter()
            .map(|g| g.name.len())
            .max()
            .unwrap_or(5)
            .max(5);
        let _ = writeln!(
            s,
            "{} logs in {} groups{}",
            self.runs,
            self.groups.len(),
            if self.skipped.is_empty() {
                String::new()
            } else {
                format!(", {} skipped", self.skipped.len())
            }
        );
        let _ = writeln!(s, "\nNode types at the end (mean share over runs)");
        let _ = writeln!(
            s,
            "{:w$} {:>4} {:>7} {:>7} {:>7} {:>7} {:>7}",
            "group", "runs", "nodes", "create", "merge", "expand", "oversmp"
        );
        for g in &self.groups {
            let last = g.series.iter().rev().find(|p| p.runs == g.logs.len());
            let c = |k: usize| last.map_or(0.0, |p| p.stats[k].mean);
            let _ = writeln!(
                s,
                "{:w$} {:>4} {:>7.0} {:>7.3} {:>7.3} {:>7.3} {:>7.3}",
                g.name,
                g.logs.len(),
                g.final_nodes.mean,
                c(0),
                c(1),
                c(2),
                c(3)
            );
        }
        let _ = writeln!(
            s,
            "\nNodes after which the std of the populations stays below {} / {} (Tables VI-IX)",
            STD_THRESHOLDS[0], STD_THRESHOLDS[1]
        );
        let _ = writeln!(
            s,
            "{:w$} {:>11} {:>11} {:>11} {:>11}",
            "group", "types<0.10", "types<0.05", "regns<0.10", "regns<0.05"
        );
        let dash = |v: Option<u64>| v.map_or("-".into(), |x| x.to_string());
        for g in &self.groups {
            let _ = writeln!(
                s,
                "{:w$} {:>11} {:>11} {:>11} {:>11}",
                g.name,
                dash(g.node_types_std_below[0]),
                dash(g.node_types_std_below[1]),
                dash(g.regions_std_below[0]),
                dash(g.regions_std_below[1])
            );
        }
        let _ = writeln!(
            s,
            "\nAt the start of learning decay (means over the runs that reach it; Tables XI-XIII)"
        );
        let _ = writeln!(
            s,
            "{:w$} {:>7} {:>8} {:>9} {:>9} {:>9} {:>8}",
            "group", "reached", "nodes", "time [s]", "max diam", "sum diam", "witness%"
        );
        for g in &self.groups {
            let d = &g.decay;
            let t = d
                .seconds
                .map_or("-".to_string(), |t: Stat| format!("{:.2}", t.mean));
            if d.reached == 0 {
                let _ = writeln!(s, "{:w$} {:>7}", g.name, format!("0/{}", g.logs.len()));
                continue;
            }
            let _ = writeln!(
                s,
                "{:w$} {:>7} {:>8.0} {:>9} {:>9.2} {:>9.2} {:>8.0}",
                g.name,
                format!("{}/{}", d.reached, g.logs.len()),
                d.nodes.mean,
                t,
                d.max_diameter.mean,
                d.sum_diameter.mean,
                d.queries_solved_percent.mean
            );
        }
        if self.groups.iter().any(|g| g.goal.is_some()) {
            let _ = writeln!(s, "\nSamples to the goal region (Table X)");
            let _ = writeln!(
                s,
                "{:w$} {:>7} {:>10} {:>10}",
                "group", "reached", "samples", "nodes"
            );
            for g in &self.groups {
                let Some(r) = &g.goal else { continue };
                let (sm, nm) = if r.reached == 0 {
                    ("failed".to_string(), "-".to_string())
                } else {
                    (
                        format!("{:.0}", r.samples.mean),
                        format!("{:.0}", r.nodes.mean),
                    )
                };
                let _ = writeln!(
                    s,
                    "{:w$} {:>7} {:>10} {:>10}",
                    g.name,
                    format!("{}/{}", r.reached, r.runs),
                    sm,
                    nm
                );
            }
        }
        if self
            .groups
            .iter()
            .any(|g| g.benchmark.solved > 0 || g.benchmark.runs > 0)
        {
            use super::benchmark::cell;
            let _ = writeln!(
                s,
                "\nBenchmark: to the first solution, median (mean ± std) over the solved runs"
            );
            let _ = writeln!(
                s,
                "{:w$} {:>7} {:>24} {:>24} {:>28} {:>28}",
                "group", "solved", "time s", "nodes", "checks", "length"
            );
            for g in &self.groups {
                let b = &g.benchmark;
                let _ = writeln!(
                    s,
                    "{:w$} {:>7} {:>24} {:>24} {:>28} {:>28}",
                    g.name,
                    format!("{}/{}", b.solved, b.runs),
                    cell(&b.time_s, 3),
                    cell(&b.nodes, 0),
                    cell(&b.checks, 0),
                    cell(&b.length, 2)
                );
            }
        }
        for k in &self.skipped {
            let _ = writeln!(s, "skipped {}: {}", k.log, k.reason);
        }
        s
    }
}

/// Writes the comparison's files into `dir`.
pub fn write(dir: &Path, t: &Tables) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Report {
        path: dir.into(),
        message: e.to_string(),
    })?;
    for (name, text) in [
        ("series.csv", t.series_csv()),
        ("std_thresholds.csv", t.thresholds_csv()),
        ("learning_decay.csv", t.decay_csv()),
        ("goal_region.csv", t.goal_csv()),
        ("benchmark.csv", t.benchmark_csv()),
        ("compare.json", t.json()),
    ] {
        let p = dir.join(name);
        planscope_recorder::problems::files::write_atomic(&p, text.as_bytes()).map_err(|e| {
            Error::Report {
                path: p.clone(),
                message: e.to_string(),
            }
        })?;
    }
    Ok(())
}
