//! A bounding-volume tree of oriented boxes over a triangle mesh, for mesh-mesh tests: each box
//! is fitted to its triangles (axes of their vertices' covariance, as FCL's OBBs are), so long
//! thin diagonal triangles get thin boxes, where parry's axis-aligned boxes in the mesh's frame
//! are loose (alpha-1.5: 0.07x FCL's checks/s). Two trees are walked in tandem; box pairs are
//! tested on the fifteen separating axes of two boxes, leaf pairs by `tri_tri`.

use super::tri_tri;
use parry3d_f64::math::{Matrix, Pose, Vector};
use parry3d_f64::shape::TriMesh;

/// Triangles per leaf at most.
const LEAF: usize = 1;

/// The walk's scratch space, kept between checks: the stack of node pairs, and the placed
/// tree's boxes turned into the fixed tree's frame, each computed once a check (when first
/// met) rather than once a box pair; `seen[i] == check` marks node `i`'s entry as current.
#[derive(Default)]
struct Scratch {
    stack: Vec<(u32, u32)>,
    check: u64,
    seen: Vec<u64>,
    placed: Vec<Placed>,
}

/// A node of the placed tree, in the fixed tree's frame.
#[derive(Clone, Copy, Default)]
struct Placed {
    center: Vector,
    axes: Matrix,
    /// Half extents of the axis-aligned box around the turned box.
    aabb: Vector,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

#[derive(Debug, Clone)]
struct Node {
    center: Vector,
    /// Unit axes (columns).
    axes: Matrix,
    half: Vector,
    /// `half`'s length: the radius of a sphere around the box, for a first, cheap test.
    radius: f64,
    /// Half extents of the axis-aligned box (in the tree's frame) around this box: with the
    /// placed box's, a second cheap test before the fifteen axes.
    aabb: Vector,
    /// Leaf: triangles `first..first + count` of `tris`; inner: children `first`, `first + 1`.
    first: u32,
    count: u32,
}

/// Oriented boxes over one mesh's triangles.
#[derive(Debug, Clone)]
pub struct ObbTree {
    nodes: Vec<Node>,
    tris: Vec<[Vector; 3]>,
}

/// Eigenvectors (columns) of a symmetric 3x3 matrix, by Jacobi rotations.
fn eigenvectors(mut a: [[f64; 3]; 3]) -> Matrix {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let (mut p, mut q, mut big) = (0, 1, a[0][1].abs());
        for (i, j) in [(0, 2), (1, 2)] {
            if a[i][j].abs() > big {
                (p, q, big) = (i, j, a[i][j].abs());
            }
        }
        if big < 1e-15 * (a[0][0].abs() + a[1][1].abs() + a[2][2].abs() + 1e-300) {
            break;
        }
        let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
        let t = if theta == 0.0 { 1.0 } else { t };
        let c = 1.0 / (t * t + 1.0).sqrt();
        let s = t * c;
        for row in a.iter_mut() {
            let (akp, akq) = (row[p], row[q]);
            row[p] = c * akp - s * akq;
            row[q] = s * akp + c * akq;
        }
        let (rp, rq) = (a[p], a[q]);
        a[p] = [0, 1, 2].map(|k| c * rp[k] - s * rq[k]);
        a[q] = [0, 1, 2].map(|k| s * rp[k] + c * rq[k]);
        for row in &mut v {
            let (vp, vq) = (row[p], row[q]);
            row[p] = c * vp - s * vq;
            row[q] = s * vp + c * vq;
        }
    }
    let col = |j: usize| Vector::new(v[0][j], v[1][j], v[2][j]).normalize_or_zero();
    let (x, y) = (col(0), col(1));
    // Orthonormal and right-handed whatever the rounding.
    let x = if x.length() > 0.5 { x } else { Vector::X };
    let y = (y - x * x.dot(y)).normalize_or_zero();
    let y = if y.length() > 0.5 {
        y
    } else {
        x.any_orthonormal_vector()
    };
    Matrix::from_cols(x, y, x.cross(y))
}

/// A box around `tris`: centre, axes, half extents. Its extents come from projecting every
/// vertex on the axes, so it bounds the triangles however well the axes fit them.
fn fit(tris: &[[Vector; 3]]) -> (Vector, Matrix, Vector) {
    let n = (tris.len() * 3) as f64;
    let mean = tris.iter().flatten().fold(Vector::ZERO, |s, p| s + *p) / n;
    let mut c = [[0.0; 3]; 3];
    for p in tris.iter().flatten() {
        let d = *p - mean;
        let d = [d.x, d.y, d.z];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] += d[i] * d[j];
            }
        }
    }
    let axes = eigenvectors(c);
    let (mut lo, mut hi) = (Vector::splat(f64::MAX), Vector::splat(f64::MIN));
    for p in tris.iter().flatten() {
        let l = axes.transpose() * (*p - mean);
        lo = lo.min(l);
        hi = hi.max(l);
    }
    let mid = (lo + hi) * 0.5;
    (mean + axes * mid, axes, (hi - lo) * 0.5)
}

impl ObbTree {
    /// The tree of `mesh`'s triangles.
    pub fn new(mesh: &TriMesh) -> ObbTree {
        let mut tris: Vec<[Vector; 3]> = mesh.triangles().map(|t| [t.a, t.b, t.c]).collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 1);
        nodes.push(Node {
            center: Vector::ZERO,
            axes: Matrix::IDENTITY,
            half: Vector::ZERO,
            radius: 0.0,
            aabb: Vector::ZERO,
            first: 0,
            count: 0,
        });
        let len = tris.len();
        Self::grow(&mut nodes, &mut tris, 0, 0, len);
        ObbTree { nodes, tris }
    }

    fn grow(nodes: &mut Vec<Node>, tris: &mut [[Vector; 3]], at: usize, lo: usize, hi: usize) {
        let (center, axes, half) = fit(&tris[lo..hi]);
        nodes[at] = Node {
            center,
            axes,
            half,
            radius: half.length(),
            aabb: abs_times(&axes, half),
            first: lo as u32,
            count: (hi - lo) as u32,
        };
        if hi - lo <= LEAF {
            return;
        }
        // Split at the median centroid along the box's longest axis.
        let k = if half.x >= half.y && half.x >= half.z {
            0
        } else if half.y >= half.z {
            1
        } else {
            2
        };
        let axis = axes.col(k);
        let key = |t: &[Vector; 3]| axis.dot(t[0] + t[1] + t[2]);
        let mid = (lo + hi) / 2;
        tris[lo..hi].select_nth_unstable_by(mid - lo, |a, b| key(a).total_cmp(&key(b)));
        let child = nodes.len();
        for _ in 0..2 {
            nodes.push(nodes[at].clone());
        }
        nodes[at].first = child as u32;
        nodes[at].count = 0;
        Self::grow(nodes, tris, child, lo, mid);
        Self::grow(nodes, tris, child + 1, mid, hi);
    }

    /// The summed surface area (over 8) of the boxes a tree of `mesh` fits to its leaves, one
    /// triangle each (see [`super::AabbTree::leaf_area`]), without building the tree.
    pub fn leaf_area_of(mesh: &TriMesh) -> f64 {
        let leaves = mesh.triangles().map(|t| fit(&[[t.a, t.b, t.c]]).2);
        leaves.map(super::aabb_tree::area).sum()
    }

    /// Whether `self` (at the origin) and `other` placed at `pose` have a triangle pair that
    /// intersects or touches.
    pub fn touches(&self, other: &ObbTree, pose: &Pose) -> bool {
        SCRATCH.with(|s| {
            let s = &mut *s.borrow_mut();
            s.check += 1;
            if s.seen.len() < other.nodes.len() {
                s.seen.resize(other.nodes.len(), 0);
                s.placed.resize(other.nodes.len(), Placed::default());
            }
            s.stack.clear();
            s.stack.push((0, 0));
            self.walk(other, pose, s)
        })
    }

    fn walk(&self, other: &ObbTree, pose: &Pose, s: &mut Scratch) -> bool {
        let rot = Matrix::from_quat(pose.rotation);
        while let Some((a, b)) = s.stack.pop() {
            let (na, nb) = (&self.nodes[a as usize], &other.nodes[b as usize]);
            let pb = if s.seen[b as usize] == s.check {
                s.placed[b as usize]
            } else {
                let axes = rot * nb.axes;
                let p = Placed {
                    center: rot * nb.center + pose.translation,
                    axes,
                    aabb: abs_times(&axes, nb.half),
                };
                s.seen[b as usize] = s.check;
                s.placed[b as usize] = p;
                p
            };
            // Spheres, then axis-aligned boxes: most far pairs end here, before the fifteen
            // axes' matrix product.
            let d = pb.center - na.center;
            let reach = na.radius + nb.radius;
            if d.length_squared() > reach * reach
                || d.abs().cmpgt(na.aabb + pb.aabb).any()
                || !boxes_overlap(na, nb.half, &pb.axes, d)
            {
                continue;
            }
            match (na.count > 0, nb.count > 0) {
                (true, true) => {
                    for tb in &other.tris[nb.first as usize..(nb.first + nb.count) as usize] {
                        let tb = tb.map(|p| pose * p);
                        for ta in &self.tris[na.first as usize..(na.first + na.count) as usize] {
                            if tri_tri::intersect(ta, &tb) {
                                return true;
                            }
                        }
                    }
                }
                // Open the larger box (or the one that is not a leaf).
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

/// `|m| h`: the half extents of the axis-aligned box around a box of half extents `h` and axes
/// `m`'s columns.
fn abs_times(m: &Matrix, h: Vector) -> Vector {
    m.x_axis.abs() * h.x + m.y_axis.abs() * h.y + m.z_axis.abs() * h.z
}

/// The separating-axis test of box `a` and a box of half extents `hb` and axes `b_axes` (both
/// in the fixed tree's frame), its centre `d` from `a`'s: the three face normals of each and
/// the nine edge crosses (Gottschalk et al., OBBTree, 1996).
fn boxes_overlap(a: &Node, hb: Vector, b_axes: &Matrix, d: Vector) -> bool {
    // b's axes in a's frame, and b's centre relative to a's.
    let r = a.axes.transpose() * *b_axes;
    let t = a.axes.transpose() * d;
    let rm = [r.x_axis, r.y_axis, r.z_axis];
    // r[i][j] = a_i . b_j; glam's columns are b's axes.
    let rij = |i: usize, j: usize| rm[j][i];
    let eps = 1e-9;
    let ar = |i: usize, j: usize| rij(i, j).abs() + eps;
    let (ha, t) = (a.half, t);
    for i in 0..3 {
        let rb = hb.x * ar(i, 0) + hb.y * ar(i, 1) + hb.z * ar(i, 2);
        if t[i].abs() > ha[i] + rb {
            return false;
        }
    }
    for j in 0..3 {
        let ra = ha.x * ar(0, j) + ha.y * ar(1, j) + ha.z * ar(2, j);
        let tj = t.x * rij(0, j) + t.y * rij(1, j) + t.z * rij(2, j);
        if tj.abs() > ra + hb[j] {
            return false;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ha[i1] * ar(i2, j) + ha[i2] * ar(i1, j);
            let rb = hb[j1] * ar(i, j2) + hb[j2] * ar(i, j1);
            let tl = t[i2] * rij(i1, j) - t[i1] * rij(i2, j);
            if tl.abs() > ra + rb {
                return false;
            }
        }
    }
    true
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
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let soup = crate::collision::thin_soup;
        let (a, b) = (soup(300, &mut rng), soup(120, &mut rng));
        let (ta, tb) = (ObbTree::new(&a), ObbTree::new(&b));
        let (sa, sb) = (SharedShape::new(a), SharedShape::new(b));
        let mut hits = 0;
        for _ in 0..400 {
            let axis = Vector::new(rng.random(), rng.random(), rng.random()) - 0.5;
            let rot = Rot3::from_axis_angle(axis.normalize(), rng.random::<f64>() * 6.0);
            let at = (Vector::new(rng.random(), rng.random(), rng.random()) - 0.5) * 14.0;
            let pose = Pose::from_parts(at, rot);
            let want = query::intersection_test(&Pose::IDENTITY, sa.as_ref(), &pose, sb.as_ref())
                .unwrap()
                .intersecting;
            assert_eq!(ta.touches(&tb, &pose), want, "{pose:?}");
            hits += want as usize;
        }
        assert!(hits > 40 && hits < 360, "{hits} hits");
    }
}
