//! The quantities aggregated per node count ([`SERIES`]) and their statistics: `series.csv`'s
//! columns, the comparison's figures and its look-ups all read them from here.

use planscope_analyzer::columns::BINS;
use planscope_analyzer::report::{share, Bin};
use serde::Serialize;
use std::sync::LazyLock;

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
pub(super) fn values(b: &Bin, queries: usize) -> Vec<f64> {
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
