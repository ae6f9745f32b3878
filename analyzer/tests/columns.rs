//! Every output column is declared once (`planscope_analyzer::columns`): the CSV headers are
//! made from the declarations, and `docs/analysis.md` shows exactly the declared columns.
//! `PLANSCOPE_BLESS=1` rewrites the documentation's tables from the declarations.

use planscope_analyzer::columns::{markdown_table, Column, BINS, NODES, REGIONS};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use std::path::Path;

const TABLES: [(&str, &[Column]); 3] = [("bins", BINS), ("nodes", NODES), ("regions", REGIONS)];

#[test]
fn the_documentation_shows_every_declared_column() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/analysis.md");
    let mut doc = std::fs::read_to_string(&path).unwrap();
    for (key, cols) in TABLES {
        let open = format!("<!-- columns: {key} ");
        let a = doc
            .find(&open)
            .unwrap_or_else(|| panic!("no '{open}' marker"));
        let body = doc[a..].find("-->\n").unwrap() + a + 4;
        let end = doc[body..].find("<!-- end columns -->").unwrap() + body;
        let want = markdown_table(cols);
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
    for (key, cols, csv) in [
        ("bins", BINS, report.bins_csv()),
        ("nodes", NODES, report.nodes_csv()),
        ("regions", REGIONS, report.regions_csv()),
    ] {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let names: Vec<&str> = cols.iter().map(|c| c.name).collect();
        assert_eq!(header, names, "{key}");
        let mut rows = 0;
        for line in lines {
            // Region names and lists are quoted when they hold a comma; these logs have none.
            assert_eq!(line.split(',').count(), cols.len(), "{key}: {line}");
            rows += 1;
        }
        assert!(rows > 0, "{key} has no rows");
    }
}
