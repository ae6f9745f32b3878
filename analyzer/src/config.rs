//! The analysis configuration: one TOML document (see `samples/analysis.toml`), overridable with
//! `--set key=value` using dotted keys. Key names are a contract.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Components smaller than this are measured exactly by traversals each time they change, by
/// default (`global.diameter_exact_below`); larger ones are certified within the tolerance.
pub const DIAMETER_EXACT_BELOW: u32 = 64;

/// Probability `p` of testing, offline, the neighbours of `v'` the planner did not try.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Probability {
    /// A fixed probability in [0, 1].
    Fixed(f64),
    /// `inverse-degree`: p = 1 / degree of v'.
    Named(InverseDegree),
    /// `auto`: p = 1 for tree planners (the seed: incremental planners "should be done with high
    /// values of p", a tree node's only logged attempt being its parent edge), p = 0 for roadmap
    /// planners, whose k-closest attempts already test most neighbours. Resolved per log by
    /// [`Config::for_run`], and the summary shows the value used.
    Auto(Auto),
}

/// The `inverse-degree` keyword.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum InverseDegree {
    /// p = 1 / degree.
    #[serde(rename = "inverse-degree")]
    InverseDegree,
}

/// How diameters are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DiameterMode {
    /// Certified: a proven interval [lower, upper] with upper <= lower x (1 +
    /// `global.diameter_tolerance`), kept across bins from a few sources' distances
    /// ([`crate::diameter_certified`]); the reported diameter is `lower`.
    Auto,
    /// BFS sweeps (4-sweep, after Corneil, Dragan and Köhler) with a bounded iFUB proof: a
    /// lower bound, usually exact, with the proof's upper bound.
    Sweep,
    /// Certified with tolerance 0: proven exact.
    Exact,
}

/// How the start of a learning stage is found from the two rates of change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageRule {
    /// The seed's: the first bin i >= k at which both rates are below the threshold, a moment
    /// a planner can act on while it plans.
    FirstFall,
    /// The first bin after which both rates stay below the threshold until the log ends (it
    /// needs the whole log, and moves with the log's length).
    StayBelow,
}

/// What a path's length counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DiameterWeight {
    /// Edges (hop count).
    Hops,
    /// Edge weights (motion lengths).
    Length,
    /// The local planner's interpolation steps of each edge (II.B.1: "a distance estimation
    /// based on the number of steps interpolated by the local planner"): its logged collision
    /// checks plus one, the segments of a straight-line local planner that checks each
    /// intermediate configuration once.
    Steps,
}

impl DiameterWeight {
    /// The weight of an added edge of `length` whose motion took `checks` collision checks.
    pub fn edge(self, length: f64, checks: u64) -> f64 {
        match self {
            DiameterWeight::Steps => checks.saturating_add(1) as f64,
            DiameterWeight::Hops | DiameterWeight::Length => length,
        }
    }
}

/// Node-level settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    /// E_t: a node is cc-expand when E(v) >= E_t.
    pub expansion_threshold: f64,
    /// p: a number in [0, 1] or `inverse-degree`.
    pub expansion_probability: Probability,
    /// Seed of the offline connection tests (p > 0).
    pub seed: u64,
}

impl Default for NodeConfig {
    fn default() -> Self {
        NodeConfig {
            expansion_threshold: 0.5,
            expansion_probability: Probability::Auto(Auto::Auto),
            seed: 1,
        }
    }
}

/// Global-level settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GlobalConfig {
    /// k: bins in the rate-of-change window.
    pub window: usize,
    /// `auto`, `sweep` or `exact`.
    pub diameter: DiameterMode,
    /// `steps` (the local planner's steps, the text's II.B.1; the default), `length` (motion
    /// lengths) or `hops`.
    pub diameter_weight: DiameterWeight,
    /// `auto` stops refining a diameter once upper <= lower x (1 + this); in [0, 1].
    pub diameter_tolerance: f64,
    /// Components under this many nodes are measured exactly (the sweep's proof run to the end)
    /// in `auto` and `exact` mode; bigger ones keep certified sources.
    pub diameter_exact_below: u32,
    /// Bins between diameter updates, or `auto`: every bin. Skipped bins repeat the last values
    /// (`diameter_bin` in bins.csv says which bin they are from).
    pub diameter_every: Every,
}

impl Default for GlobalConfig {
    fn default() -> Self {
        GlobalConfig {
            window: 4,
            diameter: DiameterMode::Auto,
            diameter_weight: DiameterWeight::Steps,
            diameter_tolerance: 0.001,
            diameter_exact_below: DIAMETER_EXACT_BELOW,
            diameter_every: Every::Auto(Auto::Auto),
        }
    }
}

/// Learning-stage settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StagesConfig {
    /// t_hg, t_md, t_lw: thresholds on the rate of change of both diameters.
    pub thresholds: [f64; 3],
    /// `first-fall` (the seed's) or `stay-below`; summary.json and bins.csv report both.
    pub rule: StageRule,
}

impl Default for StagesConfig {
    fn default() -> Self {
        StagesConfig {
            thresholds: [0.1, 0.05, 0.02],
            rule: StageRule::FirstFall,
        }
    }
}

/// The per-node feature that simple-feature regions split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Feature {
    /// V_g, the visibility ratio of growth sites (nodes never used as one form their own group).
    Visibility,
    /// E(v), the expansion ratio (unclassified nodes form their own group).
    Expansion,
}

/// A radius: a number, or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Radius {
    /// A C-space distance.
    Fixed(f64),
    /// The keyword `auto`.
    Auto(Auto),
}

/// The `auto` keyword.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Auto {
    /// Chosen from the log.
    #[serde(rename = "auto")]
    Auto,
}

/// Region-level settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RegionsConfig {
    /// Compute region metrics at all.
    pub enabled: bool,
    /// Feature of the simple-feature regions.
    pub feature: Feature,
    /// Cut points of the feature into low / medium / high.
    pub cuts: [f64; 2],
    /// Radius of coverage regions (C-space distance), or `auto`: 1.15 x the planner's expansion
    /// step, or for planners without one 1.15 x 5 % of the translation bounds' diagonal.
    pub coverage_radius: Radius,
    /// Depth of the axis-aligned splits.
    pub axis_depth: u32,
    /// A box is split only if it holds at least twice this many samples.
    pub axis_min_samples: u64,
    /// Bins between walks of the regions' restricted roadmaps (components, diameters), or
    /// `auto`: every bin up to 200 nodes, then every nodes / 100 bins (at 20-node bins, each
    /// time the roadmap has grown by a fifth, so the walks cost a constant times the roadmap).
    /// Rows say which bin their subgraph figures are from.
    pub subgraph_every: Every,
    /// Bins between rows of `regions.csv` and `region_dofs.csv`, or `auto`: every bin while the
    /// roadmap has at most 5000 nodes, then the bins of the subgraph walks (and the last). A row
    /// per region and bin grows as regions x bins: past a few thousand nodes that is most of
    /// the analysis' time and memory.
    pub rows_every: Every,
}

/// A bin interval: a number, or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Every {
    /// Every this many bins.
    Fixed(u64),
    /// The keyword `auto`.
    Auto(Auto),
}

impl Every {
    /// The interval at `nodes` nodes: `auto` is 1 until the roadmap has twice `scale` nodes,
    /// then nodes / `scale`.
    pub fn at(self, nodes: u64, scale: u64) -> u64 {
        match self {
            Every::Fixed(k) => k.max(1),
            Every::Auto(_) => (nodes / scale.max(1)).max(1),
        }
    }
}

impl Default for RegionsConfig {
    fn default() -> Self {
        RegionsConfig {
            enabled: true,
            feature: Feature::Visibility,
            cuts: [1.0 / 3.0, 2.0 / 3.0],
            coverage_radius: Radius::Auto(Auto::Auto),
            axis_depth: 3,
            axis_min_samples: 20,
            subgraph_every: Every::Auto(Auto::Auto),
            rows_every: Every::Auto(Auto::Auto),
        }
    }
}

/// The whole analysis configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// n: new nodes per bin.
    pub bin_size: u64,
    /// Node-level metrics.
    pub node: NodeConfig,
    /// Global-level metrics.
    pub global: GlobalConfig,
    /// Learning stages.
    pub stages: StagesConfig,
    /// Region-level metrics.
    pub regions: RegionsConfig,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            bin_size: 20,
            node: NodeConfig::default(),
            global: GlobalConfig::default(),
            stages: StagesConfig::default(),
            regions: RegionsConfig::default(),
        }
    }
}

fn bad(where_: &str, m: impl std::fmt::Display) -> Error {
    Error::Config(format!("{where_}: {m}"))
}

/// The widest rate-of-change window, in bins: the rate at each bin sums this many terms.
pub const MAX_WINDOW: usize = 10_000;

impl Config {
    /// Reads a config file (if any), applies `key=value` overrides, and checks ranges.
    pub fn load(file: Option<&Path>, sets: &[String]) -> Result<Config> {
        let mut table: toml::Table = match file {
            Some(p) => {
                let text = planscope_problems::files::read_toml_text(p).map_err(|e| Error::Io {
                    path: p.into(),
                    source: e,
                })?;
                text.parse().map_err(|e: toml::de::Error| {
                    bad(&p.display().to_string(), e.to_string().trim_end())
                })?
            }
            None => toml::Table::new(),
        };
        for s in sets {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| bad(&format!("--set {s}"), "expected key=value"))?;
            let (k, v) = (k.trim(), v.trim());
            // Values are TOML; a bare word that is not (inverse-degree, sweep) is taken as a string.
            let value: toml::Value = format!("x = {v}")
                .parse::<toml::Table>()
                .ok()
                .and_then(|mut t| t.remove("x"))
                .unwrap_or_else(|| toml::Value::String(v.to_string()));
            let mut parts: Vec<&str> = k.split('.').collect();
            let last = parts.pop().unwrap_or_default();
            let mut t = &mut table;
            for p in parts {
                t = t
                    .entry(p.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| bad(&format!("--set {k}"), format!("'{p}' is not a section")))?;
            }
            t.insert(last.to_string(), value);
        }
        let what = file
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "--set".into());
        let c: Config = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| bad(&what, in_words(&e.to_string())))?;
        c.check()?;
        Ok(c)
    }

    fn check(&self) -> Result<()> {
        if self.bin_size == 0 {
            return Err(bad("bin_size", "must be at least 1"));
        }
        let e = self.node.expansion_threshold;
        if !(0.0..=1.0).contains(&e) {
            return Err(bad(
                "node.expansion_threshold",
                format!("{e} is not in [0, 1]"),
            ));
        }
        if let Probability::Fixed(p) = self.node.expansion_probability {
            if !(0.0..=1.0).contains(&p) {
                return Err(bad(
                    "node.expansion_probability",
                    format!("{p} is not in [0, 1] (or use \"inverse-degree\")"),
                ));
            }
        }
        if self.global.diameter_every == Every::Fixed(0) {
            return Err(bad(
                "global.diameter_every",
                "must be at least 1 (or \"auto\")",
            ));
        }
        let tol = self.global.diameter_tolerance;
        if !(0.0..=1.0).contains(&tol) {
            return Err(bad(
                "global.diameter_tolerance",
                format!("{tol} is not in [0, 1]"),
            ));
        }
        if !(1..=MAX_WINDOW).contains(&self.global.window) {
            return Err(bad(
                "global.window",
                format!("{} is not in 1..={MAX_WINDOW} bins", self.global.window),
            ));
        }
        if self
            .stages
            .thresholds
            .iter()
            .any(|t| !(t.is_finite() && *t > 0.0))
        {
            return Err(bad("stages.thresholds", "must be three positive numbers"));
        }
        let [hg, md, lw] = self.stages.thresholds;
        if !(hg >= md && md >= lw) {
            return Err(bad(
                "stages.thresholds",
                format!("[{hg}, {md}, {lw}] must not increase (t_hg >= t_md >= t_lw)"),
            ));
        }
        let [c1, c2] = self.regions.cuts;
        if !(c1.is_finite() && c2.is_finite() && c1 <= c2) {
            return Err(bad(
                "regions.cuts",
                "must be two numbers, the first not above the second",
            ));
        }
        if self.regions.rows_every == Every::Fixed(0) {
            return Err(bad(
                "regions.rows_every",
                "must be at least 1 (or \"auto\")",
            ));
        }
        if self.regions.subgraph_every == Every::Fixed(0) {
            return Err(bad(
                "regions.subgraph_every",
                "must be at least 1 (or \"auto\")",
            ));
        }
        if let Radius::Fixed(r) = self.regions.coverage_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(
                    "regions.coverage_radius",
                    format!("{r} is not a positive number (or use \"auto\")"),
                ));
            }
        }
        Ok(())
    }

    /// p as written in the config.
    pub fn probability_text(&self) -> String {
        match self.node.expansion_probability {
            Probability::Fixed(p) => p.to_string(),
            Probability::Named(_) => "inverse-degree".into(),
            Probability::Auto(_) => "auto".into(),
        }
    }

    /// The configuration for a log of the run `start` describes: `auto` p becomes 1 for a tree
    /// planner's log (one with an expansion step) and 0 otherwise.
    pub fn for_run(&self, start: &planscope_schemas::RunStart) -> Config {
        let mut c = self.clone();
        if let Probability::Auto(_) = c.node.expansion_probability {
            let p = if start.planner.expansion_step.is_some() {
                1.0
            } else {
                0.0
            };
            c.node.expansion_probability = Probability::Fixed(p);
        }
        c
    }

    /// Whether offline connection tests are wanted (p > 0 or inverse-degree).
    pub fn needs_problem(&self) -> bool {
        !matches!(self.node.expansion_probability, Probability::Fixed(p) if p == 0.0)
    }
}

/// A serde error on one line, in words: "bin_size: integer `-3` is not a whole number of at
/// least 0" rather than "invalid value: integer `-3`, expected u64" and "in `bin_size`" on a
/// second line.
fn in_words(message: &str) -> String {
    let mut key = None;
    let mut parts = Vec::new();
    for line in message.lines().map(str::trim).filter(|l| !l.is_empty()) {
        match line.strip_prefix("in `").and_then(|l| l.strip_suffix('`')) {
            Some(k) => key = Some(k.to_string()),
            None => parts.push(line.to_string()),
        }
    }
    let mut text = parts.join("; ");
    for (rust, words) in [
        ("expected u64", "expected a whole number of at least 0"),
        ("expected u32", "expected a whole number of at least 0"),
        ("expected usize", "expected a whole number of at least 0"),
        ("expected f64", "expected a number"),
    ] {
        text = text.replace(rust, words);
    }
    let text = text
        .strip_prefix("invalid value: ")
        .unwrap_or(&text)
        .to_string();
    match key {
        Some(k) => format!("{k}: {text}"),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_types_are_one_line_in_words_naming_the_key() {
        for (set, want) in [
            (
                "bin_size=-3",
                "bin_size: integer `-3`, expected a whole number of at least 0",
            ),
            (
                "global.window=1.5",
                "global.window: invalid type: floating point `1.5`",
            ),
            ("bin_size=abc", "bin_size: invalid type: string \"abc\""),
        ] {
            let e = Config::load(None, &[set.into()]).unwrap_err().to_string();
            assert!(e.contains(want), "{set}: {e}");
            assert!(!e.contains('\n') && !e.contains("u64"), "{set}: {e}");
        }
    }

    #[test]
    fn sets_override_and_are_checked() {
        let c = Config::load(
            None,
            &["node.expansion_threshold=0.6".into(), "bin_size=10".into()],
        )
        .unwrap();
        assert_eq!(c.node.expansion_threshold, 0.6);
        assert_eq!(c.bin_size, 10);
        let c = Config::load(None, &["node.expansion_probability=inverse-degree".into()]).unwrap();
        assert_eq!(
            c.node.expansion_probability,
            Probability::Named(InverseDegree::InverseDegree)
        );
        let c = Config::load(
            None,
            &[
                "global.diameter=exact".into(),
                "global.diameter_weight=length".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.global.diameter, DiameterMode::Exact);
        assert!(Config::load(None, &["node.expansion_probability=2".into()]).is_err());
        assert!(Config::load(None, &["node.colour=2".into()])
            .unwrap_err()
            .to_string()
            .contains("colour"));
        assert!(Config::load(None, &["bin_size=0".into()]).is_err());
        assert!(Config::load(None, &["stages.thresholds=[0.1, 0.05]".into()]).is_err());
        let e = Config::load(None, &["stages.thresholds=[0.01, 0.05, 0.1]".into()]).unwrap_err();
        assert!(e.to_string().contains("must not increase"), "{e}");
        let e = Config::load(None, &["global.window=100000000000".into()]).unwrap_err();
        assert!(e.to_string().contains("global.window"), "{e}");
        for bad in ["2", "-0.1", "nan"] {
            let e = Config::load(None, &[format!("global.diameter_tolerance={bad}")]).unwrap_err();
            assert!(e.to_string().contains("global.diameter_tolerance"), "{e}");
        }
        let c = Config::load(None, &["global.diameter_tolerance=0".into()]).unwrap();
        assert_eq!(c.global.diameter_tolerance, 0.0);
    }
}
