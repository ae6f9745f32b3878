//! Many runs compared: every log analyzed (in parallel), runs grouped by (problem, planner,
//! parameters), and per group the seed's aggregate views: mean and standard deviation per node
//! count ([`Series`]), the node count after which the deviation of the node-type and region
//! populations stays below 0.10 and 0.05 (Tables VI-IX), the planners at the start of learning
//! decay (Tables XI-XIII) and the samples to reach the goal region (Table X).

mod benchmark;
mod tables;

pub use benchmark::{Benchmark, Spread};

use crate::error::{Error, Result};
use planscope_analyzer::columns::BINS;
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::{analyze_on, Reading};
use planscope_analyzer::report::{share, Bin, Summary};
use planscope_schemas::PerClass;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{LazyLock, Mutex};

pub use tables::{write, Tables};

/// The deviation thresholds of Tables VI-IX.
pub const STD_THRESHOLDS: [f64; 2] = [0.10, 0.05];

/// One analyzed run: its summary and bins (node and region rows are dropped).
#[derive(Debug, Clone)]
pub struct Run {
    /// The log.
    pub log: PathBuf,
    /// Its summary.
    pub summary: Summary,
    /// Its bins.
    pub bins: Vec<Bin>,
    /// Growth sites per tenth of V_g ([0, 0.1), ..., [0.9, 1]) at the end.
    pub vg_histogram: [u64; 10],
    /// The planner's label in the sweep manifest that made the log (`manifest.json` beside
    /// it), if any: runs with different labels are different groups, named by the label.
    pub label: Option<String>,
}

/// The sweep labels of `logs`, read from the `manifest.json` a sweep writes beside its logs
/// (keyed by log path). A folder without one, or a manifest that does not parse, gives none:
/// labels only name groups, so their absence is not an error.
pub fn manifest_labels(logs: &[PathBuf]) -> BTreeMap<PathBuf, String> {
    let mut dirs: BTreeMap<PathBuf, BTreeMap<String, String>> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for log in logs {
        let dir = log.parent().map(PathBuf::from).unwrap_or_default();
        let labels = dirs.entry(dir.clone()).or_insert_with(|| {
            let path = if dir.as_os_str().is_empty() {
                PathBuf::from("manifest.json")
            } else {
                dir.join("manifest.json")
            };
            std::fs::read(path)
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
                .and_then(|v| v.get("runs")?.as_array().cloned())
                .unwrap_or_default()
                .iter()
                .filter_map(|r| {
                    Some((
                        r.get("log")?.as_str()?.to_string(),
                        r.get("label")?.as_str()?.to_string(),
                    ))
                })
                .collect()
        });
        let name = log.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if let Some(l) = labels.get(name) {
            out.insert(log.clone(), l.clone());
        }
    }
    out
}

/// Growth sites per tenth of V_g.
pub fn vg_histogram(nodes: &[planscope_analyzer::report::NodeRow]) -> [u64; 10] {
    let mut h = [0u64; 10];
    for v in nodes.iter().filter_map(|r| r.visibility) {
        h[((v * 10.0) as usize).min(9)] += 1;
    }
    h
}

/// A log left out of the comparison, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    /// The log.
    pub log: String,
    /// Why.
    pub reason: String,
}

/// Expands folders into the `.mcap` files directly inside them (sorted); files stay as given.
pub fn collect_logs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let rd = std::fs::read_dir(p).map_err(|e| Error::Io {
                path: p.clone(),
                source: e,
            })?;
            // A `.mcap` entry that is not a readable file (a dangling or looping link) is kept,
            // so the analysis reports it as skipped instead of leaving it out unsaid.
            let mut logs: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "mcap") && !f.is_dir())
                .collect();
            logs.sort();
            out.extend(logs);
        } else if p.exists() || p.symlink_metadata().is_ok() {
            // A link that does not resolve is one bad log among the others (skipped with
            // its reason), not the end of the whole command.
            out.push(p.clone());
        } else {
            return Err(Error::Io {
                path: p.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
            });
        }
    }
    // A log named twice (in a folder and on its own) is compared once.
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    Ok(out)
}

/// Analyzes every log with `config` on `jobs` threads; `done` is called after each log with
/// the count so far. Logs that fail, and truncated ones, are returned as skipped; the rest in
/// the order given.
pub fn analyze_all(
    logs: &[PathBuf],
    config: &Config,
    jobs: usize,
    done: &(dyn Fn(usize) + Sync),
) -> (Vec<Run>, Vec<Skipped>) {
    let next = AtomicUsize::new(0);
    let count = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<std::result::Result<Run, String>>>> =
        Mutex::new(vec![None; logs.len()]);
    let workers = jobs.clamp(1, logs.len().max(1));
    let labels = manifest_labels(logs);
    // One log per core: each reads its own log inline rather than with a second thread.
    let reading = if workers > 1 {
        Reading::Inline
    } else {
        Reading::Thread
    };
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(log) = logs.get(i) else { break };
                // Only coverage counts of the regions reach the comparison: per-region rows are skipped.
                // A panic is a bug of ours, but it must not take the other logs down with it.
                let analyzed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    analyze_on(log, config, &mut (), reading, false)
                }));
                let r = match analyzed {
                    Err(_) => Err("the analyzer panicked on this log (a bug: please report it)".to_string()),
                    Ok(Ok(rep)) if rep.summary.truncated => Err(
                        "truncated (no footer or /run/end): a partial run is left out of the groups"
                            .to_string(),
                    ),
                    Ok(Ok(rep)) => Ok(Run {
                        log: log.clone(),
                        label: labels.get(log).cloned(),
                        vg_histogram: vg_histogram(&rep.nodes),
                        summary: rep.summary,
                        bins: rep.bins,
                    }),
                    Ok(Err(e)) => Err(e.to_string()),
                };
                if let Ok(mut v) = slots.lock() {
                    v[i] = Some(r);
                }
                done(count.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    let slots = slots.into_inner().unwrap_or_default();
    for (log, r) in logs.iter().zip(slots) {
        match r {
            Some(Ok(run)) => runs.push(run),
            Some(Err(reason)) => skipped.push(Skipped {
                log: log.display().to_string(),
                reason,
            }),
            None => skipped.push(Skipped {
                log: log.display().to_string(),
                reason: "not analyzed (a worker stopped)".into(),
            }),
        }
    }
    (runs, skipped)
}

/// Mean and standard deviation (population, over the runs) of one quantity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

impl Stat {
    /// Of the finite values in `xs` (zero when none).
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Stat {
        let v: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Stat::default();
        }
        let n = v.len() as f64;
        let rough = v.iter().sum::<f64>() / n;
        // Corrected two-pass mean: equal values give exactly that value and a zero std.
        let mean = rough + v.iter().map(|x| x - rough).sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        Stat {
            mean,
            std: var.sqrt(),
        }
    }
}

/// A quantity aggregated per node count: `series.csv`'s columns, the comparison's statistics
/// and the figures' look-ups all come from [`SERIES`]. Most are a `bins.csv` column under the
/// name compare has always given it (its unit, meaning and value are the column's, declared
/// once in `planscope_analyzer::columns`); the others need the run (its witness queries) or
/// spread a count over all nodes, and are declared here.
#[derive(Clone, Copy)]
pub struct Quantity {
    /// Name (`series.csv` has `<name>_mean` and `<name>_std`).
    pub name: &'static str,
    /// Unit, or how the value reads.
    pub unit: &'static str,
    /// What it is.
    pub meaning: &'static str,
    source: Source,
}

#[derive(Clone, Copy)]
enum Source {
    /// A `bins.csv` column's value (`NaN` where its cell is empty).
    Column(fn(&Bin) -> Option<f64>),
    /// Its value at one bin; the second argument is the run's witness-query count.
    Run(fn(&Bin, u64) -> f64),
}

impl std::fmt::Debug for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Quantity")
            .field("name", &self.name)
            .finish()
    }
}

impl Quantity {
    /// Its value at bin `b` of a run with `queries` witness queries.
    pub fn value(&self, b: &Bin, queries: u64) -> f64 {
        match self.source {
            Source::Column(v) => v(b).unwrap_or(f64::NAN),
            Source::Run(v) => v(b, queries),
        }
    }

    /// `bins.csv`'s column `column`, aggregated as `name`; a column that is not there is a
    /// bug, caught by the first comparison (and the tests).
    fn column(name: &'static str, column: &str) -> Quantity {
        let c = planscope_analyzer::columns::named(BINS, column)
            .unwrap_or_else(|| panic!("series {name}: no bins.csv column named '{column}'"));
        Quantity {
            name,
            unit: c.unit,
            meaning: c.meaning,
            source: Source::Column(c.value),
        }
    }

    const fn run(
        name: &'static str,
        unit: &'static str,
        meaning: &'static str,
        value: fn(&Bin, u64) -> f64,
    ) -> Quantity {
        Quantity {
            name,
            unit,
            meaning,
            source: Source::Run(value),
        }
    }
}

/// The quantities aggregated per node count, in `series.csv`'s order.
pub static SERIES: LazyLock<Vec<Quantity>> = LazyLock::new(|| {
    let c = Quantity::column;
    vec![
        c("cc_create", "pop_cc_create"),
        c("cc_merge", "pop_cc_merge"),
        c("cc_expand", "pop_cc_expand"),
        c("cc_oversample", "pop_cc_oversample"),
        c("max_diameter", "max_diameter"),
        c("sum_diameter", "sum_diameter"),
        c("delta_max_diameter", "delta_max_diameter"),
        c("delta_sum_diameter", "delta_sum_diameter"),
        c("components", "components"),
        c("visibility_low", "vis_low"),
        c("visibility_mid", "vis_mid"),
        c("visibility_high", "vis_high"),
        c("coverage_rate", "coverage_rate"),
        Quantity::run(
            "queries_solved",
            "share",
            "witness queries solved so far / queries",
            |b, q| share(b.queries_solved, q),
        ),
        // The text's Tables VIII-IX spread the visibility regions' populations over all nodes.
        Quantity::run(
            "visibility_low_of_nodes",
            "share",
            "nodes with V_g in [0, 1/3)",
            |b, _| share(b.visibility[0], b.nodes),
        ),
        Quantity::run(
            "visibility_mid_of_nodes",
            "share",
            "nodes with V_g in [1/3, 2/3)",
            |b, _| share(b.visibility[1], b.nodes),
        ),
        Quantity::run(
            "visibility_high_of_nodes",
            "share",
            "nodes with V_g in [2/3, 1]",
            |b, _| share(b.visibility[2], b.nodes),
        ),
    ]
});

/// The position of quantity `name` in [`SERIES`]; a name that is not there is a bug in the
/// caller, reported as such rather than read as another quantity.
pub fn series_index(name: &str) -> usize {
    SERIES
        .iter()
        .position(|s| s.name == name)
        .unwrap_or_else(|| panic!("no series quantity named '{name}'"))
}

/// The [`SERIES`] values of one bin; `queries` is the run's witness-query count.
fn values(b: &Bin, queries: usize) -> Vec<f64> {
    SERIES.iter().map(|s| s.value(b, queries as u64)).collect()
}

/// One node count of a group.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// Nodes.
    pub nodes: u64,
    /// Runs that have a bin ending at this node count.
    pub runs: usize,
    /// One [`Stat`] per name of [`SERIES`].
    pub stats: Vec<Stat>,
}

/// A group's series: one [`Point`] per node count any of its runs closed a bin at.
pub type Series = Vec<Point>;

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
