//! Foxglove primitives: parry shapes as triangle lists (the environment once, each robot link
//! once in its own frame, placed per node by `FrameTransforms`), poses, colours, positions.

use foxglove::messages::{Color, Point3, Pose, Quaternion, TriangleListPrimitive, Vector3};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::shape::Shape;

/// One triangle list of `shape` at `pose`, in one colour.
pub fn triangle_list(shape: &dyn Shape, pose: &PPose, color: Color) -> TriangleListPrimitive {
    let (mut points, mut indices) = (Vec::new(), Vec::new());
    crate::shapes::triangles(shape, pose, &mut points, &mut indices);
    triangles_in(points, indices, color)
}

/// Triangles (vertices, three indices each) as one triangle list in one colour.
pub fn triangles_in(
    points: Vec<[f64; 3]>,
    indices: Vec<u32>,
    color: Color,
) -> TriangleListPrimitive {
    TriangleListPrimitive {
        pose: Some(identity()),
        points: points
            .into_iter()
            .map(|[x, y, z]| Point3 { x, y, z })
            .collect(),
        color: Some(color),
        colors: Vec::new(),
        indices,
    }
}

/// The identity pose.
pub fn identity() -> Pose {
    Pose {
        position: Some(Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

/// An opaque-ish colour from 8-bit channels.
pub fn rgba(r: u8, g: u8, b: u8, a: f64) -> Color {
    Color {
        r: f64::from(r) / 255.0,
        g: f64::from(g) / 255.0,
        b: f64::from(b) / 255.0,
        a,
    }
}

/// A point of the workspace: a configuration's base translation (z = 0 in the plane).
pub fn position(q: &[f64], translation: usize) -> Point3 {
    Point3 {
        x: q.first().copied().unwrap_or(0.0),
        y: q.get(1).copied().unwrap_or(0.0),
        z: if translation > 2 {
            q.get(2).copied().unwrap_or(0.0)
        } else {
            0.0
        },
    }
}
