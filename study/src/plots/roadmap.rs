//! The roadmap projected on two coordinates: nodes coloured by class or visibility group, edges
//! (per tree for tree planners), and, where the two coordinates are the workspace's, the
//! obstacles' projection, the start, the goal and the solution path, on equal axes.

use super::{Chart, ColorBy, Options, CLASS_COLORS, CLASS_NAMES, PALETTE};
use crate::error::{Error, Result};
use planscope_analyzer::reader::{Item, LogReader};
use planscope_analyzer::report::Report;
use planscope_schemas::Event;
use plotters::style::RGBColor;
use std::collections::BTreeMap;
use std::path::Path;

const OBSTACLE: RGBColor = RGBColor(110, 110, 110);
const START: RGBColor = RGBColor(255, 215, 0);
const GOAL: RGBColor = RGBColor(148, 0, 211);
const PATH: RGBColor = RGBColor(230, 0, 126);
const TREES: [RGBColor; 4] = [
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(148, 103, 189),
    RGBColor(188, 189, 34),
];

/// The projection of the log's roadmap (re-read from `log`) with `r`'s node classes.
pub fn chart(r: &Report, log: &Path, o: &Options, who: &str) -> Result<Chart> {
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
    let axis = |k: usize| ["x", "y", "z"].iter().position(|a| *a == names[k]);
    let workspace = axis(i).zip(axis(j)).filter(|(a, b)| a != b);
    let problem = crate::shapes::embedded_problem(&reader)?;
    let mut xy: Vec<(f64, f64)> = Vec::new();
    let mut tree_of: Vec<Option<u32>> = Vec::new();
    let mut edges = Vec::new();
    let mut solution: Option<Vec<(f64, f64)>> = None;
    let mut first_query: Option<String> = None;
    let mut ends: Option<((f64, f64), (f64, f64))> = None;
    while let Some(item) = reader.next_item()? {
        let Item::Event { event, .. } = item else {
            continue;
        };
        match event {
            Event::Node(nd) => {
                xy.push((nd.config[i], nd.config[j]));
                tree_of.push(nd.tree);
            }
            Event::Edge(e) if e.added => {
                if let (Some(&a), Some(&b)) = (
                    xy.get(e.from as usize),
                    e.to.and_then(|t| xy.get(t as usize)),
                ) {
                    edges.push((a, b, tree_of[e.from as usize]));
                }
            }
            Event::Query(q) => {
                // The first witness query's last path found: its final solution.
                let name = first_query.get_or_insert_with(|| q.name.clone());
                if *name != q.name {
                    continue;
                }
                let at = |c: &[f64]| (c[i], c[j]);
                ends = Some((at(&q.start), at(&q.goal)));
                if q.solved {
                    let mut p = vec![at(&q.start)];
                    p.extend(q.path.iter().filter_map(|&n| xy.get(n as usize).copied()));
                    p.push(at(&q.goal));
                    solution = Some(p);
                }
            }
            _ => {}
        }
    }
    let mut c = Chart {
        title: format!("Roadmap ({}, {}): {who}", names[i], names[j]),
        x_label: names[i].clone(),
        y_label: names[j].clone(),
        equal_aspect: workspace.is_some(),
        ..Chart::default()
    };
    let trees = edges
        .iter()
        .filter_map(|e| e.2)
        .max()
        .map_or(0, |t| t as usize + 1);
    if trees > 0 {
        c.segment_legend = (0..trees)
            .map(|t| {
                let name = match t {
                    0 => "start tree".to_string(),
                    1 if trees == 2 => "goal tree".to_string(),
                    _ => format!("tree {t}"),
                };
                (name, TREES[t % TREES.len()])
            })
            .collect();
        c.colored_segments = edges
            .iter()
            .map(|&(a, b, t)| (a, b, t.unwrap_or(0) as usize))
            .collect();
    } else {
        c.segments = edges.iter().map(|&(a, b, _)| (a, b)).collect();
    }
    match o.color_by {
        ColorBy::Class => {
            c.legend = CLASS_NAMES
                .iter()
                .zip(CLASS_COLORS)
                .map(|(n, col)| (n.to_string(), col))
                .collect();
            let mut unclassified = false;
            for (row, &(x, y)) in r.nodes.iter().zip(&xy) {
                let k = row
                    .class
                    .and_then(|cl| CLASS_NAMES.iter().position(|n| *n == cl.name()))
                    .unwrap_or(4);
                unclassified |= k == 4;
                c.points.push((x, y, k));
            }
            if unclassified {
                c.legend.push(("unclassified".into(), RGBColor(0, 0, 0)));
            }
        }
        ColorBy::Region => {
            let mut groups: BTreeMap<String, usize> = BTreeMap::new();
            let group = |row: &planscope_analyzer::report::NodeRow| {
                if row.regions[0].is_empty() {
                    "none".to_string()
                } else {
                    row.regions[0].clone()
                }
            };
            for row in &r.nodes {
                let k = groups.len();
                groups.entry(group(row)).or_insert(k);
            }
            let mut legend = vec![(String::new(), RGBColor(0, 0, 0)); groups.len()];
            for (g, &k) in &groups {
                legend[k] = (g.clone(), PALETTE[k % PALETTE.len()]);
            }
            c.legend = legend;
            for (row, &(x, y)) in r.nodes.iter().zip(&xy) {
                c.points.push((x, y, groups[&group(row)]));
            }
        }
    }
    if let (Some((a, b)), Some(p)) = (workspace, &problem) {
        let (points, indices) = crate::shapes::world(p);
        c.polygons = indices
            .chunks_exact(3)
            .map(|t| {
                t.iter()
                    .map(|&v| (points[v as usize][a], points[v as usize][b]))
                    .collect()
            })
            .collect();
        if !c.polygons.is_empty() {
            c.polygon_style = Some(("obstacles (projection)".into(), OBSTACLE));
        }
    }
    if let Some(p) = solution {
        c.paths.push(("solution path".into(), PATH, p));
    }
    if let Some((s, g)) = ends {
        c.markers.push(("start".into(), START, s));
        c.markers.push(("goal".into(), GOAL, g));
    }
    Ok(c)
}
