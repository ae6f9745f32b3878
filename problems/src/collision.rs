//! Collision checking with parry3d-f64: robot placement (rigid bodies and serial chains),
//! obstacles, validity, clearance and penetration.
//!
//! Meshes are surfaces, as FCL (and so OMPL.app) treats them: a robot wholly inside a closed mesh
//! touches no triangle and is free. A mesh obstacle asked to be solid (`solid = true` in a TOML
//! problem; it must be closed and consistently oriented, see [`Mesh::is_closed`]) is also tested
//! by point containment (pseudo-normals, `TriMeshFlags::ORIENTED`) with one point of each robot
//! link: a link that touches no surface is either wholly inside or wholly outside. An obstacle
//! wholly inside a closed robot mesh is not detected.

use crate::mesh::Mesh;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{self, DefaultQueryDispatcher};
use parry3d_f64::shape::{Shape, SharedShape, TriMesh, TriMeshFlags, TypedCompositeShape};

use std::sync::Arc;

mod aabb_tree;
mod contacts;
mod obb_tree;
mod tri_tri;

pub use aabb_tree::AabbTree;
pub use contacts::Contact;
pub use obb_tree::ObbTree;

/// How much larger the axis-aligned boxes of a mesh's triangles are than their fitted boxes
/// (summed surface areas) from which a mesh pair is walked on fitted boxes: long thin triangles
/// at every angle (alpha-1.5's, spiky-forest's: 4.6-14.4) need them, while on meshes built
/// along their axes (OMPL.app's rooms and polygons, 0.95-1.37) the fifteen-axis tests of fitted
/// boxes cost more than their fit saves (BENCHMARKS.md).
const OBB_LOOSENESS: f64 = 1.5;

/// A mesh's box trees for mesh-mesh tests: axis-aligned boxes, and fitted ones where a pair it
/// is in needs them.
#[derive(Clone)]
struct MeshTrees {
    aabb: Arc<AabbTree>,
    obb: Option<Arc<ObbTree>>,
    /// Leaf box area, axis-aligned over fitted (see [`OBB_LOOSENESS`]).
    looseness: f64,
}

impl MeshTrees {
    /// The axis-aligned tree and the looseness; the fitted tree is built by
    /// [`MeshTrees::fit`] where a pair needs it.
    fn new(mesh: &TriMesh) -> Self {
        let aabb = AabbTree::new(mesh);
        let looseness = aabb.leaf_area() / ObbTree::leaf_area_of(mesh).max(f64::MIN_POSITIVE);
        MeshTrees {
            aabb: Arc::new(aabb),
            obb: None,
            looseness,
        }
    }

    /// Builds the fitted tree of each mesh in `trees` (by `shapes`, in the same order) that is
    /// walked on fitted boxes with one of `others`.
    fn fit<'a>(
        trees: &mut [Option<MeshTrees>],
        shapes: impl Iterator<Item = &'a SharedShape>,
        others: &[Option<MeshTrees>],
    ) {
        for (t, s) in trees.iter_mut().zip(shapes) {
            if let (Some(t), Some(mesh)) = (t, s.as_trimesh()) {
                if others.iter().flatten().any(|o| t.fitted_with(o)) {
                    t.obb = Some(Arc::new(ObbTree::new(mesh)));
                }
            }
        }
    }

    /// Whether this mesh and `other` are walked on fitted boxes.
    fn fitted_with(&self, other: &MeshTrees) -> bool {
        self.looseness.max(other.looseness) >= OBB_LOOSENESS
    }
}

/// One rigid link of a robot.
#[derive(Clone)]
pub struct Link {
    /// The link's geometry in its own frame.
    pub shape: SharedShape,
    /// A point of the link (link frame), for containment tests.
    pub probe: Vector,
    /// Largest distance of the link's geometry from its frame origin.
    pub radius: f64,
}

/// A revolute joint between a link and the one before it.
#[derive(Debug, Clone, Copy)]
pub struct Joint {
    /// Joint origin in the previous link's frame.
    pub offset: Vector,
    /// Rotation axis (unit) in the previous link's frame.
    pub axis: Vector,
}

/// A rigid body (one link) or a serial chain (links joined by revolute joints).
#[derive(Clone)]
pub struct Robot {
    /// Links from the base outwards.
    pub links: Vec<Link>,
    /// `links.len() - 1` joints; joint `i` joins link `i` to link `i + 1`.
    pub joints: Vec<Joint>,
}

impl Robot {
    /// Upper bound of the distance from the base origin to any robot point.
    pub fn radius(&self) -> f64 {
        let reach: f64 = self.joints.iter().map(|j| j.offset.length()).sum();
        reach + self.links.iter().map(|l| l.radius).fold(0.0, f64::max)
    }
}

/// The obstacles.
#[derive(Clone, Default)]
pub struct World {
    /// Primitive obstacles (boxes, balls, capsules) in one compound, with its BVH.
    pub primitives: Option<SharedShape>,
    /// Mesh obstacles (each with its own BVH), in world coordinates.
    pub meshes: Vec<WorldMesh>,
    /// Number of obstacles as listed in the problem.
    pub count: usize,
    /// What the problem calls each part of `primitives`, in order (`obstacles[3]`).
    pub primitive_names: Vec<String>,
}

/// A mesh obstacle.
#[derive(Clone)]
pub struct WorldMesh {
    /// The triangles.
    pub shape: SharedShape,
    /// Tested by point containment too (a closed, oriented mesh asked to be solid).
    pub solid: bool,
    /// What the problem calls it (its file), for [`Checker::contacts`].
    pub name: String,
}

/// Why a mesh cannot be built as asked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MeshShapeError {
    /// Degenerate: no triangle left after welding, or parry refused it.
    Degenerate,
    /// Asked to be solid, but `open_edges` edges are not shared by exactly two triangles
    /// traversing them in opposite directions.
    NotClosed {
        /// Edges that break closedness.
        open_edges: usize,
    },
}

/// Builds a parry shape from a mesh: a surface, or (`solid`) a closed mesh oriented outwards so
/// point containment works.
pub fn trimesh_shape(mesh: &Mesh, solid: bool) -> Result<SharedShape, MeshShapeError> {
    let mut m = mesh.welded();
    let flags = if solid {
        let open_edges = m.open_edges();
        if open_edges > 0 {
            return Err(MeshShapeError::NotClosed { open_edges });
        }
        if m.signed_volume() < 0.0 {
            m.flip();
        }
        TriMeshFlags::ORIENTED
    } else {
        TriMeshFlags::empty()
    };
    let tm = TriMesh::with_flags(m.vertices, m.triangles, flags)
        .map_err(|_| MeshShapeError::Degenerate)?;
    Ok(SharedShape::new(tm))
}

/// Whether `shape` at `pose` touches the composite obstacle `world` (placed at the origin).
///
/// This is parry's own query for a composite shape (BVH walk, then the pair tests through its
/// default dispatcher), called directly: the world's type is known here, so there is no need to
/// go through `query::intersection_test`, which would compose the two poses, try nine other
/// shape pairs first and then invert the pose again (~400 instructions, a third of a box
/// among boxes). Same answers (tested). For convex shapes only: see `link_hits_world`.
fn world_hits<W: TypedCompositeShape>(world: &W, pose: &Pose, shape: &dyn Shape) -> bool {
    query::details::intersection_test_composite_shape_shape(
        &DefaultQueryDispatcher,
        pose,
        world,
        shape,
    )
    .intersecting
}

/// Whether `shape` at `pose` touches `obstacle` (placed at the origin), asked the generic way.
fn generic_hit(pose: &Pose, shape: &dyn Shape, obstacle: &SharedShape) -> bool {
    hit(query::intersection_test(
        pose,
        shape,
        &Pose::IDENTITY,
        obstacle.as_ref(),
    ))
}

/// An unsupported shape pair counts as a collision: an unknown answer must not pass as free.
fn hit(r: Result<query::ShapeIntersection, query::Unsupported>) -> bool {
    r.map(|i| i.intersecting).unwrap_or(true)
}

/// Collision queries against a robot and its world; every query is counted.
#[derive(Clone)]
pub struct Checker {
    /// The robot.
    pub robot: Robot,
    /// The obstacles.
    pub world: World,
    /// Whether non-adjacent links of a chain are tested against each other.
    pub self_collision: bool,
    /// Box trees of the mesh links and of the mesh obstacles (none: not a mesh).
    link_trees: Vec<Option<MeshTrees>>,
    world_trees: Vec<Option<MeshTrees>>,
}

impl Checker {
    /// A checker for `robot` among `world`.
    pub fn new(robot: Robot, world: World) -> Self {
        let trees = |s: &SharedShape| s.as_trimesh().map(MeshTrees::new);
        let mut link_trees: Vec<_> = robot.links.iter().map(|l| trees(&l.shape)).collect();
        let mut world_trees: Vec<_> = world.meshes.iter().map(|m| trees(&m.shape)).collect();
        MeshTrees::fit(
            &mut link_trees,
            robot.links.iter().map(|l| &l.shape),
            &world_trees,
        );
        MeshTrees::fit(
            &mut world_trees,
            world.meshes.iter().map(|m| &m.shape),
            &link_trees,
        );
        Checker {
            link_trees,
            world_trees,
            robot,
            world,
            self_collision: true,
        }
    }

    /// World poses of the links for a base pose and joint angles.
    pub fn link_poses(&self, base: Pose, joints: &[f64], out: &mut Vec<Pose>) {
        out.clear();
        out.push(base);
        let mut p = base;
        for (j, a) in self.robot.joints.iter().zip(joints) {
            p = p
                * Pose::from_translation(j.offset)
                * Pose::from_rotation(crate::trig::axis_angle(j.axis, *a));
            out.push(p);
        }
    }

    pub(crate) fn link_hits_world(&self, pose: &Pose, li: usize) -> bool {
        let link = &self.robot.links[li];
        let shape = link.shape.as_ref();
        let surfaces = if let Some(c) = shape.as_compound() {
            // A compound's parts are convex (parry allows no nesting), so each goes the direct
            // way; the generic query would walk the compound's BVH with the whole world's box,
            // which keeps nearly every part, and dispatch each part again.
            c.shapes()
                .iter()
                .any(|(at, part)| self.convex_hits(&(*pose * *at), part.as_ref()))
        } else if shape.as_trimesh().is_some() {
            // A mesh link: mesh obstacles by a tandem walk of the two box trees (as FCL does;
            // parry's own mesh-mesh query walks the robot's whole BVH for every world triangle
            // inside the robot's box), primitives the generic way.
            let lt = self.link_trees[li].as_ref();
            self.world
                .primitives
                .iter()
                .any(|o| generic_hit(pose, shape, o))
                || self
                    .world
                    .meshes
                    .iter()
                    .zip(&self.world_trees)
                    .any(|(m, wt)| match (lt, wt) {
                        (Some(lt), Some(wt)) => match (&lt.obb, &wt.obb) {
                            (Some(lo), Some(wo)) if lt.fitted_with(wt) => wo.touches(lo, pose),
                            _ => wt.aabb.touches(&lt.aabb, pose),
                        },
                        _ => generic_hit(pose, shape, &m.shape),
                    })
        } else if shape.as_composite_shape().is_some() {
            self.generic_hits(pose, shape)
        } else {
            self.convex_hits(pose, shape)
        };
        surfaces || self.inside_solid(pose, link)
    }

    /// Whether the link's probe point lies inside a solid mesh obstacle.
    fn inside_solid(&self, pose: &Pose, link: &Link) -> bool {
        let id = Pose::IDENTITY;
        self.world
            .meshes
            .iter()
            .any(|m| m.solid && m.shape.as_ref().contains_point(&id, pose * link.probe))
    }

    /// The obstacles' shapes: the primitives' compound, then the meshes.
    fn obstacles(&self) -> impl Iterator<Item = &SharedShape> {
        let w = &self.world;
        w.primitives.iter().chain(w.meshes.iter().map(|m| &m.shape))
    }

    /// Whether the convex `shape` at `pose` touches an obstacle's surface.
    fn convex_hits(&self, pose: &Pose, shape: &dyn Shape) -> bool {
        self.obstacles().any(|s| {
            if let Some(c) = s.as_compound() {
                world_hits(c, pose, shape)
            } else if let Some(t) = s.as_trimesh() {
                world_hits(t, pose, shape)
            } else {
                generic_hit(pose, shape, s)
            }
        })
    }

    /// Whether `shape` at `pose` touches an obstacle's surface, by parry's generic query.
    fn generic_hits(&self, pose: &Pose, shape: &dyn Shape) -> bool {
        self.obstacles().any(|s| generic_hit(pose, shape, s))
    }

    /// Whether the robot placed at `poses` collides with the world or itself (one check).
    pub fn collides(&self, poses: &[Pose]) -> bool {
        for (li, pose) in poses.iter().enumerate().take(self.robot.links.len()) {
            if self.link_hits_world(pose, li) {
                return true;
            }
        }
        if self.self_collision {
            let links = &self.robot.links;
            for i in 0..links.len() {
                for j in i + 2..links.len() {
                    // Bounding spheres first: long chains have thousands of link pairs.
                    let gap = (poses[i].translation - poses[j].translation).length();
                    if gap > links[i].radius + links[j].radius {
                        continue;
                    }
                    if hit(query::intersection_test(
                        &poses[i],
                        links[i].shape.as_ref(),
                        &poses[j],
                        links[j].shape.as_ref(),
                    )) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Distance from the robot at `poses` to the nearest obstacle (0 when touching; one check).
    pub fn clearance(&self, poses: &[Pose]) -> f64 {
        let id = Pose::IDENTITY;
        let mut best = f64::INFINITY;
        for (pose, link) in poses.iter().zip(&self.robot.links) {
            let shapes = self
                .world
                .primitives
                .iter()
                .chain(self.world.meshes.iter().map(|m| &m.shape));
            for s in shapes {
                if let Ok(d) = query::distance(pose, link.shape.as_ref(), &id, s.as_ref()) {
                    best = best.min(d.distance);
                }
            }
            for m in self.world.meshes.iter().filter(|m| m.solid) {
                if m.shape.as_ref().contains_point(&id, pose * link.probe) {
                    return 0.0;
                }
            }
        }
        best
    }

    /// Estimated penetration depth of the robot at `poses` into the obstacles (0 when free;
    /// one check). Where parry has no contact query for a pair of shapes the estimate is the
    /// link's radius, an upper bound.
    pub fn penetration(&self, poses: &[Pose]) -> f64 {
        let id = Pose::IDENTITY;
        let mut depth: f64 = 0.0;
        for (pose, link) in poses.iter().zip(&self.robot.links) {
            let shapes = self
                .world
                .primitives
                .iter()
                .chain(self.world.meshes.iter().map(|m| &m.shape));
            for s in shapes {
                match query::contact(pose, link.shape.as_ref(), &id, s.as_ref(), 0.0) {
                    Ok(Some(c)) if c.dist < 0.0 => depth = depth.max(-c.dist),
                    Ok(_) => {}
                    Err(_) => depth = depth.max(link.radius),
                }
            }
        }
        depth
    }
}

/// `n` random long thin triangles about a 4-unit cube, for the box trees' tests.
#[cfg(test)]
fn thin_soup(n: usize, rng: &mut rand_chacha::ChaCha8Rng) -> TriMesh {
    use rand::RngExt;
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for i in 0..n {
        let c = Vector::new(rng.random(), rng.random(), rng.random()) * 4.0;
        let d = Vector::new(rng.random(), rng.random(), rng.random()) - 0.5;
        let e = Vector::new(rng.random(), rng.random(), rng.random()) * 0.1;
        v.extend([c, c + d * 3.0, c + e]);
        idx.push([3 * i as u32, 3 * i as u32 + 1, 3 * i as u32 + 2]);
    }
    TriMesh::new(v, idx).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_mesh(half: f64) -> Mesh {
        let v = |x: f64, y: f64, z: f64| Vector::new(x * half, y * half, z * half);
        Mesh {
            vertices: vec![
                v(-1., -1., -1.),
                v(1., -1., -1.),
                v(1., 1., -1.),
                v(-1., 1., -1.),
                v(-1., -1., 1.),
                v(1., -1., 1.),
                v(1., 1., 1.),
                v(-1., 1., 1.),
            ],
            triangles: vec![
                [0, 2, 1],
                [0, 3, 2],
                [4, 5, 6],
                [4, 6, 7],
                [0, 1, 5],
                [0, 5, 4],
                [1, 2, 6],
                [1, 6, 5],
                [2, 3, 7],
                [2, 7, 6],
                [3, 0, 4],
                [3, 4, 7],
            ],
        }
    }

    fn ball_robot(r: f64) -> Robot {
        Robot {
            links: vec![Link {
                shape: SharedShape::ball(r),
                probe: Vector::ZERO,
                radius: r,
            }],
            joints: vec![],
        }
    }

    #[test]
    fn a_robot_inside_a_closed_mesh_collides() {
        let shape = trimesh_shape(&cube_mesh(10.0), true).unwrap();
        let world = World {
            meshes: vec![WorldMesh {
                shape,
                solid: true,
                name: "cube".into(),
            }],
            count: 1,
            ..World::default()
        };
        let c = Checker::new(ball_robot(1.0), world);
        assert!(c.collides(&[Pose::IDENTITY]), "inside the hollow mesh");
        assert!(
            c.collides(&[Pose::from_translation(Vector::new(10.0, 0.0, 0.0))]),
            "on the surface"
        );
        assert!(
            !c.collides(&[Pose::from_translation(Vector::new(20.0, 0.0, 0.0))]),
            "outside"
        );
        assert!(
            (c.clearance(&[Pose::from_translation(Vector::new(20.0, 0.0, 0.0))]) - 9.0).abs()
                < 1e-9
        );
        assert_eq!(c.clearance(&[Pose::IDENTITY]), 0.0);
    }

    #[test]
    fn an_open_mesh_is_a_surface() {
        let mut m = cube_mesh(10.0);
        m.triangles.truncate(10);
        assert_eq!(
            trimesh_shape(&m, true).err(),
            Some(MeshShapeError::NotClosed { open_edges: 4 })
        );
        let world = |solid| World {
            meshes: vec![WorldMesh {
                shape: trimesh_shape(&cube_mesh(10.0), solid).unwrap(),
                solid,
                name: "cube".into(),
            }],
            count: 1,
            ..World::default()
        };
        // A closed mesh not asked to be solid is a surface too, as in FCL.
        let c = Checker::new(ball_robot(1.0), world(false));
        assert!(!c.collides(&[Pose::IDENTITY]));
        assert!(c.collides(&[Pose::from_translation(Vector::new(10.0, 0.0, 0.0))]));
        let c = Checker::new(ball_robot(1.0), world(true));
        assert!(c.collides(&[Pose::IDENTITY]));
    }

    #[test]
    fn penetration_of_primitives() {
        let prims =
            SharedShape::compound(vec![(Pose::IDENTITY, SharedShape::cuboid(1.0, 1.0, 1.0))]);
        let world = World {
            primitives: Some(prims),
            count: 1,
            primitive_names: vec!["obstacles[0]".into()],
            ..World::default()
        };
        let c = Checker::new(ball_robot(0.5), world);
        let p = c.penetration(&[Pose::from_translation(Vector::new(1.25, 0.0, 0.0))]);
        assert!((p - 0.25).abs() < 1e-6, "{p}");
        assert_eq!(
            c.penetration(&[Pose::from_translation(Vector::new(3.0, 0.0, 0.0))]),
            0.0
        );
    }

    /// The direct composite query must give the generic `query::intersection_test`'s answer on
    /// every bundled problem's shapes (boxes, balls, capsules and meshes, robots and worlds).
    #[test]
    fn world_query_agrees_with_the_generic_one() {
        use rand::SeedableRng;
        let id = Pose::IDENTITY;
        for name in crate::problem::bundled_names() {
            let p = crate::problem::Problem::open(name).unwrap();
            let c = &p.checker;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let (mut hits, mut poses) = (0, Vec::new());
            for _ in 0..300 {
                p.placement(&p.sample(&mut rng), &mut poses);
                for (pose, link) in poses.iter().zip(&c.robot.links) {
                    let s = link.shape.as_ref();
                    let generic = c
                        .world
                        .primitives
                        .iter()
                        .any(|w| hit(query::intersection_test(pose, s, &id, w.as_ref())))
                        || c.world.meshes.iter().any(|m| {
                            hit(query::intersection_test(pose, s, &id, m.shape.as_ref()))
                                || m.solid && m.shape.contains_point(&id, pose * link.probe)
                        });
                    let li = c
                        .robot
                        .links
                        .iter()
                        .position(|l| std::ptr::eq(l, link))
                        .unwrap();
                    assert_eq!(c.link_hits_world(pose, li), generic, "{name} {pose:?}");
                    hits += generic as usize;
                }
            }
            // Both answers occur, so the comparison means something.
            assert!(hits > 0 && hits < 300 * poses.len(), "{name}: {hits} hits");
        }
    }
}
