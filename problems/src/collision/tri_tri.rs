//! Triangle-triangle intersection (Möller, "A fast triangle-triangle intersection test",
//! 1997): the leaf test of the mesh-mesh walk. parry answers the same question by GJK on two
//! support maps, which took 60 % of a check on alpha-1.5; this test is a few dozen flops.
//! Touching counts as intersecting, as in parry's and FCL's tests.

use parry3d_f64::math::Vector;

/// Whether triangles `a` and `b` (same frame) intersect or touch.
pub(crate) fn intersect(a: &[Vector; 3], b: &[Vector; 3]) -> bool {
    let nb = (b[1] - b[0]).cross(b[2] - b[0]);
    let na = (a[1] - a[0]).cross(a[2] - a[0]);
    let s = scale(a, b);
    if nb.length() <= 1e-12 * s * s || na.length() <= 1e-12 * s * s {
        // A degenerate triangle has no plane: parry's general test (rare in meshes).
        return gjk(a, b);
    }
    // The plane of b; a entirely on one side cannot touch b.
    let db = a.map(|p| nb.dot(p - b[0]));
    let eps_b = 1e-12 * nb.length() * scale(a, b);
    let db = db.map(|d| if d.abs() <= eps_b { 0.0 } else { d });
    if same_side(&db) {
        return false;
    }
    let da = b.map(|p| na.dot(p - a[0]));
    let eps_a = 1e-12 * na.length() * scale(a, b);
    let da = da.map(|d| if d.abs() <= eps_a { 0.0 } else { d });
    if same_side(&da) {
        return false;
    }
    if db.iter().all(|d| *d == 0.0) || da.iter().all(|d| *d == 0.0) {
        return coplanar(a, b, na);
    }
    // Both cross the other's plane: compare their intervals on the line of intersection.
    let dir = na.cross(nb);
    let axis = dir.abs().max_position();
    let (ia, ib) = (interval(a, &db, axis), interval(b, &da, axis));
    ia.0 <= ib.1 && ib.0 <= ia.1
}

fn gjk(a: &[Vector; 3], b: &[Vector; 3]) -> bool {
    use parry3d_f64::math::Pose;
    use parry3d_f64::shape::Triangle;
    parry3d_f64::query::intersection_test(
        &Pose::IDENTITY,
        &Triangle::new(a[0], a[1], a[2]),
        &Pose::IDENTITY,
        &Triangle::new(b[0], b[1], b[2]),
    )
    .map(|i| i.intersecting)
    .unwrap_or(true)
}

fn scale(a: &[Vector; 3], b: &[Vector; 3]) -> f64 {
    a.iter()
        .chain(b)
        .map(|p| p.abs().max_element())
        .fold(1.0, f64::max)
}

/// All strictly on one side (no zero, all the same sign).
fn same_side(d: &[f64; 3]) -> bool {
    (d[0] > 0.0 && d[1] > 0.0 && d[2] > 0.0) || (d[0] < 0.0 && d[1] < 0.0 && d[2] < 0.0)
}

/// The interval the triangle `t` covers on the intersection line, projected on coordinate
/// `axis`, from its vertices' signed distances `d` to the other plane: the points where its
/// edges cross that plane and its vertices on it.
fn interval(t: &[Vector; 3], d: &[f64; 3], axis: usize) -> (f64, f64) {
    let p = t.map(|v| v[axis]);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut take = |x: f64| {
        lo = lo.min(x);
        hi = hi.max(x);
    };
    for k in 0..3 {
        let l = (k + 1) % 3;
        if d[k] == 0.0 {
            take(p[k]);
        }
        if (d[k] > 0.0 && d[l] < 0.0) || (d[k] < 0.0 && d[l] > 0.0) {
            take(p[k] + (p[l] - p[k]) * d[k] / (d[k] - d[l]));
        }
    }
    (lo, hi)
}

/// Coplanar triangles: projected on the plane's dominant axes, an edge pair crosses or one
/// triangle holds a vertex of the other.
fn coplanar(a: &[Vector; 3], b: &[Vector; 3], n: Vector) -> bool {
    let drop = n.abs().max_position();
    let (u, v) = match drop {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let a2 = a.map(|p| [p[u], p[v]]);
    let b2 = b.map(|p| [p[u], p[v]]);
    for i in 0..3 {
        for j in 0..3 {
            if segments_cross(a2[i], a2[(i + 1) % 3], b2[j], b2[(j + 1) % 3]) {
                return true;
            }
        }
    }
    inside(a2[0], &b2) || inside(b2[0], &a2)
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn segments_cross(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let (d1, d2) = (orient(r, s, p), orient(r, s, q));
    let (d3, d4) = (orient(p, q, r), orient(p, q, s));
    if d1 * d2 > 0.0 || d3 * d4 > 0.0 {
        return false;
    }
    if d1 == 0.0 && d2 == 0.0 {
        // Collinear: overlapping extents.
        let ov = |k: usize| p[k].min(q[k]) <= r[k].max(s[k]) && r[k].min(s[k]) <= p[k].max(q[k]);
        return ov(0) && ov(1);
    }
    true
}

fn inside(p: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    let d = [0, 1, 2].map(|i| orient(t[i], t[(i + 1) % 3], p));
    (d[0] >= 0.0 && d[1] >= 0.0 && d[2] >= 0.0) || (d[0] <= 0.0 && d[1] <= 0.0 && d[2] <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Pose;
    use parry3d_f64::query;
    use parry3d_f64::shape::Triangle;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Same verdict as parry's GJK on random pairs, many of them near-touching, and on
    /// coplanar and shared-vertex cases.
    #[test]
    fn agrees_with_gjk() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut v = |s: f64| Vector::new(rng.random(), rng.random(), rng.random()) * s;
        let (mut hits, mut disagree) = (0, 0);
        let n = 20000;
        for k in 0..n {
            let a = [v(1.0), v(1.0), v(1.0)];
            let off = v(1.0) * 0.8;
            let b = [v(1.0) + off, v(1.0) + off, v(1.0) + off];
            let ours = intersect(&a, &b);
            let gjk = query::intersection_test(
                &Pose::IDENTITY,
                &Triangle::new(a[0], a[1], a[2]),
                &Pose::IDENTITY,
                &Triangle::new(b[0], b[1], b[2]),
            )
            .unwrap()
            .intersecting;
            hits += gjk as usize;
            if ours != gjk {
                disagree += 1;
                // Only grazing contacts may differ (GJK's own tolerance).
                let d = query::distance(
                    &Pose::IDENTITY,
                    &Triangle::new(a[0], a[1], a[2]),
                    &Pose::IDENTITY,
                    &Triangle::new(b[0], b[1], b[2]),
                )
                .unwrap()
                .distance;
                assert!(d < 1e-6, "pair {k}: ours {ours}, gjk {gjk}, distance {d}");
            }
        }
        assert!(hits > n / 50 && hits < n * 9 / 10, "{hits} hits");
        assert!(disagree * 1000 < n, "{disagree} disagreements");
        // Coplanar: overlapping, apart, sharing a vertex.
        let t = |p: [[f64; 2]; 3]| p.map(|q| Vector::new(q[0], q[1], 0.0));
        let a = t([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(intersect(&a, &t([[0.2, 0.2], [2.0, 0.2], [0.2, 2.0]])));
        assert!(!intersect(&a, &t([[2.0, 2.0], [3.0, 2.0], [2.0, 3.0]])));
        assert!(intersect(&a, &t([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]])));
        // One crossing the other's interior, and one whose edge passes just beside it.
        let up = [
            Vector::new(0.2, 0.2, -1.0),
            Vector::new(0.2, 0.2, 1.0),
            Vector::new(0.3, 0.25, 0.0),
        ];
        assert!(intersect(&a, &up));
        let beside = up.map(|p| p + Vector::new(2.0, 0.0, 0.0));
        assert!(!intersect(&a, &beside));
        // A vertex on the other's plane, the other two on either side: the crossing runs from
        // that vertex to the opposite edge.
        let tilted = [
            Vector::new(0.1, 0.1, 0.0),
            Vector::new(5.0, 5.0, 1.0),
            Vector::new(5.0, 5.0, -1.0),
        ];
        assert!(intersect(&a, &tilted));
        // Degenerate (a segment) above the plane of a: no contact, though its shadow falls on a.
        let sliver = [
            Vector::new(0.1, 0.1, 1.0),
            Vector::new(0.2, 0.2, 1.0),
            Vector::new(0.3, 0.3, 1.0),
        ];
        assert!(!intersect(&a, &sliver) && !intersect(&sliver, &a));
    }
}
