//! The output columns of `bins.csv`, `nodes.csv` and `regions.csv`, each declared once: its
//! name (the CSV header), its unit and its meaning (the tables of `docs/analysis.md`, which a
//! test keeps equal to these) and how its cell is written from a row (the CSV rows). The
//! folds fill the rows; nothing else spells a column.

use crate::fixed::{Six, SixJoined};
use crate::metrics::phases::PhaseRow;
use crate::regions::RegionRow;
use crate::rows::{share, Bin, ExtraColumn, NodeRow};
use planscope_schemas::NodeClass;
use std::fmt;

/// One output column of rows of type `R`.
pub struct Column<R: 'static> {
    /// Name in the CSV header.
    pub name: &'static str,
    /// Unit, or how the value reads (`count`, `share`, `s`, ...).
    pub unit: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// Writes the row's cell (without separators).
    pub cell: fn(&R, &mut Vec<u8>),
    /// The cell as a number: the value it writes, `None` when it is empty, text or a list of
    /// several (what compare aggregates and plots read, with no second spelling of it).
    pub value: fn(&R) -> Option<f64>,
}

/// A column: name, unit, meaning, the format of its cell and the cell's value from row `r`.
macro_rules! col {
    // Six decimals: written by [`Six`], as `{:.6}` would and several times faster.
    ($name:literal, $unit:literal, $meaning:literal, "{:.6}", |$r:ident| $value:expr) => {
        Column {
            name: $name,
            unit: $unit,
            meaning: $meaning,
            cell: |$r, out| Cell::put(($value).six(), out),
            value: |$r| Cell::number(($value).six()),
        }
    };
    ($name:literal, $unit:literal, $meaning:literal, "{}", |$r:ident| $value:expr) => {
        Column {
            name: $name,
            unit: $unit,
            meaning: $meaning,
            cell: |$r, out| Cell::put($value, out),
            value: |$r| Cell::number($value),
        }
    };
}

/// `bins.csv`: one row per bin; counts are cumulative (the whole log up to the end of the bin)
/// unless the name starts with `new_`.
pub const BINS: &[Column<Bin>] = &[
    col!("bin", "index", "bin index from 0", "{}", |r| r.bin),
    col!("nodes", "count", "nodes so far", "{}", |r| r.nodes),
    col!("samples", "count", "samples drawn", "{}", |r| r.samples),
    col!("valid_samples", "count", "valid samples", "{}", |r| r.valid_samples),
    col!("valid_ratio", "share", "valid samples / samples", "{:.6}", |r| share(r.valid_samples, r.samples)),
    col!("checks", "count", "collision checks (samples and motions)", "{}", |r| r.checks),
    col!("edges_tried", "count", "local-planner calls logged", "{}", |r| r.edges_tried),
    col!("edges_added", "count", "edges in the graph", "{}", |r| r.edges_added),
    col!("time_s", "s", "wall-clock seconds since the run started (empty under the logical clock)", "{:.6}", |r| Joined(|| r.time_s)),
    col!("log_time", "ns or sequence", "MCAP log time at the end of the bin (ns under the wall clock, the sequence under the logical one)", "{}", |r| r.log_time),
    col!("components", "count", "connected components", "{}", |r| r.components),
    col!("largest_component", "count", "nodes of the largest component", "{}", |r| r.largest_component),
    col!("max_diameter", "hops, length or steps", "largest component diameter (`global.diameter_weight`): a proven lower bound, within max_diameter_upper", "{}", |r| Num(r.max_diameter)),
    col!("sum_diameter", "hops, length or steps", "sum of the component diameters", "{}", |r| Num(r.sum_diameter)),
    col!("diameter_bin", "index", "the bin the diameters were measured at", "{}", |r| r.diameter_bin),
    col!("delta_max_diameter", "rate", "rate of change of max_diameter", "{:.6}", |r| r.delta_max_diameter),
    col!("delta_sum_diameter", "rate", "rate of change of sum_diameter", "{:.6}", |r| r.delta_sum_diameter),
    col!("stage", "name", "quick-learning, model-enhancement or learning-decay, by `stages.rule`", "{}", |r| stage_name(r.stage)),
    col!("new_cc_create", "count", "cc-create nodes that arrived in this bin", "{}", |r| r.new_nodes[NodeClass::Create]),
    col!("new_cc_merge", "count", "cc-merge nodes that arrived in this bin", "{}", |r| r.new_nodes[NodeClass::Merge]),
    col!("new_cc_expand", "count", "cc-expand nodes that arrived in this bin", "{}", |r| r.new_nodes[NodeClass::Expand]),
    col!("new_cc_oversample", "count", "cc-oversample nodes that arrived in this bin", "{}", |r| r.new_nodes[NodeClass::Oversample]),
    col!("pop_cc_create", "share", "population: share of cc-create among all nodes so far", "{:.6}", |r| share(r.classified[NodeClass::Create], r.nodes)),
    col!("pop_cc_merge", "share", "population: share of cc-merge among all nodes so far", "{:.6}", |r| share(r.classified[NodeClass::Merge], r.nodes)),
    col!("pop_cc_expand", "share", "population: share of cc-expand among all nodes so far", "{:.6}", |r| share(r.classified[NodeClass::Expand], r.nodes)),
    col!("pop_cc_oversample", "share", "population: share of cc-oversample among all nodes so far", "{:.6}", |r| share(r.classified[NodeClass::Oversample], r.nodes)),
    col!("growth_sites", "count", "nodes used as growth sites so far", "{}", |r| r.growth_sites),
    col!("growth_site_fraction", "share", "growth sites / nodes", "{:.6}", |r| share(r.growth_sites, r.nodes)),
    col!("vis_low", "share", "share of growth sites with V_g in [0, 1/3)", "{:.6}", |r| share(r.visibility[0], r.growth_sites)),
    col!("vis_mid", "share", "share of growth sites with V_g in [1/3, 2/3)", "{:.6}", |r| share(r.visibility[1], r.growth_sites)),
    col!("vis_high", "share", "share of growth sites with V_g in [2/3, 1]", "{:.6}", |r| share(r.visibility[2], r.growth_sites)),
    col!("queries_solved", "count", "witness queries solved at least once so far", "{}", |r| r.queries_solved),
    col!("coverage_regions", "count", "coverage regions (empty without coverage regions)", "{}", |r| Joined(|| r.coverage.map(|c| c.0))),
    col!("coverage_rate", "share", "coverage regions / growth sites (empty without coverage regions)", "{:.6}", |r| Joined(|| r.coverage.map(|(n, sites)| share(n, sites)))),
    col!("diameter_exact", "0 or 1", "1: every component diameter of the bin is proven exact; 0: some are within their interval only", "{}", |r| r.diameter_exact as u8),
    col!("max_diameter_upper", "hops, length or steps", "proven upper bound of max_diameter (max_diameter itself is a proven lower bound: a shortest path's length)", "{}", |r| Num(r.max_diameter_upper)),
    col!("sum_diameter_upper", "hops, length or steps", "proven upper bound of sum_diameter", "{}", |r| Num(r.sum_diameter_upper)),
    col!("stage_first_fall", "name", "the stage by the first-fall rule (the first bin i >= k where both rates are below the threshold)", "{}", |r| stage_name(r.stage_first_fall)),
    col!("stage_stay_below", "name", "the stage by the stay-below rule (both rates below the threshold from this bin to the end)", "{}", |r| stage_name(r.stage_stay_below)),
];

/// `nodes.csv`: one row per node.
pub const NODES: &[Column<NodeRow>] = &[
    col!("node", "id", "node id", "{}", |r| r.node),
    col!("bin", "index", "its bin", "{}", |r| r.bin),
    col!(
        "iteration",
        "count",
        "the planner iteration that made it",
        "{}",
        |r| r.iteration
    ),
    col!(
        "tree",
        "id",
        "its tree (tree planners; empty for roadmap nodes)",
        "{}",
        |r| Joined(|| r.tree)
    ),
    col!(
        "class",
        "name",
        "cc-create, cc-merge, cc-expand or cc-oversample",
        "{}",
        |r| r.class.map(|c| c.name()).unwrap_or("")
    ),
    col!("expansion", "share", "E(v)", "{:.6}", |r| r.expansion),
    col!(
        "component",
        "id",
        "component of v once its attempts were in, named by its smallest node id",
        "{}",
        |r| r.component
    ),
    col!(
        "growth_attempts",
        "count",
        "a_g over the whole log",
        "{}",
        |r| r.growth_attempts
    ),
    col!(
        "growth_successes",
        "count",
        "s_g over the whole log",
        "{}",
        |r| r.growth_successes
    ),
    col!(
        "visibility",
        "share",
        "V_g = s_g / a_g (empty if never a growth site)",
        "{:.6}",
        |r| Joined(|| r.visibility)
    ),
    col!(
        "offline_tests",
        "count",
        "neighbours tested offline for this node's class (p > 0)",
        "{}",
        |r| r.offline_tests
    ),
    col!(
        "feature_region",
        "name",
        "final visibility (or expansion) region",
        "{}",
        |r| CsvField(&r.regions[0])
    ),
    col!(
        "coverage_regions",
        "names",
        "final coverage regions, `;`-separated",
        "{}",
        |r| CsvField(&r.regions[1])
    ),
    col!("gap_region", "name", "final gap box", "{}", |r| CsvField(
        &r.regions[2]
    )),
    col!(
        "gain_region",
        "name",
        "final information-gain box",
        "{}",
        |r| CsvField(&r.regions[3])
    ),
];

/// `regions.csv`: one row per region and bin.
pub const REGIONS: &[Column<RegionRow>] = &[
    col!("bin", "index", "bin", "{}", |r| r.bin),
    col!(
        "family",
        "name",
        "`visibility`/`expansion`, `coverage`, `gap` or `gain`",
        "{}",
        |r| r.family
    ),
    col!("region", "name", "region name", "{}", |r| CsvField(
        &r.region
    )),
    col!("nodes", "count", "member nodes", "{}", |r| r.nodes),
    col!("share", "share", "member nodes / all nodes", "{:.6}", |r| r
        .share),
    col!(
        "cc_create",
        "count",
        "cc-create members (classified ones)",
        "{}",
        |r| r.classes[NodeClass::Create]
    ),
    col!("cc_merge", "count", "cc-merge members", "{}", |r| r.classes
        [NodeClass::Merge]),
    col!("cc_expand", "count", "cc-expand members", "{}", |r| r
        .classes[NodeClass::Expand]),
    col!(
        "cc_oversample",
        "count",
        "cc-oversample members",
        "{}",
        |r| r.classes[NodeClass::Oversample]
    ),
    col!("samples", "count", "samples located in it", "{}", |r| r
        .samples),
    col!(
        "entropy",
        "bits",
        "valid/invalid entropy of its samples (0 for the feature family)",
        "{:.6}",
        |r| r.entropy
    ),
    col!(
        "components",
        "count",
        "components of the roadmap restricted to it, as of subgraph_bin",
        "{}",
        |r| r.components
    ),
    col!(
        "max_diameter",
        "hops, length or steps",
        "largest diameter of the restricted roadmap",
        "{}",
        |r| Num(r.max_diameter)
    ),
    col!(
        "sum_diameter",
        "hops, length or steps",
        "sum of its diameters",
        "{}",
        |r| Num(r.sum_diameter)
    ),
    col!(
        "subgraph_bin",
        "index",
        "the bin the restricted roadmap was measured at",
        "{}",
        |r| Joined(|| r.subgraph_bin)
    ),
    col!(
        "dof_std",
        "list",
        "`;`-separated standard deviation of each coordinate over its nodes",
        "{:.6}",
        |r| Joined(|| &r.dof_std)
    ),
    col!(
        "constrained",
        "names",
        "`;`-separated coordinate names, most constrained first",
        "{}",
        |r| Joined(|| r.constrained.names())
    ),
    col!(
        "recent_nodes",
        "count",
        "member nodes that arrived in this bin",
        "{}",
        |r| r.recent_nodes
    ),
    col!(
        "recent_cc_create",
        "count",
        "cc-create members that arrived in this bin",
        "{}",
        |r| r.recent_classes[NodeClass::Create]
    ),
    col!(
        "recent_cc_merge",
        "count",
        "cc-merge members that arrived in this bin",
        "{}",
        |r| r.recent_classes[NodeClass::Merge]
    ),
    col!(
        "recent_cc_expand",
        "count",
        "cc-expand members that arrived in this bin",
        "{}",
        |r| r.recent_classes[NodeClass::Expand]
    ),
    col!(
        "recent_cc_oversample",
        "count",
        "cc-oversample members that arrived in this bin",
        "{}",
        |r| r.recent_classes[NodeClass::Oversample]
    ),
    col!(
        "recent_samples",
        "count",
        "samples located in it in this bin",
        "{}",
        |r| r.recent_samples
    ),
    col!(
        "recent_entropy",
        "bits",
        "entropy of this bin's samples",
        "{:.6}",
        |r| r.recent_entropy
    ),
];

/// `phases.csv`: one row per phase of a `record --switch-at` run (one row for a run of one
/// planner); counts are the phase's own unless said otherwise.
pub const PHASES: &[Column<PhaseRow>] = &[
    col!("phase", "index", "phase index from 0", "{}", |r| r.phase),
    col!("planner", "name", "the phase's planner", "{}", |r| CsvField(&r.planner)),
    col!("first_node", "id", "the phase's first node", "{}", |r| r.first_node),
    col!("first_bin", "index", "the bin of its first node; its crossings are over bins from here on", "{}", |r| r.first_bin),
    col!("nodes", "count", "nodes it added", "{}", |r| r.nodes),
    col!("samples", "count", "samples it drew", "{}", |r| r.samples),
    col!("valid_samples", "count", "of those, valid", "{}", |r| r.valid_samples),
    col!("checks", "count", "collision checks it made (samples and motions)", "{}", |r| r.checks),
    col!("edges_tried", "count", "local-planner calls it made", "{}", |r| r.edges_tried),
    col!("edges_added", "count", "edges it added", "{}", |r| r.edges_added),
    col!("new_cc_create", "count", "cc-create nodes among those it added", "{}", |r| r.new_nodes[NodeClass::Create]),
    col!("new_cc_merge", "count", "cc-merge nodes among those it added", "{}", |r| r.new_nodes[NodeClass::Merge]),
    col!("new_cc_expand", "count", "cc-expand nodes among those it added", "{}", |r| r.new_nodes[NodeClass::Expand]),
    col!("new_cc_oversample", "count", "cc-oversample nodes among those it added", "{}", |r| r.new_nodes[NodeClass::Oversample]),
    col!("components", "count", "connected components of the whole roadmap when it ended", "{}", |r| r.components),
    col!("queries_solved", "count", "witness queries solved at least once when it ended", "{}", |r| r.queries_solved),
    col!("time_s", "s", "seconds it ran (empty under the logical clock)", "{:.6}", |r| Joined(|| r.time_s)),
    col!("ended_by", "name", "the stage whose start switched to the next phase, or the run's stop reason", "{}", |r| CsvField(&r.ended_by)),
    col!("t_hg_bin", "index", "first bin of quick-learning's end (t_hg) by the first-fall rule over the phase's bins (empty: not within it)", "{}", |r| Joined(|| r.crossings[0])),
    col!("t_md_bin", "index", "the same for t_md", "{}", |r| Joined(|| r.crossings[1])),
    col!("t_lw_bin", "index", "the same for t_lw (learning decay)", "{}", |r| Joined(|| r.crossings[2])),
];

/// The column of `columns` named `name`.
pub fn named<R>(columns: &'static [Column<R>], name: &str) -> Option<&'static Column<R>> {
    columns.iter().find(|c| c.name == name)
}

/// The CSV header line of `columns`, with its newline.
pub fn header<R>(columns: &[Column<R>]) -> String {
    let mut s = columns.iter().map(|c| c.name).collect::<Vec<_>>().join(",");
    s.push('\n');
    s
}

/// Appends `row` as one CSV line of `columns`.
pub fn write_row<R>(columns: &[Column<R>], row: &R, out: &mut Vec<u8>) {
    for (i, c) in columns.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        (c.cell)(row, out);
    }
    out.push(b'\n');
}

/// The CSV text of `rows`: the header, then a line per row.
pub fn csv<R>(columns: &[Column<R>], rows: &[R]) -> String {
    let mut s = header(columns).into_bytes();
    for r in rows {
        write_row(columns, r, &mut s);
    }
    // Cells are written from `&str`s and ASCII digits only.
    String::from_utf8(s).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// Lines gathered before they are handed to the writer: big enough to amortise the calls,
/// small enough that a 20 MB table never sits in memory.
pub(crate) const SPILL: usize = 1 << 16;

/// [`csv`] streamed into `out`, [`SPILL`] bytes at a time.
pub fn write_csv<R>(
    columns: &[Column<R>],
    rows: &[R],
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let mut s = header(columns).into_bytes();
    for r in rows {
        write_row(columns, r, &mut s);
        if s.len() >= SPILL {
            out.write_all(&s)?;
            s.clear();
        }
    }
    out.write_all(&s)
}

/// `bins.csv` streamed into `out`: planscope's columns, then those users' folds added
/// (`extra`, cells from [`Bin::extra`]; a value that is not finite is an empty cell). Without
/// extra columns, exactly [`write_csv`] of [`BINS`].
pub fn write_bins(
    extra: &[ExtraColumn],
    rows: &[Bin],
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    if extra.is_empty() {
        return write_csv(BINS, rows, out);
    }
    let mut s = header(BINS).into_bytes();
    s.pop();
    for c in extra {
        s.push(b',');
        CsvField(&c.name).put(&mut s);
    }
    s.push(b'\n');
    for r in rows {
        write_row(BINS, r, &mut s);
        s.pop();
        for i in 0..extra.len() {
            s.push(b',');
            match r.extra.get(i) {
                Some(&x) if x.is_finite() => Num(x).put(&mut s),
                _ => {}
            }
        }
        s.push(b'\n');
        if s.len() >= SPILL {
            out.write_all(&s)?;
            s.clear();
        }
    }
    out.write_all(&s)
}

/// The Markdown table of `columns` as `docs/analysis.md` shows it.
pub fn markdown_table<R>(columns: &[Column<R>]) -> String {
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    for c in columns {
        s.push_str(&format!("| `{}` | {} | {} |\n", c.name, c.unit, c.meaning));
    }
    s
}

/// `s` as one CSV field (quoted when it holds a comma or quote).
pub(crate) fn field(s: &str) -> CsvField<'_> {
    CsvField(s)
}

/// Quotes a CSV field when it holds a comma or quote (box names hold `<`, `&`, `;` only).
pub(crate) struct CsvField<'a>(&'a str);

/// A stage cell: its name, empty while unlabelled.
fn stage_name(s: Option<planscope_schemas::Stage>) -> &'static str {
    s.map_or("", planscope_schemas::Stage::name)
}

/// Integers print without a fraction, lengths with six digits.
pub(crate) struct Num(pub(crate) f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = Vec::with_capacity(24);
        Num(self.0).put(&mut s);
        f.write_str(&String::from_utf8_lossy(&s))
    }
}

/// The items `0()` yields, separated by `;`, each formatted with the cell's own format spec
/// (`{:.6}` applies to every item): a CSV cell holding a list or an optional value (empty when
/// `None`), written straight into the output rather than into a String first (the node and
/// region CSVs have a row per node, and per region and bin).
struct Joined<F>(F);

impl<F, I> Cell for Joined<F>
where
    F: Fn() -> I,
    I: IntoIterator,
    I::Item: Cell,
{
    fn put(self, out: &mut Vec<u8>) {
        for (i, x) in (self.0)().into_iter().enumerate() {
            if i > 0 {
                out.push(b';');
            }
            x.put(out);
        }
    }
    fn number(self) -> Option<f64> {
        only((self.0)())?.number()
    }
}

/// A cell's value as CSV text, appended straight to the row: integers by `itoa`, six-decimal
/// numbers by [`Six`], text as it is; no `core::fmt` on the way (the region tables hold
/// millions of cells, and its machinery was a fifth of an analysis).
pub(crate) trait Cell: Sized {
    /// Appends the cell's text to `out`.
    fn put(self, out: &mut Vec<u8>);
    /// The cell as a number (`None`: text, empty, or a list of several).
    fn number(self) -> Option<f64> {
        None
    }
}

/// The one item of `items`, if there is exactly one.
fn only<I: IntoIterator>(items: I) -> Option<I::Item> {
    let mut it = items.into_iter();
    let first = it.next()?;
    it.next().is_none().then_some(first)
}

macro_rules! integer_cell {
    ($($t:ty),*) => {$(
        impl Cell for $t {
            #[inline]
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(itoa::Buffer::new().format(self).as_bytes());
            }
            fn number(self) -> Option<f64> {
                Some(self as f64)
            }
        }
    )*};
}
integer_cell!(u8, u16, u32, u64, usize, i32, i64);

impl Cell for &str {
    #[inline]
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(self.as_bytes());
    }
}

impl Cell for &String {
    #[inline]
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(self.as_bytes());
    }
}

impl Cell for Six {
    #[inline]
    fn put(self, out: &mut Vec<u8>) {
        Six::put(self, out);
    }
    fn number(self) -> Option<f64> {
        Some(self.0)
    }
}

impl<F, I> Cell for SixJoined<F>
where
    F: Fn() -> I,
    I: IntoIterator,
    I::Item: std::borrow::Borrow<f64>,
{
    fn put(self, out: &mut Vec<u8>) {
        for (i, x) in (self.0)().into_iter().enumerate() {
            if i > 0 {
                out.push(b';');
            }
            Six(*std::borrow::Borrow::borrow(&x)).put(out);
        }
    }
    fn number(self) -> Option<f64> {
        only((self.0)()).map(|x| *std::borrow::Borrow::borrow(&x))
    }
}

impl Cell for Num {
    fn put(self, out: &mut Vec<u8>) {
        let x = self.0;
        if x.fract() == 0.0 && x.abs() < 1e15 {
            (x as i64).put(out);
        } else {
            Six(x).put(out);
        }
    }
    fn number(self) -> Option<f64> {
        Some(self.0)
    }
}

impl Cell for CsvField<'_> {
    fn put(self, out: &mut Vec<u8>) {
        // Bytes, not chars: both are ASCII, and a char search decodes every character.
        if self.0.bytes().any(|b| b == b',' || b == b'"') {
            out.push(b'"');
            out.extend_from_slice(self.0.replace('"', "\"\"").as_bytes());
            out.push(b'"');
        } else {
            out.extend_from_slice(self.0.as_bytes());
        }
    }
}

/// A six-decimal cell's value: a number, or a list or optional value of numbers.
trait SixCell {
    /// What the cell writes.
    type Out: Cell;
    /// The value in six decimals.
    fn six(self) -> Self::Out;
}

impl SixCell for f64 {
    type Out = Six;
    fn six(self) -> Six {
        Six(self)
    }
}

impl<F, I> SixCell for Joined<F>
where
    F: Fn() -> I,
    I: IntoIterator,
    I::Item: std::borrow::Borrow<f64>,
{
    type Out = SixJoined<F>;
    fn six(self) -> SixJoined<F> {
        SixJoined(self.0)
    }
}
