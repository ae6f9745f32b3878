//! parry shapes as triangles, for the Foxglove view and the roadmap figure's obstacles.

use parry3d_f64::math::Pose;
use parry3d_f64::shape::Shape;

/// Triangles of `shape` placed by `pose`: vertices appended to `points`, three indices (into
/// `points`) per triangle appended to `indices`. Compounds are walked; shapes without a
/// triangulation here (half-spaces, heightfields) add nothing.
pub fn triangles(
    shape: &dyn Shape,
    pose: &Pose,
    points: &mut Vec<[f64; 3]>,
    indices: &mut Vec<u32>,
) {
    let mut put = |vs: &[parry3d_f64::math::Vector], idx: &[[u32; 3]]| {
        let base = points.len() as u32;
        points.extend(vs.iter().map(|v| {
            let p = pose.transform_point(*v);
            [p.x, p.y, p.z]
        }));
        indices.extend(idx.iter().flatten().map(|i| base + i));
    };
    if let Some(c) = shape.as_compound() {
        for (p, s) in c.shapes() {
            triangles(s.as_ref(), &(*pose * *p), points, indices);
        }
    } else if let Some(m) = shape.as_trimesh() {
        put(m.vertices(), m.indices());
    } else if let Some(c) = shape.as_cuboid() {
        let (v, i) = c.to_trimesh();
        put(&v, &i);
    } else if let Some(b) = shape.as_ball() {
        let (v, i) = b.to_trimesh(16, 8);
        put(&v, &i);
    } else if let Some(c) = shape.as_capsule() {
        let (v, i) = c.to_trimesh(16, 8);
        put(&v, &i);
    } else if let Some(c) = shape.as_cylinder() {
        let (v, i) = c.to_trimesh(16);
        put(&v, &i);
    }
}

/// Every obstacle of `problem`'s world as triangles.
pub fn world(problem: &planscope_recorder::Problem) -> (Vec<[f64; 3]>, Vec<u32>) {
    let (mut points, mut indices) = (Vec::new(), Vec::new());
    let w = &problem.checker.world;
    if let Some(s) = &w.primitives {
        triangles(s.as_ref(), &Pose::IDENTITY, &mut points, &mut indices);
    }
    for m in &w.meshes {
        triangles(m.shape.as_ref(), &Pose::IDENTITY, &mut points, &mut indices);
    }
    (points, indices)
}

/// The problem embedded in the log `reader` is reading (None: it has no problem attachments).
pub fn embedded_problem(
    trace: &planscope_analyzer::trace::Trace,
) -> crate::Result<Option<planscope_recorder::Problem>> {
    let Some((main, files)) = trace.problem_files.clone() else {
        return Ok(None);
    };
    let files = planscope_recorder::problems::problem::ProblemFiles { main, files };
    Ok(Some(
        planscope_recorder::Problem::from_files(&files).map_err(planscope_recorder::Error::from)?,
    ))
}
