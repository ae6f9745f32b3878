//! `planscope export foxglove`: a companion MCAP of Foxglove's well-known schemas (written with
//! the Foxglove SDK), so a run can be watched in Foxglove: the environment and the robot from
//! the embedded problem, the roadmap or trees growing bin by bin (nodes coloured by their class
//! from the analysis, edges), the robot placed at each new node, witness-query paths, and each
//! bin's metrics as a plottable topic. Message times are real: the run's start plus each
//! event's offset.

mod geometry;
mod metrics;

use crate::error::{Error, Result};
use foxglove::messages::{
    line_primitive, Color, FrameTransform, FrameTransforms, LinePrimitive, Quaternion, SceneEntity,
    SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use foxglove::{Context, McapWriter};
use geometry::{identity, position, rgba, triangle_list, triangles_in};
use parry3d_f64::math::Pose as PPose;
use planscope_analyzer::report::Report;
use std::path::{Path, PathBuf};

/// The topics written.
pub const TOPICS: [&str; 6] = [
    "/planscope/environment",
    "/planscope/roadmap",
    "/planscope/robot",
    "/tf",
    "/planscope/queries",
    "/planscope/metrics",
];

/// The world frame every entity is in.
pub const WORLD: &str = "world";

const CLASS_COLORS: [(u8, u8, u8); 5] = [
    (31, 119, 180),
    (44, 160, 44),
    (214, 39, 40),
    (127, 127, 127),
    (0, 0, 0),
];
const TREE_COLORS: [(u8, u8, u8); 4] = [
    (255, 127, 14),
    (148, 103, 189),
    (23, 190, 207),
    (188, 189, 34),
];

/// What an export wrote.
#[derive(Debug, Clone, Default)]
pub struct Written {
    /// Messages per topic, in [`TOPICS`] order.
    pub messages: [u64; 6],
    /// Nanoseconds since the Unix epoch the run started at (0 under the logical clock).
    pub start_ns: u64,
}

/// Unix nanoseconds of an RFC 3339 UTC time `YYYY-MM-DDTHH:MM:SS[.f]Z`.
pub fn unix_nanos(t: &str) -> Option<u64> {
    let t = t.strip_suffix('Z')?;
    let (date, time) = t.split_once('T')?;
    let d: Vec<i64> = date
        .split('-')
        .map(|x| x.parse().ok())
        .collect::<Option<_>>()?;
    let (hms, frac) = time.split_once('.').unwrap_or((time, ""));
    let h: Vec<i64> = hms
        .split(':')
        .map(|x| x.parse().ok())
        .collect::<Option<_>>()?;
    if d.len() != 3 || h.len() != 3 {
        return None;
    }
    // Days from the civil date (Howard Hinnant's algorithm).
    let (y, m, day) = (d[0] - i64::from(d[1] <= 2), d[1], d[2]);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if m > 2 { -3 } else { 9 }) + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let secs = days * 86_400 + h[0] * 3600 + h[1] * 60 + h[2];
    let nanos: u64 = if frac.is_empty() {
        0
    } else {
        format!("{frac:0<9}").get(..9)?.parse().ok()?
    };
    u64::try_from(secs).ok().map(|s| s * 1_000_000_000 + nanos)
}

fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn color((r, g, b): (u8, u8, u8), a: f64) -> Color {
    rgba(r, g, b, a)
}

/// A scene update that adds or replaces `entities`.
fn scene(entities: Vec<SceneEntity>) -> SceneUpdate {
    SceneUpdate {
        deletions: vec![],
        entities,
    }
}

fn entity(id: &str, ns: u64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(ns)),
        frame_id: WORLD.into(),
        id: id.into(),
        ..SceneEntity::default()
    }
}

/// Writes the Foxglove view of `log` (analyzed as `report`) to `out`.
pub fn write(report: &Report, out: &Path) -> Result<Written> {
    let io = |e: std::io::Error| Error::Io {
        path: out.to_path_buf(),
        source: e,
    };
    let fox = |e: foxglove::FoxgloveError| Error::Report {
        path: out.to_path_buf(),
        message: e.to_string(),
    };
    let trace = crate::plots::trace_of(report)?;
    let start = &trace.start;
    let start_ns = start
        .started_at
        .as_deref()
        .and_then(unix_nanos)
        .unwrap_or(0);
    let problem = crate::shapes::embedded_problem(trace)?;
    let translation = start
        .problem
        .dof_names
        .iter()
        .take_while(|n| matches!(n.as_str(), "x" | "y" | "z"))
        .count();

    let ctx = Context::new();
    // Written under a temporary name and renamed when complete, as every planscope output.
    let tmp = PathBuf::from(format!("{}.partial", out.display()));
    // Locked: a second export to the same path is refused instead of writing into this one.
    let file = std::io::BufWriter::new(
        planscope_recorder::problems::files::create_locked(&tmp).map_err(io)?,
    );
    let mcap = McapWriter::new().context(&ctx).create(file).map_err(fox)?;
    let env_ch = ctx.channel_builder(TOPICS[0]).build::<SceneUpdate>();
    let map_ch = ctx.channel_builder(TOPICS[1]).build::<SceneUpdate>();
    let robot_ch = ctx.channel_builder(TOPICS[2]).build::<SceneUpdate>();
    let tf_ch = ctx.channel_builder(TOPICS[3]).build::<FrameTransforms>();
    let query_ch = ctx.channel_builder(TOPICS[4]).build::<SceneUpdate>();
    let metric_ch = ctx
        .channel_builder(TOPICS[5])
        .build::<metrics::BinMetrics>();
    let mut w = Written {
        start_ns,
        ..Written::default()
    };

    // The environment and the robot's links, once, at the run's start.
    if let Some(p) = &problem {
        let mut env = entity("environment", start_ns);
        let (points, indices) = crate::shapes::world(p);
        env.triangles
            .push(triangles_in(points, indices, rgba(160, 160, 160, 0.5)));
        env_ch.log_with_time(&scene(vec![env]), start_ns);
        w.messages[0] += 1;
        let links: Vec<SceneEntity> = p
            .checker
            .robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| SceneEntity {
                frame_id: format!("link{i}"),
                frame_locked: true,
                triangles: vec![triangle_list(
                    l.shape.as_ref(),
                    &PPose::IDENTITY,
                    rgba(255, 187, 0, 0.9),
                )],
                ..entity(&format!("robot-link{i}"), start_ns)
            })
            .collect();
        robot_ch.log_with_time(&scene(links), start_ns);
        w.messages[2] += 1;
    }

    let class_of: Vec<usize> = report
        .nodes
        .iter()
        .map(|r| {
            // The four classes' colours in report order, then black for unclassified nodes.
            r.class.map_or(4, |c| c.index())
        })
        .collect();
    let mut configs: Vec<Vec<f64>> = Vec::new();
    let mut trees: Vec<Option<u32>> = Vec::new();
    let mut bin_nodes: Vec<u64> = Vec::new();
    let mut bin_edges: Vec<(u64, u64)> = Vec::new();
    let mut bins = report.bins.iter().peekable();
    let mut poses = Vec::new();
    let size = node_size(start);
    let flush = |bin: u64,
                 ns: u64,
                 nodes: &mut Vec<u64>,
                 edges: &mut Vec<(u64, u64)>,
                 configs: &[Vec<f64>],
                 trees: &[Option<u32>],
                 w: &mut Written| {
        let mut e = entity(&format!("bin-{bin}"), ns);
        for &n in nodes.iter() {
            let k = class_of.get(n as usize).copied().unwrap_or(4);
            let p = position(&configs[n as usize], translation);
            let mut pose = identity();
            pose.position = Some(Vector3 {
                x: p.x,
                y: p.y,
                z: p.z,
            });
            e.spheres.push(SpherePrimitive {
                pose: Some(pose),
                size: Some(Vector3 {
                    x: size,
                    y: size,
                    z: size,
                }),
                color: Some(color(CLASS_COLORS[k], 1.0)),
            });
        }
        if !edges.is_empty() {
            let mut line = LinePrimitive {
                r#type: line_primitive::Type::LineList as i32,
                pose: Some(identity()),
                thickness: 2.0,
                scale_invariant: true,
                color: Some(rgba(90, 90, 90, 0.8)),
                ..LinePrimitive::default()
            };
            for &(a, b) in edges.iter() {
                line.points
                    .push(position(&configs[a as usize], translation));
                line.points
                    .push(position(&configs[b as usize], translation));
                if let Some(t) = trees[a as usize] {
                    let c = color(TREE_COLORS[t as usize % TREE_COLORS.len()], 0.9);
                    line.colors.push(c);
                    line.colors.push(c);
                }
            }
            e.lines.push(line);
        }
        nodes.clear();
        edges.clear();
        map_ch.log_with_time(&scene(vec![e]), ns);
        w.messages[1] += 1;
    };
    // The trace's events in log order: each node, then the edges added and the queries tried
    // before the next node.
    let (mut edges, mut queries) = (
        trace.edges.iter().peekable(),
        trace.queries.iter().peekable(),
    );
    let mut at_nodes =
        |k: u64, configs: &[Vec<f64>], bin_edges: &mut Vec<(u64, u64)>, w: &mut Written| {
            while let Some(&(a, b, _)) = edges.next_if(|e| e.2 <= k) {
                bin_edges.push((a as u64, b as u64));
            }
            while let Some(q) = queries.next_if(|q| q.after_nodes <= k) {
                if !q.solved {
                    continue;
                }
                let ns = start_ns + q.log_time;
                let mut line = LinePrimitive {
                    r#type: line_primitive::Type::LineStrip as i32,
                    pose: Some(identity()),
                    thickness: 5.0,
                    scale_invariant: true,
                    color: Some(rgba(230, 0, 126, 1.0)),
                    ..LinePrimitive::default()
                };
                line.points.push(position(&q.start, translation));
                for &n in &q.path {
                    if let Some(c) = configs.get(n as usize) {
                        line.points.push(position(c, translation));
                    }
                }
                line.points.push(position(&q.goal, translation));
                let mut e = entity(&format!("query-{}", q.name), ns);
                e.lines.push(line);
                query_ch.log_with_time(&scene(vec![e]), ns);
                w.messages[4] += 1;
            }
        };
    at_nodes(0, &configs, &mut bin_edges, &mut w);
    for (id, n) in trace.nodes.iter().enumerate() {
        let id = id as u64;
        let ns = start_ns + n.log_time;
        while let Some(b) = bins.peek() {
            if b.nodes > id {
                break;
            }
            flush(
                b.bin,
                start_ns + b.log_time,
                &mut bin_nodes,
                &mut bin_edges,
                &configs,
                &trees,
                &mut w,
            );
            bins.next();
        }
        if let Some(p) = &problem {
            p.placement(&n.config, &mut poses);
            let transforms = poses
                .iter()
                .enumerate()
                .map(|(i, q)| FrameTransform {
                    timestamp: Some(stamp(ns)),
                    parent_frame_id: WORLD.into(),
                    child_frame_id: format!("link{i}"),
                    translation: Some(Vector3 {
                        x: q.translation.x,
                        y: q.translation.y,
                        z: q.translation.z,
                    }),
                    rotation: Some(Quaternion {
                        x: q.rotation.x,
                        y: q.rotation.y,
                        z: q.rotation.z,
                        w: q.rotation.w,
                    }),
                })
                .collect();
            tf_ch.log_with_time(&FrameTransforms { transforms }, ns);
            w.messages[3] += 1;
        }
        bin_nodes.push(id);
        configs.push(n.config.clone());
        trees.push(n.tree);
        at_nodes(id + 1, &configs, &mut bin_edges, &mut w);
    }
    let last_ns = start_ns + trace.last_log_time;
    for b in bins {
        flush(
            b.bin,
            (start_ns + b.log_time).max(last_ns),
            &mut bin_nodes,
            &mut bin_edges,
            &configs,
            &trees,
            &mut w,
        );
    }
    for b in &report.bins {
        metric_ch.log_with_time(&metrics::BinMetrics::of(b, report), start_ns + b.log_time);
        w.messages[5] += 1;
    }
    mcap.close().map_err(fox)?;
    std::fs::rename(&tmp, out).map_err(io)?;
    Ok(w)
}

/// A node sphere's diameter: a hundredth of the workspace's diagonal.
fn node_size(start: &planscope_schemas::RunStart) -> f64 {
    let d: f64 = start
        .problem
        .dof_names
        .iter()
        .zip(&start.problem.bounds)
        .filter(|(n, _)| matches!(n.as_str(), "x" | "y" | "z"))
        .map(|(_, [lo, hi])| (hi - lo).powi(2))
        .sum();
    d.sqrt() / 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_times_are_unix_nanoseconds() {
        assert_eq!(unix_nanos("1970-01-01T00:00:00Z"), Some(0));
        assert_eq!(
            unix_nanos("2026-12-17T10:42:32Z"),
            Some(1_797_504_152_000_000_000)
        );
        assert_eq!(
            unix_nanos("2000-03-01T00:00:01.5Z"),
            Some(951_868_801_500_000_000)
        );
        assert_eq!(unix_nanos("yesterday"), None);
    }
}
