//! What an analysis found, and its files: `bins.csv`, `nodes.csv` and `summary.json` (columns
//! documented in `docs/analysis.md`). Everything is written from ordered data, so the same log
//! and config give byte-identical files.

use crate::columns::{self, Cell as _};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::fixed::Six;
use crate::fold::Findings;
use crate::metrics::node_class::NodeClass;
use crate::regions::RegionRow;
use planscope_schemas::{PerClass, RunEnd, RunStart, Stage};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A bin's stage by its name, empty while unlabelled.
fn stage_or_empty<S: serde::Serializer>(s: &Option<Stage>, ser: S) -> Result<S::Ok, S::Error> {
    ser.serialize_str(s.map_or("", Stage::name))
}

/// One row of `bins.csv`; counts are cumulative unless named `new_`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Bin {
    /// Bin index from 0.
    pub bin: u64,
    /// Nodes at the end of the bin.
    pub nodes: u64,
    /// Samples drawn.
    pub samples: u64,
    /// Valid samples.
    pub valid_samples: u64,
    /// Collision checks (samples and motions).
    pub checks: u64,
    /// Local-planner calls.
    pub edges_tried: u64,
    /// Edges in the graph.
    pub edges_added: u64,
    /// Log time at the end of the bin.
    pub log_time: u64,
    /// Seconds since the run started, under the wall clock.
    pub time_s: Option<f64>,
    /// Connected components.
    pub components: u64,
    /// Nodes of the largest component.
    pub largest_component: u64,
    /// Diameter of the largest component.
    pub max_diameter: f64,
    /// Sum of all components' diameters.
    pub sum_diameter: f64,
    /// Proven upper bound of `max_diameter` (equal to it where exact).
    pub max_diameter_upper: f64,
    /// Proven upper bound of `sum_diameter`.
    pub sum_diameter_upper: f64,
    /// Bin whose end the diameters were measured at (`global.diameter_every`).
    pub diameter_bin: u64,
    /// Rate of change of `max_diameter` (equation 6.1).
    pub delta_max_diameter: f64,
    /// Rate of change of `sum_diameter`.
    pub delta_sum_diameter: f64,
    /// Learning stage, by `stages.rule` (`None` until the run's end labels the bins).
    #[serde(serialize_with = "stage_or_empty")]
    pub stage: Option<Stage>,
    /// Learning stage by the first-fall rule.
    #[serde(serialize_with = "stage_or_empty")]
    pub stage_first_fall: Option<Stage>,
    /// Learning stage by the stay-below rule.
    #[serde(serialize_with = "stage_or_empty")]
    pub stage_stay_below: Option<Stage>,
    /// Every component's diameter at this bin is proven exact (false: some are lower bounds).
    pub diameter_exact: bool,
    /// New nodes of each class in this bin (create, merge, expand, oversample).
    pub new_nodes: PerClass<u64>,
    /// Nodes of each class so far.
    pub classified: PerClass<u64>,
    /// Nodes used as growth sites so far.
    pub growth_sites: u64,
    /// Growth sites with V_g in [0,1/3), [1/3,2/3), [2/3,1].
    pub visibility: [u64; 3],
    /// Witness queries solved at least once.
    pub queries_solved: u64,
    /// Coverage regions and growth sites (when coverage regions are computed).
    pub coverage: Option<(u64, u64)>,
}

/// One row of `nodes.csv`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct NodeRow {
    /// Node id.
    pub node: u64,
    /// Bin it arrived in.
    pub bin: u64,
    /// Planner iteration.
    pub iteration: u64,
    /// Tree, for tree planners.
    pub tree: Option<u32>,
    /// Class.
    pub class: Option<NodeClass>,
    /// E(v).
    pub expansion: f64,
    /// Name (smallest node id) of its component once its attempts were in.
    pub component: u32,
    /// Growth attempts at it (a_g).
    pub growth_attempts: u32,
    /// Successful ones (s_g).
    pub growth_successes: u32,
    /// V_g = s_g / a_g; none if never a growth site.
    pub visibility: Option<f64>,
    /// Neighbour pairs tested offline for its class (p > 0).
    pub offline_tests: u32,
    /// Final region memberships: feature group, coverage regions (`;`-separated), gap box,
    /// gain box.
    pub regions: [String; 4],
}

/// One class's totals.
#[derive(Debug, Clone, Serialize)]
pub struct ClassTotal {
    /// Nodes of the class.
    pub count: u64,
    /// Their share of all nodes.
    pub proportion: f64,
}

/// Growth-site visibility totals (seed Table I).
#[derive(Debug, Clone, Serialize)]
pub struct VisibilityTotal {
    /// Shares of all nodes, as the seed's Table I gives them: growth sites with V_g in
    /// [0, 1/3), [1/3, 2/3) and [2/3, 1], and nodes never used as a growth site.
    pub of_nodes: VisibilityOfNodes,
    /// Nodes used as growth sites.
    pub growth_sites: u64,
    /// Their share of all nodes.
    pub growth_site_fraction: f64,
    /// Share of growth sites with V_g in [0, 1/3).
    pub low: f64,
    /// ... in [1/3, 2/3).
    pub mid: f64,
    /// ... in [2/3, 1].
    pub high: f64,
}

/// Table I's visibility shares: of all nodes.
#[derive(Debug, Clone, Serialize)]
pub struct VisibilityOfNodes {
    /// Growth sites with V_g in [0, 1/3), over all nodes.
    pub low: f64,
    /// ... in [1/3, 2/3).
    pub mid: f64,
    /// ... in [2/3, 1].
    pub high: f64,
    /// Nodes never used as a growth site.
    pub not_sites: f64,
}

/// A learning-stage transition.
#[derive(Debug, Clone, Serialize)]
pub struct Crossing {
    /// The threshold on both diameters' rates of change.
    pub threshold: f64,
    /// The bin the stage starts at by the rule of the list (null: never).
    pub bin: Option<u64>,
    /// Nodes at the end of that bin: the node at which the rule fired (the bin's rates of change
    /// are known only once it closes).
    pub nodes: Option<u64>,
}

/// The `regions` section of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RegionsSummary {
    /// Coverage radius used (null: no coverage regions, the log's C-space is not one planscope knows).
    pub coverage_radius: Option<f64>,
    /// Coverage regions at the end.
    pub coverage_regions: u64,
    /// Coverage regions / growth sites at the end.
    pub coverage_rate: f64,
    /// Final axis-aligned boxes per split family.
    pub boxes: BTreeMap<&'static str, Vec<String>>,
    /// Every region's statistics at the last bin (all families).
    pub last_bin: Vec<RegionRow>,
}

/// The goal region of the problem and when the roadmap first reached it (seed Table X).
#[derive(Debug, Clone, Serialize)]
pub struct GoalRegionSummary {
    /// Centre (translation coordinates).
    pub center: Vec<f64>,
    /// Radius.
    pub radius: f64,
    /// The first node inside it (null: never).
    pub reached: Option<GoalReached>,
}

/// The first node whose translation lies in the goal region.
#[derive(Debug, Clone, Serialize)]
pub struct GoalReached {
    /// Samples drawn up to and including the node's.
    pub samples: u64,
    /// Nodes then (the node included).
    pub nodes: u64,
    /// Log time of the node.
    pub log_time: u64,
}

/// The first moment every witness query of the run had been solved (the end of the first query
/// round in which each was solved at least once), as OMPL's benchmarks report it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FirstSolution {
    /// Nodes then.
    pub nodes: u64,
    /// Samples drawn until then.
    pub samples: u64,
    /// Collision checks made until then (samples, motions and query attachments).
    pub checks: u64,
    /// Log time of that round's last query.
    pub log_time: u64,
    /// Seconds from the start of the run (wall-clock logs only).
    pub seconds: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The log file.
    pub log: String,
    /// SHA-256 of the log file, to tie the analysis to its input.
    pub log_sha256: String,
    /// The configuration used (re-run with it for the same result).
    pub config: Config,
    /// planscope version that analyzed.
    pub analyzer_version: String,
    /// Planner name.
    pub planner: String,
    /// The planner's parameters as recorded (runs are grouped on them).
    pub params: BTreeMap<String, serde_json::Value>,
    /// Problem name.
    pub problem: String,
    /// Seed of the run.
    pub seed: u64,
    /// When the run started (RFC 3339; null under the logical clock).
    pub started_at: Option<String>,
    /// SHA-256 of the embedded problem file.
    pub problem_sha256: String,
    /// How the log's times were stamped (modeling times need `wall`).
    pub clock: planscope_schemas::Clock,
    /// The log ended without its footer or `/run/end`.
    pub truncated: bool,
    /// Nodes.
    pub nodes: u64,
    /// Edges in the graph.
    pub edges: u64,
    /// Connected components.
    pub components: u64,
    /// Nodes of the largest component.
    pub largest_component: u64,
    /// Diameter of the largest component.
    pub max_diameter: f64,
    /// Sum of component diameters.
    pub sum_diameter: f64,
    /// Node classes.
    pub classes: BTreeMap<&'static str, ClassTotal>,
    /// Growth-site visibility.
    pub visibility: VisibilityTotal,
    /// Transitions for t_hg, t_md, t_lw, by `stages.rule`.
    pub stages: Vec<Crossing>,
    /// The same by the first-fall rule: the first bin i >= k where both rates are below.
    pub stages_first_fall: Vec<Crossing>,
    /// The same by the stay-below rule: the first bin after which both stay below.
    pub stages_stay_below: Vec<Crossing>,
    /// Goal region reached (null: the problem has none, or is not embedded).
    pub goal_region: Option<GoalRegionSummary>,
    /// Node count at which each witness query was first solved (null: never).
    pub queries_first_solved: BTreeMap<String, Option<u64>>,
    /// When every witness query had first been solved (null: never, or no queries).
    pub first_solution: Option<FirstSolution>,
    /// Length of the first witness query's last path found (its final solution; null: never
    /// solved).
    pub solution_length: Option<f64>,
    /// Local-planner calls made offline for node classes (p > 0), and their collision checks.
    pub offline_tests: Option<(u64, u64)>,
    /// Component diameters computed during the replay.
    pub diameter_computations: u64,
    /// Of those, the ones not proven exact: certified intervals wider than a point (`auto`), or
    /// the sweep's lower bounds where its budget ran out (`sweep`).
    pub diameter_lower_bounds: u64,
    /// Full traversals the certified diameters spent (sources set up, one-off eccentricities):
    /// their cost beyond the per-edge updates.
    pub diameter_traversals: u64,
    /// Times a component's sources were chosen again (re-centred).
    pub diameter_recentred: u64,
    /// Region-level metrics (null when disabled).
    pub regions: Option<RegionsSummary>,
    /// What `record --stop-at` decided while planning (the log's `planscope.stop-at` record:
    /// stage, threshold, rule, bin, nodes, config), if it did; `stages` holds the same
    /// crossing, found again after the fact.
    pub stop_at: Option<BTreeMap<String, String>>,
    /// Per-phase metrics (`phases.csv`): one row per planner of a `record --switch-at` run,
    /// one for a run of one planner.
    pub phases: Vec<crate::metrics::phases::PhaseRow>,
    /// The run's `/run/end`, if present.
    pub run_end: Option<RunEnd>,
}

/// The full result of analyzing one log.
#[derive(Debug, Clone)]
pub struct Report {
    /// The summary.
    pub summary: Summary,
    /// One row per bin.
    pub bins: Vec<Bin>,
    /// One row per node.
    pub nodes: Vec<NodeRow>,
    /// One row per region per bin.
    pub regions: Vec<RegionRow>,
}

/// `a / b`, or 0 when `b` is 0 (shares of empty totals).
pub fn share(a: u64, b: u64) -> f64 {
    if b == 0 {
        0.0
    } else {
        a as f64 / b as f64
    }
}

/// Names of the three stage thresholds of `stages.thresholds`, in order.
pub const STAGE_NAMES: [&str; 3] = ["t_hg", "t_md", "t_lw"];

impl Report {
    /// The report of the log at `path` (whose `/run/start` is `start` and whose SHA-256 is
    /// `log_sha256`) from what the folds found under `config`.
    pub fn new(
        path: &Path,
        start: &RunStart,
        log_sha256: String,
        config: Config,
        findings: Findings,
    ) -> Report {
        let Findings {
            bins,
            nodes,
            regions,
            regions_summary,
            crossings,
            crossings_first_fall,
            crossings_stay_below,
            queries_first_solved,
            first_solution,
            solution_length,
            offline_tests,
            diameter_work: (diameter_computations, diameter_lower_bounds),
            diameter_traversals,
            goal_region,
            run_end,
            truncated,
            phases,
        } = findings;
        let last = bins.last().cloned().unwrap_or_default();
        let n = last.nodes;
        let classes = last
            .classified
            .iter()
            .map(|(c, &k)| {
                (
                    c.name(),
                    ClassTotal {
                        count: k,
                        proportion: share(k, n),
                    },
                )
            })
            .collect();
        let sites = last.growth_sites;
        let visibility = VisibilityTotal {
            of_nodes: VisibilityOfNodes {
                low: share(last.visibility[0], n),
                mid: share(last.visibility[1], n),
                high: share(last.visibility[2], n),
                not_sites: share(n.saturating_sub(sites), n),
            },
            growth_sites: sites,
            growth_site_fraction: share(sites, n),
            low: share(last.visibility[0], sites),
            mid: share(last.visibility[1], sites),
            high: share(last.visibility[2], sites),
        };
        let listed = |crossings: [Option<usize>; 3]| -> Vec<Crossing> {
            crossings
                .iter()
                .zip(config.stages.thresholds)
                .map(|(c, t)| Crossing {
                    threshold: t,
                    bin: c.map(|b| b as u64),
                    nodes: c.map(|b| bins.get(b).map_or(0, |x| x.nodes)),
                })
                .collect()
        };
        let stages = listed(crossings);
        let stages_first_fall = listed(crossings_first_fall);
        let stages_stay_below = listed(crossings_stay_below);
        let summary = Summary {
            log: path.display().to_string(),
            log_sha256,
            config,
            analyzer_version: env!("CARGO_PKG_VERSION").into(),
            planner: start.planner.name.clone(),
            params: start.planner.params.clone(),
            problem: start.problem.name.clone(),
            seed: start.seed,
            started_at: start.started_at.clone(),
            problem_sha256: start.problem.sha256.clone(),
            clock: start.clock,
            truncated,
            nodes: n,
            edges: last.edges_added,
            components: last.components,
            largest_component: last.largest_component,
            max_diameter: last.max_diameter,
            sum_diameter: last.sum_diameter,
            classes,
            visibility,
            stages,
            stages_first_fall,
            stages_stay_below,
            goal_region,
            queries_first_solved,
            first_solution,
            solution_length,
            offline_tests,
            diameter_computations,
            diameter_lower_bounds,
            diameter_traversals: diameter_traversals.0,
            diameter_recentred: diameter_traversals.1,
            regions: regions_summary,
            stop_at: None,
            phases,
            run_end,
        };
        Report {
            summary,
            bins,
            nodes,
            regions,
        }
    }

    /// `bins.csv`.
    pub fn bins_csv(&self) -> String {
        columns::csv(columns::BINS, &self.bins)
    }

    /// `phases.csv`.
    pub fn phases_csv(&self) -> String {
        columns::csv(columns::PHASES, &self.summary.phases)
    }

    /// `nodes.csv`.
    pub fn nodes_csv(&self) -> String {
        columns::csv(columns::NODES, &self.nodes)
    }

    /// `regions.csv`.
    pub fn regions_csv(&self) -> String {
        columns::csv(columns::REGIONS, &self.regions)
    }

    /// `memberships.csv`: the final region memberships of `nodes.csv` as a long table, one row
    /// per (node, family, region), so no cell holds a list.
    pub fn memberships_csv(&self) -> String {
        let mut v = Vec::new();
        let _ = self.write_memberships(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }

    fn write_memberships(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut s = String::from("node,family,region\n");
        for n in &self.nodes {
            for (family, names) in ["feature", "coverage", "gap", "gain"]
                .iter()
                .zip(&n.regions)
            {
                for r in names.split(';').filter(|r| !r.is_empty()) {
                    n.node.put(&mut s);
                    s.push(',');
                    s.push_str(family);
                    s.push(',');
                    columns::field(r).put(&mut s);
                    s.push('\n');
                }
            }
            if s.len() >= columns::SPILL {
                out.write_all(s.as_bytes())?;
                s.clear();
            }
        }
        out.write_all(s.as_bytes())
    }

    /// `region_dofs.csv`: `regions.csv`'s per-coordinate lists as a long table, one row per
    /// (bin, family, region, coordinate): its standard deviation and its rank from the most
    /// constrained (0) on.
    pub fn region_dofs_csv(&self) -> String {
        let mut v = Vec::new();
        let _ = self.write_region_dofs(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }

    fn write_region_dofs(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut s = String::from("bin,family,region,coordinate,dof,std,constrained_rank\n");
        for r in &self.regions {
            for (rank, &i) in r.order.iter().enumerate() {
                let name = r.constrained.get(rank).map(String::as_str).unwrap_or("");
                let std = r.dof_std.get(i).copied().unwrap_or(f64::NAN);
                r.bin.put(&mut s);
                s.push(',');
                s.push_str(r.family);
                s.push(',');
                columns::field(&r.region).put(&mut s);
                s.push(',');
                columns::field(name).put(&mut s);
                s.push(',');
                i.put(&mut s);
                s.push(',');
                Six(std).put(&mut s);
                s.push(',');
                rank.put(&mut s);
                s.push('\n');
            }
            if s.len() >= columns::SPILL {
                out.write_all(s.as_bytes())?;
                s.clear();
            }
        }
        out.write_all(s.as_bytes())
    }

    /// `summary.json`.
    pub fn summary_json(&self) -> String {
        let mut j = serde_json::to_string_pretty(&self.summary)
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        j.push('\n');
        j
    }

    /// Writes `bins.csv`, `nodes.csv` and `summary.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let werr = |p: &Path, e: std::io::Error| Error::Report {
            path: p.into(),
            source: e,
        };
        std::fs::create_dir_all(dir).map_err(|e| werr(dir, e))?;
        type Fill<'r> = Box<dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()> + 'r>;
        // Streamed: the region tables run to tens of megabytes, which as whole strings cost
        // their memory and its page faults twice over.
        let files: [(&str, Fill); 7] = [
            (
                "bins.csv",
                Box::new(|w| columns::write_csv(columns::BINS, &self.bins, w)),
            ),
            (
                "nodes.csv",
                Box::new(|w| columns::write_csv(columns::NODES, &self.nodes, w)),
            ),
            (
                "phases.csv",
                Box::new(|w| columns::write_csv(columns::PHASES, &self.summary.phases, w)),
            ),
            (
                "regions.csv",
                Box::new(|w| columns::write_csv(columns::REGIONS, &self.regions, w)),
            ),
            ("memberships.csv", Box::new(|w| self.write_memberships(w))),
            ("region_dofs.csv", Box::new(|w| self.write_region_dofs(w))),
            (
                "summary.json",
                Box::new(|w| w.write_all(self.summary_json().as_bytes())),
            ),
        ];
        for (name, fill) in files {
            let p = dir.join(name);
            planscope_problems::files::write_atomic_with(&p, |w| fill(w))
                .map_err(|e| werr(&p, e))?;
        }
        Ok(())
    }
}

/// SHA-256 of a file, hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    use sha2::{Digest, Sha256};
    let mut f = std::fs::File::open(path).map_err(|e| Error::Io {
        path: path.into(),
        source: e,
    })?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = std::io::Read::read(&mut f, &mut buf).map_err(|e| Error::Io {
            path: path.into(),
            source: e,
        })?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
