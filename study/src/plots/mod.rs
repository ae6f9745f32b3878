//! The seed's figure types, for one log (`analyze --plots`) and for groups of runs
//! (`compare --plots`): node-type populations, diameters, their rates of change with the
//! learning-stage crossings, components, visibility-region populations, coverage rate, the V_g
//! histogram, and a 2-D projection of the roadmap.

mod chart;

pub use chart::{Chart, Format, Line};

use crate::compare::Group;
use crate::error::{Error, Result};
use planscope_analyzer::reader::{Item, LogReader};
use planscope_analyzer::report::{share, Bin, Report, STAGE_NAMES};
use planscope_schemas::Event;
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
    /// Coordinates (indices into a configuration) of the roadmap projection.
    pub dofs: [usize; 2],
    /// Colouring of the projection.
    pub color_by: ColorBy,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            format: Format::Png,
            log_x: false,
            dofs: [0, 1],
            color_by: ColorBy::Class,
        }
    }
}

const CLASS_NAMES: [&str; 4] = ["cc-create", "cc-merge", "cc-expand", "cc-oversample"];
const CLASS_COLORS: [RGBColor; 4] = [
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
const PALETTE: [RGBColor; 10] = [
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
        ..Chart::default()
    }
}

fn line(name: &str, color: RGBColor, bins: &[Bin], f: impl Fn(&Bin) -> f64) -> Line {
    Line {
        name: name.into(),
        color,
        points: bins.iter().map(|b| (b.nodes as f64, f(b))).collect(),
        band: None,
    }
}

/// Every figure of one analysed log into `dir`; `log` is re-read for the roadmap projection.
/// Returns the number of files written.
pub fn report(dir: &Path, r: &Report, log: &Path, o: &Options) -> Result<usize> {
    mkdir(dir)?;
    let s = &r.summary;
    let who = format!("{} on {} (seed {})", s.planner, s.problem, s.seed);
    let b = &r.bins;
    let mut n = 0;

    let mut c = chart(format!("Node types: {who}"), "share of nodes", o);
    c.y_range = Some((0.0, 1.0));
    for k in 0..4 {
        c.lines.push(line(CLASS_NAMES[k], CLASS_COLORS[k], b, |x| {
            share(x.classified[k], x.nodes)
        }));
    }
    n += c.write(&dir.join("node_types"), o.format)?;

    let mut c = chart(format!("Diameters: {who}"), "diameter", o);
    c.lines
        .push(line("max-diameter", PALETTE[3], b, |x| x.max_diameter));
    c.lines
        .push(line("sum-diameter", PALETTE[0], b, |x| x.sum_diameter));
    add_query_marks(&mut c, r);
    n += c.write(&dir.join("diameters"), o.format)?;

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
    n += c.write(&dir.join("delta"), o.format)?;

    let mut c = chart(format!("Connected components: {who}"), "components", o);
    c.lines
        .push(line("components", PALETTE[0], b, |x| x.components as f64));
    add_query_marks(&mut c, r);
    n += c.write(&dir.join("components"), o.format)?;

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
    n += c.write(&dir.join("visibility_regions"), o.format)?;

    if b.iter().any(|x| x.coverage.is_some()) {
        let mut c = chart(
            format!("Coverage rate: {who}"),
            "coverage regions / growth sites",
            o,
        );
        c.lines.push(line("coverage rate", PALETTE[4], b, |x| {
            x.coverage.map_or(0.0, |(c, s)| share(c, s))
        }));
        n += c.write(&dir.join("coverage"), o.format)?;
    }

    let mut c = Chart {
        title: format!("Growth-site visibility V_g: {who}"),
        x_label: "V_g".into(),
        y_label: "growth sites".into(),
        ..Chart::default()
    };
    let hist = crate::compare::vg_histogram(&r.nodes);
    c.bars = bars(hist.map(|h| h as f64));
    n += c.write(&dir.join("visibility_histogram"), o.format)?;

    n += roadmap(dir, r, log, o, &who)?;
    Ok(n)
}

/// One bar per tenth of V_g.
fn bars(h: [f64; 10]) -> Vec<(f64, f64, f64)> {
    (0..10)
        .map(|i| (i as f64 / 10.0 + 0.005, (i + 1) as f64 / 10.0 - 0.005, h[i]))
        .collect()
}

/// Marks the node counts at which witness queries were first solved.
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

/// The roadmap projected on two coordinates: nodes coloured by class or visibility group,
/// added edges in grey.
fn roadmap(dir: &Path, r: &Report, log: &Path, o: &Options, who: &str) -> Result<usize> {
    let mut reader = LogReader::open(log)?;
    let names = reader.start.problem.dof_names.clone();
    let [i, j] = o.dofs;
    let dims = names.len();
    if i >= dims || j >= dims {
        return Err(Error::Usage(format!(
            "--dofs {i},{j}: the log's configurations have {dims} coordinates ({})",
            names.join(", ")
        )));
    }
    let mut xy: Vec<(f64, f64)> = Vec::new();
    let mut edges = Vec::new();
    while let Some(item) = reader.next_item()? {
        match item {
            Item::Event {
                event: Event::Node(nd),
                ..
            } => xy.push((nd.config[i], nd.config[j])),
            Item::Event {
                event: Event::Edge(e),
                ..
            } if e.added => {
                if let (Some(&a), Some(&b)) = (
                    xy.get(e.from as usize),
                    e.to.and_then(|t| xy.get(t as usize)),
                ) {
                    edges.push((a, b));
                }
            }
            _ => {}
        }
    }
    let mut c = Chart {
        title: format!("Roadmap ({}, {}): {who}", names[i], names[j]),
        x_label: names[i].clone(),
        y_label: names[j].clone(),
        segments: edges,
        ..Chart::default()
    };
    match o.color_by {
        ColorBy::Class => {
            c.legend = CLASS_NAMES
                .iter()
                .zip(CLASS_COLORS)
                .map(|(n, col)| (n.to_string(), col))
                .chain(std::iter::once((
                    "unclassified".to_string(),
                    RGBColor(0, 0, 0),
                )))
                .collect();
            for (row, &(x, y)) in r.nodes.iter().zip(&xy) {
                let k = row
                    .class
                    .and_then(|cl| CLASS_NAMES.iter().position(|n| *n == cl.name()))
                    .unwrap_or(4);
                c.points.push((x, y, k));
            }
        }
        ColorBy::Region => {
            let mut groups: BTreeMap<String, usize> = BTreeMap::new();
            for row in &r.nodes {
                let g = if row.regions[0].is_empty() {
                    "none".to_string()
                } else {
                    row.regions[0].clone()
                };
                let k = groups.len();
                groups.entry(g).or_insert(k);
            }
            let mut legend = vec![(String::new(), RGBColor(0, 0, 0)); groups.len()];
            for (g, &k) in &groups {
                legend[k] = (g.clone(), PALETTE[k % PALETTE.len()]);
            }
            c.legend = legend;
            for (row, &(x, y)) in r.nodes.iter().zip(&xy) {
                let g = if row.regions[0].is_empty() {
                    "none"
                } else {
                    row.regions[0].as_str()
                };
                c.points.push((x, y, groups[g]));
            }
        }
    }
    c.write(&dir.join("roadmap"), o.format)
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
    let mut n = 0;
    for g in groups {
        let d = dir.join(slug(&g.name));
        mkdir(&d)?;
        let who = format!("{} ({} runs, mean and std)", g.name, g.logs.len());
        let mut c = chart(format!("Node types: {who}"), "share of nodes", o);
        c.y_range = Some((0.0, 1.0));
        for k in 0..4 {
            c.lines
                .push(mean_line(g, k, CLASS_NAMES[k], CLASS_COLORS[k]));
        }
        n += c.write(&d.join("node_types"), o.format)?;

        let mut c = chart(format!("Diameters: {who}"), "diameter", o);
        c.lines.extend(diameter_lines(g, ""));
        n += c.write(&d.join("diameters"), o.format)?;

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
        n += c.write(&d.join("delta"), o.format)?;

        let mut c = chart(format!("Connected components: {who}"), "components", o);
        c.lines
            .push(mean_line(g, column("components"), "components", PALETTE[0]));
        n += c.write(&d.join("components"), o.format)?;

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
        n += c.write(&d.join("visibility_regions"), o.format)?;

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
        n += c.write(&d.join("coverage"), o.format)?;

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
        n += c.write(&d.join("visibility_histogram"), o.format)?;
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
            let mut c = chart(format!("{title} on {problem} (mean and std)"), y, o);
            for (i, g) in gs.iter().enumerate() {
                c.lines.push(mean_line(
                    g,
                    column(col),
                    &g.name,
                    PALETTE[i % PALETTE.len()],
                ));
            }
            n += c.write(&dir.join(format!("{}_{col}", slug(problem))), o.format)?;
        }
    }
    Ok(n)
}
