//! The output columns of `bins.csv`, `nodes.csv` and `regions.csv`, each declared once: its
//! name (the CSV header is made from these), its unit and its meaning (the tables of
//! `docs/analysis.md` are made from these, and a test keeps the two equal).

/// One output column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Name in the CSV header.
    pub name: &'static str,
    /// Unit, or how the value reads (`count`, `share`, `s`, ...).
    pub unit: &'static str,
    /// What it means.
    pub meaning: &'static str,
}

const fn c(name: &'static str, unit: &'static str, meaning: &'static str) -> Column {
    Column {
        name,
        unit,
        meaning,
    }
}

/// `bins.csv`: one row per bin; counts are cumulative (the whole log up to the end of the bin)
/// unless the name starts with `new_`.
pub const BINS: &[Column] = &[
    c("bin", "index", "bin index from 0"),
    c("nodes", "count", "nodes so far"),
    c("samples", "count", "samples drawn"),
    c("valid_samples", "count", "valid samples"),
    c("valid_ratio", "share", "valid samples / samples"),
    c("checks", "count", "collision checks (samples and motions)"),
    c("edges_tried", "count", "local-planner calls logged"),
    c("edges_added", "count", "edges in the graph"),
    c("time_s", "s", "wall-clock seconds since the run started (empty under the logical clock)"),
    c("log_time", "ns or sequence", "MCAP log time at the end of the bin (ns under the wall clock, the sequence under the logical one)"),
    c("components", "count", "connected components"),
    c("largest_component", "count", "nodes of the largest component"),
    c("max_diameter", "hops or length", "largest component diameter (`global.diameter_weight`)"),
    c("sum_diameter", "hops or length", "sum of the component diameters"),
    c("diameter_bin", "index", "the bin the diameters were measured at"),
    c("delta_max_diameter", "rate", "rate of change of max_diameter"),
    c("delta_sum_diameter", "rate", "rate of change of sum_diameter"),
    c("stage", "name", "quick-learning, model-enhancement or learning-decay"),
    c("new_cc_create", "count", "cc-create nodes that arrived in this bin"),
    c("new_cc_merge", "count", "cc-merge nodes that arrived in this bin"),
    c("new_cc_expand", "count", "cc-expand nodes that arrived in this bin"),
    c("new_cc_oversample", "count", "cc-oversample nodes that arrived in this bin"),
    c("pop_cc_create", "share", "population: share of cc-create among all nodes so far"),
    c("pop_cc_merge", "share", "population: share of cc-merge among all nodes so far"),
    c("pop_cc_expand", "share", "population: share of cc-expand among all nodes so far"),
    c("pop_cc_oversample", "share", "population: share of cc-oversample among all nodes so far"),
    c("growth_sites", "count", "nodes used as growth sites so far"),
    c("growth_site_fraction", "share", "growth sites / nodes"),
    c("vis_low", "share", "share of growth sites with V_g in [0, 1/3)"),
    c("vis_mid", "share", "share of growth sites with V_g in [1/3, 2/3)"),
    c("vis_high", "share", "share of growth sites with V_g in [2/3, 1]"),
    c("queries_solved", "count", "witness queries solved at least once so far"),
    c("coverage_regions", "count", "coverage regions (empty without coverage regions)"),
    c("coverage_rate", "share", "coverage regions / growth sites (empty without coverage regions)"),
];

/// `nodes.csv`: one row per node.
pub const NODES: &[Column] = &[
    c("node", "id", "node id"),
    c("bin", "index", "its bin"),
    c("iteration", "count", "the planner iteration that made it"),
    c(
        "tree",
        "id",
        "its tree (tree planners; empty for roadmap nodes)",
    ),
    c(
        "class",
        "name",
        "cc-create, cc-merge, cc-expand or cc-oversample",
    ),
    c("expansion", "share", "E(v)"),
    c(
        "component",
        "id",
        "component of v once its attempts were in, named by its smallest node id",
    ),
    c("growth_attempts", "count", "a_g over the whole log"),
    c("growth_successes", "count", "s_g over the whole log"),
    c(
        "visibility",
        "share",
        "V_g = s_g / a_g (empty if never a growth site)",
    ),
    c(
        "offline_tests",
        "count",
        "neighbours tested offline for this node's class (p > 0)",
    ),
    c(
        "feature_region",
        "name",
        "final visibility (or expansion) region",
    ),
    c(
        "coverage_regions",
        "names",
        "final coverage regions, `;`-separated",
    ),
    c("gap_region", "name", "final gap box"),
    c("gain_region", "name", "final information-gain box"),
];

/// `regions.csv`: one row per region and bin.
pub const REGIONS: &[Column] = &[
    c("bin", "index", "bin"),
    c(
        "family",
        "name",
        "`visibility`/`expansion`, `coverage`, `gap` or `gain`",
    ),
    c("region", "name", "region name"),
    c("nodes", "count", "member nodes"),
    c("share", "share", "member nodes / all nodes"),
    c("cc_create", "count", "cc-create members (classified ones)"),
    c("cc_merge", "count", "cc-merge members"),
    c("cc_expand", "count", "cc-expand members"),
    c("cc_oversample", "count", "cc-oversample members"),
    c("samples", "count", "samples located in it"),
    c(
        "entropy",
        "bits",
        "valid/invalid entropy of its samples (0 for the feature family)",
    ),
    c(
        "components",
        "count",
        "components of the roadmap restricted to it, as of subgraph_bin",
    ),
    c(
        "max_diameter",
        "hops or length",
        "largest diameter of the restricted roadmap",
    ),
    c("sum_diameter", "hops or length", "sum of its diameters"),
    c(
        "subgraph_bin",
        "index",
        "the bin the restricted roadmap was measured at",
    ),
    c(
        "dof_std",
        "list",
        "`;`-separated standard deviation of each coordinate over its nodes",
    ),
    c(
        "constrained",
        "names",
        "`;`-separated coordinate names, most constrained first",
    ),
    c(
        "recent_nodes",
        "count",
        "member nodes that arrived in this bin",
    ),
    c(
        "recent_cc_create",
        "count",
        "cc-create members that arrived in this bin",
    ),
    c(
        "recent_cc_merge",
        "count",
        "cc-merge members that arrived in this bin",
    ),
    c(
        "recent_cc_expand",
        "count",
        "cc-expand members that arrived in this bin",
    ),
    c(
        "recent_cc_oversample",
        "count",
        "cc-oversample members that arrived in this bin",
    ),
    c(
        "recent_samples",
        "count",
        "samples located in it in this bin",
    ),
    c("recent_entropy", "bits", "entropy of this bin's samples"),
];

/// The CSV header line of `columns`, with its newline.
pub fn header(columns: &[Column]) -> String {
    let mut s = columns.iter().map(|c| c.name).collect::<Vec<_>>().join(",");
    s.push('\n');
    s
}

/// The Markdown table of `columns` as `docs/analysis.md` shows it.
pub fn markdown_table(columns: &[Column]) -> String {
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    for c in columns {
        s.push_str(&format!("| `{}` | {} | {} |\n", c.name, c.unit, c.meaning));
    }
    s
}
