//! Robot poses at the points k/n of a straight rigid-body motion, by index, without building a
//! configuration vector. The rotation at step k needs cos and sin of k times one angle (half
//! the SO(2) turn per step, or the SO(3) slerp angle per step): a motion that is blocked after a
//! few checks computes them with one `sin_cos` a step, and once a motion has asked for a
//! sixteenth of its steps they come from a table filled by recurrence (a few multiplications a
//! step). Paying for the table only when it has nearly paid for itself keeps both the short
//! blocked motions and the long free ones cheap. Values agree with
//! [`crate::cspace::CSpace::interpolate`] followed by the pose of that configuration to ~1e-12
//! (tested); the recurrence's rounding grows with n, far below any collision margin.

use crate::cspace::{angle_diff, CSpace, Rotation};
use crate::trig::sin_cos;
use parry3d_f64::math::{Pose, Rotation as Rot3, Vector};

/// A `sin_cos` costs about as many instructions as eleven (libm) to sixteen (glibc) table
/// entries filled by recurrence; the larger figure favours the many short blocked motions.
const TABLE_AFTER: usize = 16;

/// cos and sin of `k * d` for k in 0..=n: one `sin_cos` at a time until a sixteenth of the
/// steps have been asked for, then from a table filled by recurrence (ski rental: never more
/// than twice the cheaper of the two).
struct Phasor {
    d: f64,
    n: usize,
    asked: usize,
    table: Vec<(f64, f64)>,
}

impl Phasor {
    fn new(d: f64, n: usize) -> Self {
        Phasor {
            d,
            n,
            asked: 0,
            table: Vec::new(),
        }
    }

    #[inline(always)]
    fn at(&mut self, k: usize) -> (f64, f64) {
        if self.table.is_empty() {
            self.asked += 1;
            if self.asked * TABLE_AFTER < self.n {
                let (s, c) = sin_cos(k as f64 * self.d);
                return (c, s);
            }
            self.fill();
        }
        self.table[k]
    }

    fn fill(&mut self) {
        let (sd, cd) = sin_cos(self.d);
        self.table.reserve_exact(self.n + 1);
        let (mut c, mut s) = (1.0, 0.0);
        for _ in 0..=self.n {
            self.table.push((c, s));
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
    }
}

/// How the rotation moves along the motion.
enum Turn {
    /// No rotational DOF.
    Fixed,
    /// SO(2): the quaternion about z at step k is (0, 0, sin, cos) of `start + k * step`
    /// (half angles), from the start's (cos, sin) turned by the phasor's.
    Planar { c0: f64, s0: f64, steps: Phasor },
    /// SO(3): slerp weights sin((n - k) d) / sin(n d) = cos(k d) - cot(n d) sin(k d) and
    /// sin(k d) / sin(n d); `None` when the two rotations are so close that slerp is a lerp.
    Spatial {
        a: [f64; 4],
        b: [f64; 4],
        /// Phasor of d, cot(n d), 1 / sin(n d).
        slerp: Option<(Phasor, f64, f64)>,
    },
}

/// The poses of a rigid robot along a straight motion cut into `n` segments.
pub struct RigidSteps {
    /// Start translation (z = 0 in the plane).
    origin: [f64; 3],
    /// Translation from start to goal.
    delta: [f64; 3],
    inv_n: f64,
    turn: Turn,
}

impl RigidSteps {
    /// Sets up the motion from `a` to `b` in `cs`; `n` >= 1.
    pub fn new(cs: &CSpace, a: &[f64], b: &[f64], n: usize) -> Self {
        let t = cs.translation.len();
        let n = n.max(1);
        let turn = match cs.rotation {
            Rotation::None => Turn::Fixed,
            Rotation::So2 => {
                let (s0, c0) = sin_cos(a[t] / 2.0);
                let step = angle_diff(b[t], a[t]) / (2.0 * n as f64);
                Turn::Planar {
                    c0,
                    s0,
                    steps: Phasor::new(step, n),
                }
            }
            Rotation::So3 => {
                let qa = [a[t], a[t + 1], a[t + 2], a[t + 3]];
                let mut qb = [b[t], b[t + 1], b[t + 2], b[t + 3]];
                let mut dot: f64 = qa.iter().zip(&qb).map(|(x, y)| x * y).sum();
                if dot < 0.0 {
                    dot = -dot;
                    qb.iter_mut().for_each(|v| *v = -*v);
                }
                let slerp = (dot <= 0.9995).then(|| {
                    let th = dot.acos();
                    let (sin_th, cos_th) = sin_cos(th);
                    (Phasor::new(th / n as f64, n), cos_th / sin_th, 1.0 / sin_th)
                });
                Turn::Spatial {
                    a: qa,
                    b: qb,
                    slerp,
                }
            }
        };
        let mut origin = [0.0; 3];
        let mut delta = [0.0; 3];
        for i in 0..t.min(3) {
            origin[i] = a[i];
            delta[i] = b[i] - a[i];
        }
        RigidSteps {
            origin,
            delta,
            inv_n: 1.0 / n as f64,
            turn,
        }
    }

    /// The pose at point `k / n` (0 <= k <= n).
    pub fn pose(&mut self, k: usize) -> Pose {
        let s = k as f64 * self.inv_n;
        let [o, d] = [self.origin, self.delta];
        let tr = Vector::new(o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2]);
        let rot = match &mut self.turn {
            Turn::Fixed => Rot3::IDENTITY,
            Turn::Planar { c0, s0, steps } => {
                let (ck, sk) = steps.at(k);
                let (c, s) = (*c0 * ck - *s0 * sk, *s0 * ck + *c0 * sk);
                Rot3::from_xyzw(0.0, 0.0, s, c)
            }
            Turn::Spatial { a, b, slerp } => {
                let (wa, wb) = match slerp {
                    None => (1.0 - s, s),
                    Some((ph, cot_th, inv_sin_th)) => {
                        let (ck, sk) = ph.at(k);
                        (ck - *cot_th * sk, sk * *inv_sin_th)
                    }
                };
                let r = Rot3::from_xyzw(
                    wa * a[0] + wb * b[0],
                    wa * a[1] + wb * b[1],
                    wa * a[2] + wb * b[2],
                    wa * a[3] + wb * b[3],
                );
                // Slerp of unit quaternions is unit up to rounding; the near-lerp is not.
                if slerp.is_some() {
                    r
                } else {
                    r.normalize()
                }
            }
        };
        Pose::from_parts(tr, rot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Problem;

    fn close(p: &Pose, q: &Pose) -> bool {
        (p.translation - q.translation).length() < 1e-12
            && (p.rotation.dot(q.rotation).abs() - 1.0).abs() < 1e-12
    }

    #[test]
    fn poses_match_interpolate_then_place() {
        for name in ["planar-box", "rigid-walls", "rigid-windows", "rigid-maze"] {
            let p = Problem::open(name).unwrap();
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(7);
            for _ in 0..50 {
                let a = p.cspace.sample(&mut rng);
                let b = p.cspace.sample(&mut rng);
                for n in [1, 2, 7, 100, 1000] {
                    let mut steps = RigidSteps::new(&p.cspace, &a, &b, n);
                    // Every step: the first sixteenth by `sin_cos`, the rest from the table.
                    for k in (0..=n).rev() {
                        let mut q = Vec::new();
                        p.cspace.interpolate(&a, &b, k as f64 / n as f64, &mut q);
                        let want = p.rigid_pose(&q);
                        assert!(close(&steps.pose(k), &want), "{name} n={n} k={k}");
                    }
                }
            }
        }
    }
}
