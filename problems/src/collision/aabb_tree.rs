//! A bounding-volume tree of axis-aligned boxes (in the mesh's own frame) over a triangle mesh,
//! one triangle a leaf, for the lighter mesh-mesh pairs where fitted boxes ([`super::ObbTree`])
//! do not pay for their fifteen-axis tests. Two trees are walked in tandem, opening the larger
//! box of a pair (as FCL does) rather than both; the placed tree's boxes and triangles are
//! moved into the fixed tree's frame once a check, when first met, rather than once a pair
//! (parry's own walk of its BVHs opens both boxes and moves a box per pair).

use super::tri_tri;
use parry3d_f64::math::{Matrix, Pose, Vector};
use parry3d_f64::shape::TriMesh;

/// A node: a box (centre, half extents) and either one triangle or two children.
#[derive(Debug, Clone, Copy)]
struct Node {
    center: Vector,
    half: Vector,
    /// Leaf: the index of its triangle in `tris`; inner: children `first`, `first + 1`.
    first: u32,
    leaf: bool,
}

/// A node of the placed tree moved into the fixed tree's frame.
#[derive(Clone, Copy, Default)]
struct Placed {
    center: Vector,
    /// Half extents of the axis-aligned box around the turned box.
    aabb: Vector,
}

/// The walk's scratch space, kept between checks; `seen[i] == check` marks node `i`'s placed
/// box (and, for a leaf, its placed triangle) as this check's.
#[derive(Default)]
struct Scratch {
    stack: Vec<(u32, u32)>,
    check: u64,
    seen: Vec<u64>,
    placed: Vec<Placed>,
    tri_seen: Vec<u64>,
    tris: Vec<[Vector; 3]>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Axis-aligned boxes over one mesh's triangles.
#[derive(Debug, Clone)]
pub struct AabbTree {
    nodes: Vec<Node>,
    tris: Vec<[Vector; 3]>,
}

fn bounds(tris: &[[Vector; 3]]) -> (Vector, Vector) {
    let (mut lo, mut hi) = (Vector::splat(f64::MAX), Vector::splat(f64::MIN));
    for p in tris.iter().flatten() {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    ((lo + hi) * 0.5, (hi - lo) * 0.5)
}

/// Tree depth from which nodes are split at the median (see [`sah_split`]); the deepest
/// surface-area tree of OMPL.app's meshes and the heavy two is 26 levels (41,496 triangles).
const SAH_DEPTH: usize = 48;

/// A box's surface area, over 8, from its half extents.
pub(super) fn area(h: Vector) -> f64 {
    h.x * h.y + h.y * h.z + h.z * h.x
}

/// Sorts `tris` along the longest axis of their centroids' bounds and returns where to split
/// them: the split of least surface-area cost (each side's box area times its triangles), so
/// that a few large triangles beside many small ones (a house's walls and its furniture) are
/// not boxed together.
///
/// From depth [`SAH_DEPTH`] on, the split is the median instead: surface-area splits may peel
/// one large triangle off at a time, and a mesh of many large triangles would otherwise make the
/// tree (and its recursive build) as deep as the mesh is long.
fn sah_split(tris: &mut [[Vector; 3]], depth: usize) -> usize {
    let centroid = |t: &[Vector; 3]| t[0] + t[1] + t[2];
    let (mut lo, mut hi) = (Vector::splat(f64::MAX), Vector::splat(f64::MIN));
    for t in tris.iter() {
        lo = lo.min(centroid(t));
        hi = hi.max(centroid(t));
    }
    let ext = hi - lo;
    let k = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let n = tris.len();
    if depth >= SAH_DEPTH {
        tris.select_nth_unstable_by(n / 2, |a, b| centroid(a)[k].total_cmp(&centroid(b)[k]));
        return n / 2;
    }
    tris.sort_unstable_by(|a, b| centroid(a)[k].total_cmp(&centroid(b)[k]));
    let mut right = vec![0.0; n];
    let (mut rlo, mut rhi) = (Vector::splat(f64::MAX), Vector::splat(f64::MIN));
    for i in (1..n).rev() {
        for p in &tris[i] {
            rlo = rlo.min(*p);
            rhi = rhi.max(*p);
        }
        right[i] = area(rhi - rlo) * (n - i) as f64;
    }
    let (mut llo, mut lhi) = (Vector::splat(f64::MAX), Vector::splat(f64::MIN));
    let mut best = (f64::INFINITY, n / 2);
    for (i, cost_right) in right.iter().enumerate().skip(1) {
        for p in &tris[i - 1] {
            llo = llo.min(*p);
            lhi = lhi.max(*p);
        }
        let cost = area(lhi - llo) * i as f64 + cost_right;
        if cost < best.0 {
            best = (cost, i);
        }
    }
    best.1
}

impl AabbTree {
    /// The tree of `mesh`'s triangles.
    pub fn new(mesh: &TriMesh) -> AabbTree {
        let mut tris: Vec<[Vector; 3]> = mesh.triangles().map(|t| [t.a, t.b, t.c]).collect();
        let len = tris.len();
        let mut nodes = Vec::with_capacity(2 * len.max(1));
        nodes.push(Node {
            center: Vector::ZERO,
            half: Vector::ZERO,
            first: 0,
            leaf: true,
        });
        if len > 0 {
            Self::grow(&mut nodes, &mut tris, 0, 0, len, 0);
        }
        AabbTree { nodes, tris }
    }

    fn grow(
        nodes: &mut Vec<Node>,
        tris: &mut [[Vector; 3]],
        at: usize,
        lo: usize,
        hi: usize,
        depth: usize,
    ) {
        let (center, half) = bounds(&tris[lo..hi]);
        nodes[at] = Node {
            center,
            half,
            first: lo as u32,
            leaf: hi - lo == 1,
        };
        if hi - lo == 1 {
            return;
        }
        let mid = lo + sah_split(&mut tris[lo..hi], depth);
        let child = nodes.len();
        nodes.extend([nodes[at]; 2]);
        nodes[at].first = child as u32;
        Self::grow(nodes, tris, child, lo, mid, depth + 1);
        Self::grow(nodes, tris, child + 1, mid, hi, depth + 1);
    }

    /// The summed surface area of the leaves' boxes: with [`super::ObbTree::leaf_area`], how
    /// loosely axis-aligned boxes fit this mesh's triangles.
    pub fn leaf_area(&self) -> f64 {
        self.nodes
            .iter()
            .filter(|n| n.leaf)
            .map(|n| area(n.half))
            .sum()
    }

    /// Whether `self` (at the origin) and `other` placed at `pose` have a triangle pair that
    /// intersects or touches.
    pub fn touches(&self, other: &AabbTree, pose: &Pose) -> bool {
        if self.tris.is_empty() || other.tris.is_empty() {
            return false;
        }
        SCRATCH.with(|s| {
            let s = &mut *s.borrow_mut();
            s.check += 1;
            if s.seen.len() < other.nodes.len() {
                s.seen.resize(other.nodes.len(), 0);
                s.placed.resize(other.nodes.len(), Placed::default());
            }
            if s.tri_seen.len() < other.tris.len() {
                s.tri_seen.resize(other.tris.len(), 0);
                s.tris.resize(other.tris.len(), [Vector::ZERO; 3]);
            }
            s.stack.clear();
            s.stack.push((0, 0));
            self.walk(other, pose, s)
        })
    }

    fn walk(&self, other: &AabbTree, pose: &Pose, s: &mut Scratch) -> bool {
        let rot = Matrix::from_quat(pose.rotation);
        // Column j of `abs`: |robot axis j| with a small slack that keeps near-parallel axes
        // safe; row i of `abs_t`, the same numbers, for the robot-frame axes' test.
        let slack = Vector::splat(1e-12);
        let abs = Matrix::from_cols(
            rot.x_axis.abs() + slack,
            rot.y_axis.abs() + slack,
            rot.z_axis.abs() + slack,
        );
        let (rot_t, abs_t) = (rot.transpose(), abs.transpose());
        while let Some((a, b)) = s.stack.pop() {
            let (na, nb) = (&self.nodes[a as usize], &other.nodes[b as usize]);
            let pb = if s.seen[b as usize] == s.check {
                s.placed[b as usize]
            } else {
                let p = Placed {
                    center: rot * nb.center + pose.translation,
                    aabb: abs * nb.half,
                };
                s.seen[b as usize] = s.check;
                s.placed[b as usize] = p;
                p
            };
            // The separating-axis test on the six face normals: the fixed frame's three (the
            // placed box's axis-aligned box), then the placed box's own three.
            let d = pb.center - na.center;
            if d.abs().cmpgt(na.half + pb.aabb).any()
                || (rot_t * d).abs().cmpgt(abs_t * na.half + nb.half).any()
            {
                continue;
            }
            match (na.leaf, nb.leaf) {
                (true, true) => {
                    let j = nb.first as usize;
                    if s.tri_seen[j] != s.check {
                        s.tri_seen[j] = s.check;
                        s.tris[j] = other.tris[j].map(|p| pose * p);
                    }
                    if tri_tri::intersect(&self.tris[na.first as usize], &s.tris[j]) {
                        return true;
                    }
                }
                (false, true) => s.stack.extend([(na.first, b), (na.first + 1, b)]),
                (true, false) => s.stack.extend([(a, nb.first), (a, nb.first + 1)]),
                (false, false) => {
                    if na.half.length_squared() >= nb.half.length_squared() {
                        s.stack.extend([(na.first, b), (na.first + 1, b)]);
                    } else {
                        s.stack.extend([(a, nb.first), (a, nb.first + 1)]);
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rot3;
    use parry3d_f64::query;
    use parry3d_f64::shape::SharedShape;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random thin-triangle soups, placed at random: the tree gives parry's generic mesh-mesh
    /// answer every time, and both answers occur.
    #[test]
    fn agrees_with_parrys_mesh_query() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let soup = crate::collision::thin_soup;
        // Placed about the two soups' centres, within `spread`.
        for (na, nb, spread) in [(300, 120, 10.0), (1, 1, 2.0), (2, 57, 4.0), (640, 3, 6.0)] {
            let (a, b) = (soup(na, &mut rng), soup(nb, &mut rng));
            let centre = |m: &TriMesh| {
                m.vertices().iter().fold(Vector::ZERO, |s, p| s + *p) / m.vertices().len() as f64
            };
            let (ca, cb) = (centre(&a), centre(&b));
            let (ta, tb) = (AabbTree::new(&a), AabbTree::new(&b));
            let (sa, sb) = (SharedShape::new(a), SharedShape::new(b));
            let mut hits = 0;
            for _ in 0..400 {
                let axis = Vector::new(rng.random(), rng.random(), rng.random()) - 0.5;
                let rot = Rot3::from_axis_angle(axis.normalize(), rng.random::<f64>() * 6.0);
                let off = Vector::new(rng.random(), rng.random(), rng.random()) - 0.5;
                let at = ca - rot * cb + off * spread;
                let pose = Pose::from_parts(at, rot);
                let want =
                    query::intersection_test(&Pose::IDENTITY, sa.as_ref(), &pose, sb.as_ref())
                        .unwrap()
                        .intersecting;
                assert_eq!(ta.touches(&tb, &pose), want, "{na}/{nb} {pose:?}");
                hits += want as usize;
            }
            assert!(hits > 4 && hits < 396, "{na}/{nb}: {hits} hits");
        }
    }

    /// A mesh that surface-area splits would peel one triangle at a time (triangles of every
    /// size sharing a vertex, each twice the one before): the tree stays shallow (the
    /// median takes over from `SAH_DEPTH`), and its walk still finds a touching pair and misses
    /// a far one.
    #[test]
    fn peeling_meshes_build_shallow_trees() {
        let n = 200u32;
        let mut v = Vec::new();
        let mut idx = Vec::new();
        for i in 0..n {
            let s = 2f64.powi(i as i32);
            v.extend([
                Vector::ZERO,
                Vector::new(s, 0.1 * s, 0.0),
                Vector::new(0.0, s, 0.2),
            ]);
            idx.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let mesh = TriMesh::new(v, idx).unwrap();
        let tree = AabbTree::new(&mesh);
        fn depth(t: &AabbTree, at: usize) -> usize {
            let node = &t.nodes[at];
            if node.leaf {
                1
            } else {
                let c = node.first as usize;
                1 + depth(t, c).max(depth(t, c + 1))
            }
        }
        let d = depth(&tree, 0);
        let bound = SAH_DEPTH + (n as f64).log2().ceil() as usize + 2;
        assert!(d <= bound, "depth {d} over {bound}");
        let probe = AabbTree::new(
            &TriMesh::new(
                vec![Vector::ZERO, Vector::X * 0.5, Vector::Y * 0.5],
                vec![[0, 1, 2]],
            )
            .unwrap(),
        );
        let far = Pose::from_translation(Vector::new(0.0, 0.0, 50.0));
        assert!(tree.touches(&probe, &Pose::IDENTITY));
        assert!(!tree.touches(&probe, &far));
    }
}
