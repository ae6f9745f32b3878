//! The seed's figure types, for one log (`analyze --plots`) and for groups of runs
//! (`compare --plots`): node-type populations, diameters, their rates of change with the
//! learning-stage crossings, components, visibility-region populations, coverage rate, the V_g
//! histogram, and a 2-D projection of the roadmap.

mod chart;
mod roadmap;
pub(crate) use roadmap::trace_of;
mod ticks;

pub use chart::{Chart, Format, Layout, Line, Style};
pub use roadmap::check_dofs;

use crate::compare::Group;
use crate::error::{Error, Result};
use planscope_analyzer::report::{share, Bin, Report, STAGE_NAMES};
use planscope_schemas::NodeClass;
use plotters::style::RGBColor;
use std::collections::BTreeMap;
use std::path::Path;

/// How nodes of the roadmap projection are coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorBy {
    /// Node class.
    Class,
    /// Visibility group (low, mid, high; feature regions).
    Region,
}

/// Plot settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// File format.
    pub format: Format,
    /// Node counts on a log scale.
    pub log_x: bool,
    /// Coordinates (indices into a configuration) of the roadmap projection; `None`: the pair
    /// of workspace axes the obstacles hide least (see `roadmap::auto_dofs`).
    pub dofs: Option<[usize; 2]>,
    /// Colouring of the projection.
    pub color_by: ColorBy,
    /// Figure and text size.
    pub style: Style,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            format: Format::Png,
            log_x: false,
            dofs: None,
            color_by: ColorBy::Class,
            style: Style::default(),
        }
    }
}

pub(crate) const CLASS_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(127, 127, 127),
];
const VIS_NAMES: [&str; 3] = ["low (V < 1/3)", "medium", "high (V >= 2/3)"];
const VIS_COLORS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
];
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn mkdir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Report {
        path: dir.into(),
        message: e.to_string(),
    })
}

/// A file-name-safe form of a group name.
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .trim_matches('_')
        .to_string()
}

fn chart(title: String, y: &str, o: &Options) -> Chart {
    Chart {
        title,
        x_label: "nodes".into(),
        y_label: y.into(),
        log_x: o.log_x,
        x_integer: !o.log_x,
        ..Chart::default()
    }
}

/// Writes `charts` into `dir` (names may hold a `/` for a sub-folder); returns the files.
fn write_all(dir: &Path, charts: &[(String, Chart)], o: &Options) -> Result<usize> {
    let mut n = 0;
    for (name, c) in charts {
        let stem = dir.join(name);
        if let Some(parent) = stem.parent() {
            mkdir(parent)?;
        }
        n += c.write(&stem, o.format, &o.style)?;
    }
    Ok(n)
}

fn line(name: &str, color: RGBColor, bins: &[Bin], f: impl Fn(&Bin) -> f64) -> Line {
    Line {
        name: name.into(),
        color,
        points: bins.iter().map(|b| (b.nodes as f64, f(b))).collect(),
        band: None,
    }
}

/// Every figure of one analysed log into `dir`; the roadmap projection is drawn from the
/// replay's trace ([`analyze_traced`](planscope_analyzer::replay::analyze_traced)). Returns the
/// number of files written.
pub fn report(dir: &Path, r: &Report, o: &Options) -> Result<usize> {
    mkdir(dir)?;
    write_all(dir, &report_charts(r, o)?, o)
}

/// The figures of one analysed log, by file stem.
pub fn report_charts(r: &Report, o: &Options) -> Result<Vec<(String, Chart)>> {
    let mut out: Vec<(String, Chart)> = Vec::new();
    let s = &r.summary;
    let unit = crate::compare::diameter_unit(s.config.global.diameter_weight);
    let who = format!("{} on {} (seed {})", s.planner, s.problem, s.seed);
    let b = &r.bins;

    let mut c = chart(format!("Node types: {who}"), "share of nodes", o);
    c.y_range = Some((0.0, 1.0));
    for k in NodeClass::ALL {
        c.lines
            .push(line(k.name(), CLASS_COLORS[k.index()], b, |x| {
                share(x.classified[k], x.nodes)
            }));
    }
    out.push(("node_types".into(), c));

    let mut c = chart(
        format!("Diameters: {who}"),
        &format!("diameter ({unit})"),
        o,
    );
    c.lines
        .push(line("max-diameter", PALETTE[3], b, |x| x.max_diameter));
    c.lines
        .push(line("sum-diameter", PALETTE[0], b, |x| x.sum_diameter));
    add_query_marks(&mut c, r);
    add_decision_marks(&mut c, r);
    out.push(("diameters".into(), c));

    let mut c = chart(
        format!(
            "Rate of change of the diameters (k = {}): {who}",
            s.config.global.window
        ),
        "Delta",
        o,
    );
    c.lines.push(line("Delta max-diameter", PALETTE[3], b, |x| {
        x.delta_max_diameter
    }));
    c.lines.push(line("Delta sum-diameter", PALETTE[0], b, |x| {
        x.delta_sum_diameter
    }));
    for (name, cr) in STAGE_NAMES.iter().zip(&s.stages) {
        c.hlines
            .push((cr.threshold, format!("{name} = {}", cr.threshold)));
        if let Some(nodes) = cr.nodes {
            c.vlines.push((nodes as f64, name.to_string()));
        }
    }
    let top = b
        .iter()
        .flat_map(|x| [x.delta_max_diameter, x.delta_sum_diameter])
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    c.y_range = Some((0.0, top.clamp(0.2, 2.0)));
    add_decision_marks(&mut c, r);
    out.push(("delta".into(), c));

    let mut c = chart(format!("Connected components: {who}"), "components", o);
    c.y_integer = true;
    c.lines
        .push(line("components", PALETTE[0], b, |x| x.components as f64));
    add_query_marks(&mut c, r);
    add_decision_marks(&mut c, r);
    out.push(("components".into(), c));

    let mut c = chart(
        format!("Visibility regions: {who}"),
        "share of growth sites",
        o,
    );
    c.y_range = Some((0.0, 1.0));
    for k in 0..3 {
        c.lines.push(line(VIS_NAMES[k], VIS_COLORS[k], b, |x| {
            share(x.visibility[k], x.growth_sites)
        }));
    }
    out.push(("visibility_regions".into(), c));

    if b.iter().any(|x| x.coverage.is_some()) {
        let mut c = chart(
            format!("Coverage rate: {who}"),
            "coverage regions / growth sites",
            o,
        );
        c.lines.push(line("coverage rate", PALETTE[4], b, |x| {
            x.coverage.map_or(0.0, |(c, s)| share(c, s))
        }));
        out.push(("coverage".into(), c));
    }

    let mut c = Chart {
        title: format!("Growth-site visibility V_g: {who}"),
        x_label: "V_g".into(),
        y_label: "growth sites".into(),
        y_integer: true,
        ..Chart::default()
    };
    let hist = crate::compare::vg_histogram(&r.nodes);
    c.bars = bars(hist.map(|h| h as f64));
    out.push(("visibility_histogram".into(), c));

    out.push(("roadmap".into(), roadmap::chart(r, o, &who)?));
    Ok(out)
}

/// One bar per tenth of V_g.
fn bars(h: [f64; 10]) -> Vec<(f64, f64, f64)> {
    (0..10)
        .map(|i| (i as f64 / 10.0 + 0.005, (i + 1) as f64 / 10.0 - 0.005, h[i]))
        .collect()
}

/// Marks the node counts at which witness queries were first solved.
/// Where a switching run changed planner and where `--stop-at` stopped it (IMG's decisions).
fn add_decision_marks(c: &mut Chart, r: &Report) {
    for p in r.summary.phases.iter().skip(1) {
        c.vlines
            .push((p.first_node as f64, format!("switch to {}", p.planner)));
    }
    if let Some(d) = &r.summary.stop_at {
        let at = d
            .get("nodes_at_decision")
            .and_then(|n| n.parse::<f64>().ok());
        if let (Some(at), Some(stage)) = (at, d.get("stage")) {
            c.vlines.push((at, format!("stop at {stage}")));
        }
    }
}

fn add_query_marks(c: &mut Chart, r: &Report) {
    let mut at: Vec<u64> = r
        .summary
        .queries_first_solved
        .values()
        .flatten()
        .copied()
        .collect();
    at.sort_unstable();
    at.dedup();
    for n in at {
        c.vlines.push((n as f64, format!("query solved ({n})")));
    }
}

fn column(name: &str) -> usize {
    crate::compare::series_index(name)
}

/// Mean line with a std band of series column `k`, over node counts most runs reach.
fn mean_line(g: &Group, k: usize, name: &str, color: RGBColor) -> Line {
    let total = g.logs.len();
    let pts: Vec<_> = g.series.iter().filter(|p| p.runs * 2 >= total).collect();
    Line {
        name: name.into(),
        color,
        points: pts
            .iter()
            .map(|p| (p.nodes as f64, p.stats[k].mean))
            .collect(),
        band: Some(
            pts.iter()
                .map(|p| {
                    let s = p.stats[k];
                    (p.nodes as f64, s.mean - s.std, s.mean + s.std)
                })
                .collect(),
        ),
    }
}

/// Mean lines of max- and sum-diameter, or of their Delta with `prefix = "delta_"`.
fn diameter_lines(g: &Group, prefix: &str) -> [Line; 2] {
    let label = if prefix.is_empty() { "" } else { "Delta " };
    [("max", PALETTE[3]), ("sum", PALETTE[0])].map(|(which, color)| {
        mean_line(
            g,
            column(&format!("{prefix}{which}_diameter")),
            &format!("{label}{which}-diameter"),
            color,
        )
    })
}

/// Every group figure into `dir/<group>/`, and per problem an overlay of the groups' coverage
/// rate and max-diameter. Returns the number of files written.
pub fn groups(dir: &Path, groups: &[Group], o: &Options) -> Result<usize> {
    mkdir(dir)?;
    write_all(dir, &group_charts(groups, o), o)
}

/// The group figures, by file stem (`<group>/<figure>`, and `<problem>_<quantity>` overlays).
pub fn group_charts(groups: &[Group], o: &Options) -> Vec<(String, Chart)> {
    let mut out: Vec<(String, Chart)> = Vec::new();
    for g in groups {
        let d = slug(&g.name);
        let unit = g.diameter_unit.as_str();
        let who = format!("{} ({} runs, mean and std)", g.name, g.logs.len());
        let mut c = chart(format!("Node types: {who}"), "share of nodes", o);
        c.y_range = Some((0.0, 1.0));
        for k in NodeClass::ALL {
            c.lines
                .push(mean_line(g, k.index(), k.name(), CLASS_COLORS[k.index()]));
        }
        out.push((format!("{d}/node_types"), c));

        let mut c = chart(
            format!("Diameters: {who}"),
            &format!("diameter ({unit})"),
            o,
        );
        c.lines.extend(diameter_lines(g, ""));
        out.push((format!("{d}/diameters"), c));

        let mut c = chart(
            format!("Rate of change of the diameters: {who}"),
            "Delta",
            o,
        );
        c.lines.extend(diameter_lines(g, "delta_"));
        for (name, (t, reached, at)) in STAGE_NAMES.iter().zip(&g.crossings) {
            c.hlines.push((*t, format!("{name} = {t}")));
            if *reached > 0 {
                c.vlines
                    .push((at.mean, format!("{name} ({reached}/{})", g.logs.len())));
            }
        }
        c.y_range = Some((0.0, 1.0));
        out.push((format!("{d}/delta"), c));

        let mut c = chart(format!("Connected components: {who}"), "components", o);
        c.lines
            .push(mean_line(g, column("components"), "components", PALETTE[0]));
        out.push((format!("{d}/components"), c));

        let mut c = chart(
            format!("Visibility regions: {who}"),
            "share of growth sites",
            o,
        );
        c.y_range = Some((0.0, 1.0));
        for (k, name) in ["visibility_low", "visibility_mid", "visibility_high"]
            .iter()
            .enumerate()
        {
            c.lines
                .push(mean_line(g, column(name), VIS_NAMES[k], VIS_COLORS[k]));
        }
        out.push((format!("{d}/visibility_regions"), c));

        let mut c = chart(
            format!("Coverage rate: {who}"),
            "coverage regions / growth sites",
            o,
        );
        c.lines.push(mean_line(
            g,
            column("coverage_rate"),
            "coverage rate",
            PALETTE[4],
        ));
        out.push((format!("{d}/coverage"), c));

        let mut c = Chart {
            title: format!("Growth-site visibility V_g at the end: {who}"),
            x_label: "V_g".into(),
            y_label: "growth sites (mean over runs)".into(),
            ..Chart::default()
        };
        let mut h = [0.0; 10];
        for (k, s) in g.vg_histogram.iter().enumerate().take(10) {
            h[k] = s.mean;
        }
        c.bars = bars(h);
        out.push((format!("{d}/visibility_histogram"), c));
    }
    let mut by_problem: BTreeMap<&str, Vec<&Group>> = BTreeMap::new();
    for g in groups {
        by_problem.entry(&g.problem).or_default().push(g);
    }
    for (problem, gs) in by_problem {
        for (col, title, y) in [
            (
                "coverage_rate",
                "Coverage rate",
                "coverage regions / growth sites",
            ),
            ("max_diameter", "Max-diameter", "max-diameter"),
        ] {
            let unit = gs.first().map_or("hops", |g| g.diameter_unit.as_str());
            let y = if col == "max_diameter" {
                format!("{y} ({unit})")
            } else {
                y.to_string()
            };
            let mut c = chart(format!("{title} on {problem} (mean and std)"), &y, o);
            for (i, g) in gs.iter().enumerate() {
                c.lines.push(mean_line(
                    g,
                    column(col),
                    &g.name,
                    PALETTE[i % PALETTE.len()],
                ));
            }
            out.push((format!("{}_{col}", slug(problem)), c));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare;

    /// Every figure kind, for one log of each kind (roadmap, trees) and for their groups:
    /// drawn, with the legend beside the plotted series, never over them.
    #[test]
    fn every_figure_keeps_its_legend_off_the_data() {
        let dir = tempfile::tempdir().unwrap();
        let mut logs = Vec::new();
        for (problem, planner) in [
            ("planar-box", "basic-prm"),
            ("rigid-windows", "rrt-connect"),
        ] {
            let p = planscope_recorder::Problem::open(problem).unwrap();
            let info = planscope_recorder::planners::planner(planner).unwrap();
            let params =
                planscope_recorder::planners::Params::resolve(info.name, info.params, &p, &[])
                    .unwrap();
            let cfg = planscope_recorder::planners::RunConfig {
                max_nodes: Some(120),
                ..Default::default()
            };
            let log = dir.path().join(format!("{planner}.mcap"));
            planscope_recorder::session::record(
                &p,
                info,
                &params,
                &cfg,
                planscope_schemas::Clock::Logical,
                Some(&log),
            )
            .unwrap();
            logs.push(log);
        }
        let o = Options::default();
        let config = planscope_analyzer::config::Config::default();
        let mut kinds = std::collections::BTreeSet::new();
        let mut check = |name: &str, c: &Chart| {
            let (pixels, layout) = c.render(&o.style).unwrap();
            assert!(!layout.legend_overlaps(), "{name}: legend {layout:?}");
            // Something was drawn in the plot area besides the white background.
            let (w, _) = o.style.size;
            let (l, t, r, b) = layout.plot;
            let inked = (t..b)
                .flat_map(|y| (l..r).map(move |x| (x, y)))
                .filter(|&(x, y)| {
                    let i = 3 * (y as usize * w as usize + x as usize);
                    pixels[i..i + 3] != [255, 255, 255]
                })
                .count();
            assert!(inked > 0, "{name}: nothing plotted");
            kinds.insert(name.rsplit('/').next().unwrap().to_string());
            // At any text size the title fits the canvas and the legend keeps off the data.
            for font in [6, 20, 32] {
                let (_, l) = c.render(&Style { font, ..o.style }).unwrap();
                assert!(l.title.0 <= l.title.1, "{name} at {font} px: title {l:?}");
                assert!(!l.legend_overlaps(), "{name} at {font} px: legend {l:?}");
            }
        };
        for log in &logs {
            let r = planscope_analyzer::replay::analyze_traced(log, &config, &mut ()).unwrap();
            for (name, c) in report_charts(&r, &o).unwrap() {
                check(&name, &c);
            }
            let roadmap = report_charts(&r, &o).unwrap().pop().unwrap().1;
            if r.summary.planner == "rrt-connect" {
                assert_eq!(roadmap.segment_legend.len(), 2, "two trees, two colours");
                assert!(roadmap.paths.len() == 1 && roadmap.markers.len() == 2);
            }
            assert!(
                !roadmap.polygons.is_empty(),
                "{}: no obstacles",
                r.summary.problem
            );
            assert!(roadmap.equal_aspect);
        }
        let (runs, skipped) = compare::analyze_all(&logs, &config, 1, &|_| {});
        assert!(skipped.is_empty());
        for (name, c) in group_charts(&compare::compare(&runs), &o) {
            check(&name, &c);
        }
        assert!(kinds.len() >= 9, "{kinds:?}");
    }

    #[test]
    fn integer_axes_label_integers_only() {
        let c = Chart {
            lines: vec![Line {
                name: "components".into(),
                color: PALETTE[0],
                points: vec![(0.0, 0.0), (3.0, 2.0)],
                band: None,
            }],
            x_integer: true,
            y_integer: true,
            ..Chart::default()
        };
        let (_, layout) = c.render(&Style::default()).unwrap();
        assert!(layout.legend.is_some() && !layout.legend_overlaps());
    }
}
