//! Many runs compared: every log analyzed (in parallel), runs grouped by (problem, planner,
//! parameters), and per group the seed's aggregate views: mean and standard deviation per node
//! count ([`Series`]), the node count after which the deviation of the node-type and region
//! populations stays below 0.10 and 0.05 (Tables VI-IX), the planners at the start of learning
//! decay (Tables XI-XIII) and the samples to reach the goal region (Table X).

mod benchmark;
mod runs;
mod series;
mod tables;

pub use benchmark::{Benchmark, Spread};
pub use runs::{analyze_all, collect_logs, manifest_labels, vg_histogram, Run, Skipped};
pub use series::{series_index, Point, Quantity, Series, Stat, SERIES};
pub use tables::{write, Tables};

use planscope_analyzer::report::{share, Bin, Summary};
use planscope_schemas::PerClass;
use serde::Serialize;
use series::values;
use std::collections::BTreeMap;

/// The deviation thresholds of Tables VI-IX.
pub const STD_THRESHOLDS: [f64; 2] = [0.10, 0.05];

/// Where the learning-decay stage starts, averaged over the runs that reach it.
#[derive(Debug, Clone, Serialize)]
pub struct Decay {
    /// Runs that reach learning decay.
    pub reached: usize,
    /// Nodes at its start.
    pub nodes: Stat,
    /// Modeling time (log time, seconds) at its start; null under the logical clock.
    pub seconds: Option<Stat>,
    /// Max-diameter then.
    pub max_diameter: Stat,
    /// Sum-diameter then.
    pub sum_diameter: Stat,
    /// Share of witness queries solved then, in percent.
    pub queries_solved_percent: Stat,
    /// Node-type shares then (create, merge, expand, oversample).
    pub classes: PerClass<Stat>,
    /// Connected components then.
    pub components: Stat,
    /// The largest component's share of the nodes then.
    pub largest_share: Stat,
    /// Collision checks spent by then (the price of the model, VIII.D).
    pub checks: Stat,
}

/// Samples to the goal region, over the runs that reach it.
#[derive(Debug, Clone, Serialize)]
pub struct GoalStat {
    /// Runs that reach it.
    pub reached: usize,
    /// Runs whose problem has a goal region.
    pub runs: usize,
    /// Samples drawn until then.
    pub samples: Stat,
    /// Nodes then.
    pub nodes: Stat,
}

/// Runs of one (problem, planner, parameters).
#[derive(Debug, Clone, Serialize)]
pub struct Group {
    /// Short readable name: `problem/planner`, with the parameters that tell it apart from
    /// other groups of the same problem and planner.
    pub name: String,
    /// Problem.
    pub problem: String,
    /// Planner.
    pub planner: String,
    /// Parameters as recorded.
    pub params: BTreeMap<String, serde_json::Value>,
    /// Logs, in order.
    pub logs: Vec<String>,
    /// Seeds, in the order of `logs`.
    pub seeds: Vec<u64>,
    /// Seeds more than one run of the group used: such runs repeat each other, so the group's
    /// deviations understate the spread (`compare` warns).
    pub repeated_seeds: Vec<u64>,
    /// The sweep label of the group's runs, if they had one.
    pub label: Option<String>,
    /// The diameters' unit under the analysis' `global.diameter_weight`: `hops`, `length` or `steps`.
    pub diameter_unit: String,
    /// Final node count per run.
    pub final_nodes: Stat,
    /// Growth sites per tenth of V_g at the end, over the runs.
    pub vg_histogram: Vec<Stat>,
    /// Per node count.
    pub series: Series,
    /// Node count after which the standard deviation of every node-type share stays below each
    /// of [`STD_THRESHOLDS`] (null: never).
    pub node_types_std_below: [Option<u64>; 2],
    /// The same for the visibility-region shares of all nodes (as the text's Tables VIII-IX).
    pub regions_std_below: [Option<u64>; 2],
    /// Per stage threshold (t_hg, t_md, t_lw): the threshold, the runs that cross it, and the
    /// node count at the crossing over those runs.
    pub crossings: Vec<(f64, usize, Stat)>,
    /// Start of learning decay.
    pub decay: Decay,
    /// Samples to the goal region (null: no run's problem has one).
    pub goal: Option<GoalStat>,
    /// Success rate, time, nodes and checks to the first solution, and solution length.
    pub benchmark: Benchmark,
}

/// Groups `runs` and aggregates each group. Groups are ordered by problem, then planner, then
/// parameters, so the output does not depend on the order logs were given in.
pub fn compare(runs: &[Run]) -> Vec<Group> {
    type Key = (String, String, String, Option<String>);
    let mut by: BTreeMap<Key, Vec<&Run>> = BTreeMap::new();
    for r in runs {
        let s = &r.summary;
        let params = serde_json::to_string(&s.params).unwrap_or_default();
        by.entry((
            s.problem.clone(),
            s.planner.clone(),
            params,
            r.label.clone(),
        ))
        .or_default()
        .push(r);
    }
    let mut same: BTreeMap<(&str, &str), Vec<&BTreeMap<String, serde_json::Value>>> =
        BTreeMap::new();
    for rs in by.values() {
        let s = &rs[0].summary;
        same.entry((&s.problem, &s.planner))
            .or_default()
            .push(&s.params);
    }
    by.values()
        .map(|rs| {
            let s = &rs[0].summary;
            let peers = &same[&(s.problem.as_str(), s.planner.as_str())];
            let name = match &rs[0].label {
                Some(l) => format!("{}/{}[{l}]", s.problem, s.planner),
                None => name(s, peers),
            };
            group(rs, name)
        })
        .collect()
}

/// `problem/planner`, plus `[k=v,...]` of the parameters on which groups of the same problem
/// and planner differ.
fn name(s: &Summary, peers: &[&BTreeMap<String, serde_json::Value>]) -> String {
    let base = format!("{}/{}", s.problem, s.planner);
    if peers.len() < 2 {
        return base;
    }
    let differ: Vec<String> = s
        .params
        .iter()
        .filter(|(k, v)| peers.iter().any(|p| p.get(*k) != Some(*v)))
        .map(|(k, v)| format!("{k}={}", param_text(v)))
        .collect();
    format!("{base}[{}]", differ.join(","))
}

/// The diameters' unit under the analysis' `global.diameter_weight`.
pub fn diameter_unit(weight: planscope_analyzer::config::DiameterWeight) -> &'static str {
    match weight {
        planscope_analyzer::config::DiameterWeight::Hops => "hops",
        planscope_analyzer::config::DiameterWeight::Length => "length",
        planscope_analyzer::config::DiameterWeight::Steps => "steps",
    }
}

/// A recorded parameter as a person writes it: `10`, not `10.0` (parameters are recorded as
/// floats, integer ones included).
pub fn param_text(v: &serde_json::Value) -> String {
    match v.as_f64() {
        Some(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{}", x as i64),
        _ => match v {
            serde_json::Value::String(s) => s.clone(),
            _ => v.to_string(),
        },
    }
}

/// The seeds that appear more than once in `seeds`, sorted.
fn repeated(seeds: &[u64]) -> Vec<u64> {
    let mut count: BTreeMap<u64, usize> = BTreeMap::new();
    for &s in seeds {
        *count.entry(s).or_default() += 1;
    }
    count
        .into_iter()
        .filter(|(_, n)| *n > 1)
        .map(|(s, _)| s)
        .collect()
}

fn group(rs: &[&Run], name: String) -> Group {
    let s0 = &rs[0].summary;
    let mut at: BTreeMap<u64, Vec<Vec<f64>>> = BTreeMap::new();
    for r in rs {
        let q = r.summary.queries_first_solved.len();
        for b in &r.bins {
            at.entry(b.nodes).or_default().push(values(b, q));
        }
    }
    let series: Series = at
        .into_iter()
        .map(|(nodes, vs)| Point {
            nodes,
            runs: vs.len(),
            stats: (0..SERIES.len())
                .map(|k| Stat::of(vs.iter().map(|v| v[k])))
                .collect(),
        })
        .collect();
    let below = |first: &str, last: &str, t: f64| {
        stays_below(
            &series,
            rs.len(),
            series_index(first)..series_index(last) + 1,
            t,
        )
    };
    Group {
        name,
        problem: s0.problem.clone(),
        planner: s0.planner.clone(),
        params: s0.params.clone(),
        logs: rs.iter().map(|r| r.log.display().to_string()).collect(),
        seeds: rs.iter().map(|r| r.summary.seed).collect(),
        repeated_seeds: repeated(&rs.iter().map(|r| r.summary.seed).collect::<Vec<_>>()),
        label: rs[0].label.clone(),
        diameter_unit: diameter_unit(s0.config.global.diameter_weight).into(),
        final_nodes: Stat::of(rs.iter().map(|r| r.summary.nodes as f64)),
        vg_histogram: (0..10)
            .map(|k| Stat::of(rs.iter().map(|r| r.vg_histogram[k] as f64)))
            .collect(),
        node_types_std_below: STD_THRESHOLDS.map(|t| below("cc_create", "cc_oversample", t)),
        regions_std_below: STD_THRESHOLDS
            .map(|t| below("visibility_low_of_nodes", "visibility_high_of_nodes", t)),
        crossings: crossings(rs),
        decay: decay(rs),
        goal: goal(rs),
        benchmark: Benchmark::of(rs),
        series,
    }
}

/// The first node count from which, at every later node count that all `runs` reach, the
/// standard deviation of every column in `cols` is below `t`.
fn stays_below(series: &Series, runs: usize, cols: std::ops::Range<usize>, t: f64) -> Option<u64> {
    let full: Vec<&Point> = series.iter().filter(|p| p.runs == runs).collect();
    let mut from = None;
    for p in full.iter().rev() {
        if cols.clone().all(|k| p.stats[k].std < t) {
            from = Some(p.nodes);
        } else {
            break;
        }
    }
    from
}

fn crossings(rs: &[&Run]) -> Vec<(f64, usize, Stat)> {
    let n = rs.iter().map(|r| r.summary.stages.len()).max().unwrap_or(0);
    (0..n)
        .map(|k| {
            let t = rs
                .iter()
                .find_map(|r| r.summary.stages.get(k).map(|c| c.threshold))
                .unwrap_or(f64::NAN);
            let at: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.summary.stages.get(k)?.nodes.map(|x| x as f64))
                .collect();
            (t, at.len(), Stat::of(at))
        })
        .collect()
}

fn decay(rs: &[&Run]) -> Decay {
    // The rule fires when crossing bin b closes: the model at decay is the end of bin b, the
    // node the crossing reports.
    let at: Vec<(&Run, &Bin)> = rs
        .iter()
        .filter_map(|r| {
            let b = r.summary.stages.get(2)?.bin? as usize;
            Some((*r, r.bins.get(b)?))
        })
        .collect();
    let wall = rs
        .iter()
        .all(|r| r.summary.clock == planscope_schemas::Clock::Wall);
    let stat = |f: &dyn Fn(&Run, &Bin) -> f64| Stat::of(at.iter().map(|(r, b)| f(r, b)));
    Decay {
        reached: at.len(),
        nodes: stat(&|_, b| b.nodes as f64),
        seconds: wall.then(|| stat(&|_, b| b.log_time as f64 / 1e9)),
        max_diameter: stat(&|_, b| b.max_diameter),
        sum_diameter: stat(&|_, b| b.sum_diameter),
        queries_solved_percent: stat(&|r, b| {
            100.0
                * share(
                    b.queries_solved,
                    r.summary.queries_first_solved.len() as u64,
                )
        }),
        classes: PerClass::from_fn(|k| stat(&|_, b| share(b.classified[k], b.nodes))),
        components: stat(&|_, b| b.components as f64),
        largest_share: stat(&|_, b| share(b.largest_component, b.nodes)),
        checks: stat(&|_, b| b.checks as f64),
    }
}

fn goal(rs: &[&Run]) -> Option<GoalStat> {
    let with: Vec<_> = rs
        .iter()
        .filter_map(|r| r.summary.goal_region.as_ref())
        .collect();
    if with.is_empty() {
        return None;
    }
    let reached: Vec<_> = with.iter().filter_map(|g| g.reached.as_ref()).collect();
    Some(GoalStat {
        reached: reached.len(),
        runs: with.len(),
        samples: Stat::of(reached.iter().map(|g| g.samples as f64)),
        nodes: Stat::of(reached.iter().map(|g| g.nodes as f64)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use planscope_analyzer::config::Config;

    fn point(nodes: u64, runs: usize, std: f64) -> Point {
        Point {
            nodes,
            runs,
            stats: vec![Stat { mean: 0.5, std }; SERIES.len()],
        }
    }

    #[test]
    fn series_from_columns_read_the_bins_csv_cells() {
        let log = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../schemas/golden/2.0/planar-box-rrt-connect.mcap");
        let report = planscope_analyzer::replay::analyze(&log, &Config::default()).unwrap();
        let csv = report.bins_csv();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let names = SERIES.iter().map(|q| q.name).collect::<Vec<_>>();
        assert_eq!(names.len(), 17, "{names:?}");
        // Each column-backed quantity is the cell of its column, bin by bin.
        for (q, col) in [
            ("cc_merge", "pop_cc_merge"),
            ("max_diameter", "max_diameter"),
            ("visibility_high", "vis_high"),
        ] {
            let k = header.iter().position(|h| *h == col).unwrap();
            for (b, line) in report.bins.iter().zip(csv.lines().skip(1)) {
                let cell: f64 = line.split(',').nth(k).unwrap().parse().unwrap();
                let v = SERIES[series_index(q)].value(b, 1);
                assert!(
                    (v - cell).abs() < 1e-6,
                    "{q} at bin {}: {v} vs {cell}",
                    b.bin
                );
            }
        }
    }

    #[test]
    fn integer_parameters_print_as_integers() {
        assert_eq!(param_text(&serde_json::json!(10.0)), "10");
        assert_eq!(param_text(&serde_json::json!(0.25)), "0.25");
        assert_eq!(param_text(&serde_json::json!("a")), "a");
    }

    #[test]
    fn repeated_seeds_are_found_once_each() {
        assert_eq!(repeated(&[3, 1, 3, 2, 1, 3]), vec![1, 3]);
        assert!(repeated(&[1, 2, 3]).is_empty());
    }

    #[test]
    fn labels_come_from_the_manifest_beside_the_logs() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("manifest.json"),
            r#"{"runs": [{"log": "a.mcap", "label": "k10"}, {"log": "b.mcap", "label": null}]}"#,
        )
        .unwrap();
        let logs = ["a.mcap", "b.mcap", "c.mcap"].map(|f| dir.path().join(f));
        let labels = manifest_labels(&logs);
        assert_eq!(labels.get(&logs[0]).map(String::as_str), Some("k10"));
        assert_eq!(labels.len(), 1);
    }

    #[test]
    fn stat_is_population_mean_and_std() {
        let s = Stat::of([1.0, 3.0, f64::NAN]);
        assert_eq!(s.mean, 2.0);
        assert_eq!(s.std, 1.0);
        assert_eq!(Stat::of([]), Stat::default());
    }

    #[test]
    fn threshold_needs_every_later_point_below() {
        let s = vec![
            point(20, 3, 0.01),
            point(40, 3, 0.2),
            point(60, 3, 0.07),
            point(80, 3, 0.03),
            point(90, 1, 0.5),
        ];
        assert_eq!(stays_below(&s, 3, 0..4, 0.10), Some(60));
        assert_eq!(stays_below(&s, 3, 0..4, 0.05), Some(80));
        assert_eq!(stays_below(&s, 3, 0..4, 0.01), None);
    }
}
