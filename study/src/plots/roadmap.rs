//! The roadmap projected on two coordinates: nodes coloured by class or visibility group, edges
//! (per tree for tree planners), and, where the two coordinates are the workspace's, the
//! obstacles' projection, the start, the goal and the solution path, on equal axes.

use super::{Chart, ColorBy, Options, CLASS_COLORS, PALETTE};
use crate::error::{Error, Result};
use planscope_analyzer::reader::LogReader;
use planscope_analyzer::report::Report;
use planscope_analyzer::trace::Trace;
use planscope_schemas::NodeClass;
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

/// Checks `--dofs` against the coordinates of `log` (before any output is written).
pub fn check_dofs(log: &Path, o: &Options) -> Result<()> {
    let Some([i, j]) = o.dofs else {
        return Ok(());
    };
    // A log that cannot be read is the analysis' to report, with the other logs analyzed.
    let Ok(reader) = LogReader::open(log) else {
        return Ok(());
    };
    let names = &reader.start.problem.dof_names;
    if i >= names.len() || j >= names.len() {
        return Err(Error::Usage(format!(
            "--dofs {i},{j}: the log's configurations have {} coordinates ({})",
            names.len(),
            names.join(", ")
        )));
    }
    Ok(())
}

/// The trace the replay kept of `r`'s log ([`analyze_traced`](planscope_analyzer::replay::analyze_traced)).
pub(crate) fn trace_of(r: &Report) -> Result<&Trace> {
    r.artefacts.get::<Trace>().ok_or_else(|| {
        Error::Usage(format!(
            "{}: the analysis kept no trace of the roadmap (analyze it with analyze_traced)",
            r.summary.log
        ))
    })
}

/// The projection of the roadmap of `r`'s log (the replay's [`Trace`]) with `r`'s node
/// classes.
pub fn chart(r: &Report, o: &Options, who: &str) -> Result<Chart> {
    let trace = trace_of(r)?;
    let names = trace.start.problem.dof_names.clone();
    let problem = crate::shapes::embedded_problem(trace)?;
    let [i, j] = o
        .dofs
        .unwrap_or_else(|| auto_dofs(&names, &trace.start.problem.bounds, problem.as_ref()));
    let dims = names.len();
    if i >= dims || j >= dims {
        return Err(Error::Usage(format!(
            "--dofs {i},{j}: the log's configurations have {dims} coordinates ({})",
            names.join(", ")
        )));
    }
    let axis = |k: usize| ["x", "y", "z"].iter().position(|a| *a == names[k]);
    let workspace = axis(i).zip(axis(j)).filter(|(a, b)| a != b);
    let xy: Vec<(f64, f64)> = trace
        .nodes
        .iter()
        .map(|n| (n.config[i], n.config[j]))
        .collect();
    let edges: Vec<_> = trace
        .edges
        .iter()
        .map(|&(a, b, _)| (xy[a as usize], xy[b as usize], trace.nodes[a as usize].tree))
        .collect();
    let mut solution: Option<Vec<(f64, f64)>> = None;
    let mut ends: Option<((f64, f64), (f64, f64))> = None;
    // The first witness query's last path found: its final solution.
    if let Some(first) = trace.queries.first() {
        for q in trace.queries.iter().filter(|q| q.name == first.name) {
            let at = |c: &[f64]| (c[i], c[j]);
            ends = Some((at(&q.start), at(&q.goal)));
            if q.solved {
                let mut p = vec![at(&q.start)];
                p.extend(q.path.iter().filter_map(|&n| xy.get(n as usize).copied()));
                p.push(at(&q.goal));
                solution = Some(p);
            }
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
            c.legend = NodeClass::ALL
                .iter()
                .zip(CLASS_COLORS)
                .map(|(n, col)| (n.name().to_string(), col))
                .collect();
            let mut unclassified = false;
            for (row, &(x, y)) in r.nodes.iter().zip(&xy) {
                let k = row.class.map_or(4, NodeClass::index);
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

/// Cells per side of the raster [`auto_dofs`] measures cover on.
const COVER_CELLS: usize = 48;

/// The projection used without `--dofs`: of the pairs of workspace coordinates (`x`, `y`, `z`)
/// the log has, the one whose bounds the obstacles' projection covers least, so the roadmap is
/// not drawn behind a wall (rigid-windows' wall covers all of x-y, a strip of x-z); ties go to
/// the lower pair. `[0, 1]` without two workspace coordinates or without the problem.
pub fn auto_dofs(
    names: &[String],
    bounds: &[[f64; 2]],
    problem: Option<&planscope_recorder::Problem>,
) -> [usize; 2] {
    let axes: Vec<(usize, usize)> = names
        .iter()
        .enumerate()
        .filter_map(|(k, n)| Some((k, ["x", "y", "z"].iter().position(|a| a == n)?)))
        .collect();
    let Some(problem) = problem.filter(|_| axes.len() >= 2 && bounds.len() == names.len()) else {
        return [0, 1];
    };
    let (points, indices) = crate::shapes::world(problem);
    let mut best = ([axes[0].0, axes[1].0], f64::INFINITY);
    for (u, &(i, a)) in axes.iter().enumerate() {
        for &(j, b) in &axes[u + 1..] {
            let tris = indices.chunks_exact(3).map(|t| {
                [0, 1, 2].map(|k| {
                    let p = points[t[k] as usize];
                    (p[a], p[b])
                })
            });
            let share = covered_share(bounds[i], bounds[j], tris);
            if share < best.1 {
                best = ([i, j], share);
            }
        }
    }
    best.0
}

/// The share of the rectangle `bx` x `by` whose raster cells' centres lie in some triangle.
fn covered_share(
    bx: [f64; 2],
    by: [f64; 2],
    triangles: impl Iterator<Item = [(f64, f64); 3]>,
) -> f64 {
    let n = COVER_CELLS;
    let (w, h) = ((bx[1] - bx[0]) / n as f64, (by[1] - by[0]) / n as f64);
    if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
        return 0.0;
    }
    let mut covered = vec![false; n * n];
    let cell = |v: f64, lo: f64, d: f64| ((v - lo) / d).floor().clamp(0.0, n as f64 - 1.0) as usize;
    for t in triangles {
        let cross = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
            (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
        };
        let area = cross(t[0], t[1], t[2]);
        if area.abs() < 1e-12 {
            // A face seen edge-on hides nothing.
            continue;
        }
        let (x0, x1) = (
            t.iter().map(|p| p.0).fold(f64::MAX, f64::min),
            t.iter().map(|p| p.0).fold(f64::MIN, f64::max),
        );
        let (y0, y1) = (
            t.iter().map(|p| p.1).fold(f64::MAX, f64::min),
            t.iter().map(|p| p.1).fold(f64::MIN, f64::max),
        );
        if x1 < bx[0] || x0 > bx[1] || y1 < by[0] || y0 > by[1] {
            continue;
        }
        for cy in cell(y0, by[0], h)..=cell(y1, by[0], h) {
            for cx in cell(x0, bx[0], w)..=cell(x1, bx[0], w) {
                let c = (bx[0] + (cx as f64 + 0.5) * w, by[0] + (cy as f64 + 0.5) * h);
                let s = [
                    cross(t[0], t[1], c),
                    cross(t[1], t[2], c),
                    cross(t[2], t[0], c),
                ];
                if s.iter().all(|&v| v * area >= 0.0) {
                    covered[cy * n + cx] = true;
                }
            }
        }
    }
    covered.iter().filter(|&&c| c).count() as f64 / (n * n) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_covers_the_plane_it_lies_in_and_a_strip_of_the_others() {
        let names: Vec<String> = ["x", "y", "z"].map(String::from).to_vec();
        let bounds = [[0.0, 10.0], [0.0, 10.0], [0.0, 10.0]];
        let problem = |text: &str| {
            let dir = tempfile::tempdir().unwrap();
            let p = dir.path().join("p.toml");
            std::fs::write(&p, text).unwrap();
            planscope_recorder::Problem::load(&p).unwrap()
        };
        // One 10 x 10 wall, 0.4 thick, through the middle of the bounds.
        let wall_of = |half: [f64; 3]| {
            problem(&format!(
                r#"
name = "wall"
workspace = 3
start = [1.0, 1.0, 1.0]
goal = [9.0, 9.0, 9.0]
obstacles = [{{ box = {half:?}, at = [5.0, 5.0, 5.0] }}]
[bounds]
x = [0.0, 10.0]
y = [0.0, 10.0]
z = [0.0, 10.0]
[[robot.links]]
shapes = [{{ sphere = 0.1 }}]
"#
            ))
        };
        // Lying in z = 5 it hides x-y, not x-z or y-z.
        let wall = wall_of([5.0, 5.0, 0.2]);
        assert_eq!(auto_dofs(&names, &bounds, Some(&wall)), [0, 2]);
        // Standing in x = 5 it hides y-z: x-y is the first pair left.
        let standing = wall_of([0.2, 5.0, 5.0]);
        assert_eq!(auto_dofs(&names, &bounds, Some(&standing)), [0, 1]);
        let full = |[a, b]: [usize; 2]| {
            let (pts, idx) = crate::shapes::world(&wall);
            covered_share(
                bounds[a],
                bounds[b],
                idx.chunks_exact(3)
                    .map(|t| [0, 1, 2].map(|k| (pts[t[k] as usize][a], pts[t[k] as usize][b]))),
            )
        };
        assert!(full([0, 1]) > 0.99, "{}", full([0, 1]));
        assert!((full([0, 2]) - 0.0417).abs() < 0.03, "{}", full([0, 2]));
        // Without the problem or two workspace coordinates: the first two.
        assert_eq!(auto_dofs(&names, &bounds, None), [0, 1]);
        let joints: Vec<String> = ["j0", "j1", "x"].map(String::from).to_vec();
        assert_eq!(auto_dofs(&joints, &bounds, Some(&wall)), [0, 1]);
    }
}
