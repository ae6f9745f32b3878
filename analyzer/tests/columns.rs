//! Every output column is declared once (`planscope_analyzer::columns`): the CSV headers are
//! made from the declarations, and `docs/analysis.md` shows exactly the declared columns.
//! `PLANSCOPE_BLESS=1` rewrites the documentation's tables from the declarations.

use planscope_analyzer::columns::{markdown_table, Column, BINS, NODES, PHASES, REGIONS};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use std::path::Path;

/// Each table's key in the documentation, its Markdown table and its column names.
fn tables() -> [(&'static str, String, Vec<&'static str>); 4] {
    fn names<R>(cols: &[Column<R>]) -> Vec<&'static str> {
        cols.iter().map(|c| c.name).collect()
    }
    [
        ("bins", markdown_table(BINS), names(BINS)),
        ("nodes", markdown_table(NODES), names(NODES)),
        ("regions", markdown_table(REGIONS), names(REGIONS)),
        ("phases", markdown_table(PHASES), names(PHASES)),
    ]
}

#[test]
fn the_documentation_shows_every_declared_column() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/analysis.md");
    let mut doc = std::fs::read_to_string(&path).unwrap();
    for (key, want, _) in tables() {
        let open = format!("<!-- columns: {key} ");
        let a = doc
            .find(&open)
            .unwrap_or_else(|| panic!("no '{open}' marker"));
        let body = doc[a..].find("-->\n").unwrap() + a + 4;
        let end = doc[body..].find("<!-- end columns -->").unwrap() + body;
        if std::env::var_os("PLANSCOPE_BLESS").is_some() {
            doc.replace_range(body..end, &want);
        } else {
            assert_eq!(
                doc[body..end], want,
                "docs/analysis.md's {key} table is not the declared columns: rerun with PLANSCOPE_BLESS=1"
            );
        }
    }
    if std::env::var_os("PLANSCOPE_BLESS").is_some() {
        std::fs::write(&path, doc).unwrap();
    }
}

#[test]
fn every_row_has_one_cell_per_declared_column() {
    let log = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../schemas/golden/2.0/planar-box-rrt-connect.mcap");
    let report = analyze(&log, &Config::default()).unwrap();
    let csvs = [
        report.bins_csv(),
        report.nodes_csv(),
        report.regions_csv(),
        report.phases_csv(),
    ];
    for ((key, _, names), csv) in tables().into_iter().zip(csvs) {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header, names, "{key}");
        let mut rows = 0;
        for line in lines {
            // Region names and lists are quoted when they hold a comma; these logs have none.
            assert_eq!(line.split(',').count(), names.len(), "{key}: {line}");
            rows += 1;
        }
        assert!(rows > 0, "{key} has no rows");
    }
}

/// A column's number is the value its cell writes: what compare aggregates is what the CSV
/// says, to the cell's six decimals; text, empty and multi-item cells have none.
#[test]
fn every_numeric_cell_reads_as_its_value() {
    fn check<R>(key: &str, cols: &[Column<R>], rows: &[R]) -> (usize, usize) {
        let (mut numbers, mut others) = (0, 0);
        for row in rows {
            for c in cols {
                let mut bytes = Vec::new();
                (c.cell)(row, &mut bytes);
                let text = String::from_utf8(bytes).unwrap();
                match ((c.value)(row), text.parse::<f64>()) {
                    (Some(v), Ok(t)) => {
                        numbers += 1;
                        assert!(
                            (v - t).abs() <= 5e-7 * v.abs().max(1.0) || (v.is_nan() && t.is_nan()),
                            "{key}.{}: value {v}, cell '{text}'",
                            c.name
                        );
                    }
                    (Some(v), Err(_)) => {
                        assert!(v.is_nan(), "{key}.{}: value {v}, cell '{text}'", c.name)
                    }
                    (None, Ok(t)) => panic!("{key}.{}: no value, cell reads {t}", c.name),
                    (None, Err(_)) => others += 1,
                }
            }
        }
        (numbers, others)
    }
    let log = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../schemas/golden/2.0/planar-box-rrt-connect.mcap");
    let report = analyze(&log, &Config::default()).unwrap();
    let (numbers, others) = check("bins", BINS, &report.bins);
    assert!(
        numbers > 20 * report.bins.len() && others > 0,
        "{numbers} numbers, {others} others"
    );
    check("nodes", NODES, &report.nodes);
    check("regions", REGIONS, &report.regions);
}
