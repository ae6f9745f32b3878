//! Robot poses at the points k/n of a straight rigid-body motion, by index: the rotation part
//! comes from a table of sines filled by recurrence once per motion, so a step costs a few
//! multiplications instead of the two sines of a slerp (SO(3)) or the sine and cosine of an
//! angle (SO(2)), and no configuration vector is built. Values agree with
//! [`crate::cspace::CSpace::interpolate`] followed by the pose of that configuration to ~1e-12
//! (tested); the recurrence's rounding grows with n, far below any collision margin.

use crate::cspace::{angle_diff, CSpace, Rotation};
use parry3d_f64::math::{Pose, Rotation as Rot3, Vector};

/// How the rotation moves along the motion.
enum Turn {
    /// No rotational DOF.
    Fixed,
    /// SO(2): cos and sin of half the angle at each step (the quaternion about z).
    Planar(Vec<(f64, f64)>),
    /// SO(3): slerp weights from sin(k theta / n); `None` when the two rotations are so close
    /// that slerp is a lerp.
    Spatial {
        a: [f64; 4],
        b: [f64; 4],
        sines: Option<(Vec<f64>, f64)>,
    },
}

/// The poses of a rigid robot along a straight motion cut into `n` segments.
pub struct RigidSteps<'a> {
    a: &'a [f64],
    b: &'a [f64],
    t: usize,
    n: usize,
    turn: Turn,
}

/// Fills `out[k] = sin(k * d)` for k = 0..=n by the three-term recurrence.
fn sine_table(d: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n + 1);
    out.push(0.0);
    if n == 0 {
        return out;
    }
    let (s1, c1) = d.sin_cos();
    out.push(s1);
    let two_c = 2.0 * c1;
    for k in 2..=n {
        let next = two_c * out[k - 1] - out[k - 2];
        out.push(next);
    }
    out
}

impl<'a> RigidSteps<'a> {
    /// Sets up the motion from `a` to `b` in `cs`; `n` >= 1.
    pub fn new(cs: &CSpace, a: &'a [f64], b: &'a [f64], n: usize) -> Self {
        let t = cs.translation.len();
        let n = n.max(1);
        let turn = match cs.rotation {
            Rotation::None => Turn::Fixed,
            Rotation::So2 => {
                // Half angles: the quaternion of a rotation by phi about z is (0, 0, sin, cos)(phi/2).
                let start = a[t] / 2.0;
                let step = angle_diff(b[t], a[t]) / (2.0 * n as f64);
                let (s0, c0) = start.sin_cos();
                let (sd, cd) = step.sin_cos();
                let mut v = Vec::with_capacity(n + 1);
                let (mut c, mut s) = (c0, s0);
                for _ in 0..=n {
                    v.push((c, s));
                    (c, s) = (c * cd - s * sd, s * cd + c * sd);
                }
                Turn::Planar(v)
            }
            Rotation::So3 => {
                let qa = [a[t], a[t + 1], a[t + 2], a[t + 3]];
                let mut qb = [b[t], b[t + 1], b[t + 2], b[t + 3]];
                let mut dot: f64 = qa.iter().zip(&qb).map(|(x, y)| x * y).sum();
                if dot < 0.0 {
                    dot = -dot;
                    qb.iter_mut().for_each(|v| *v = -*v);
                }
                let sines = (dot <= 0.9995).then(|| {
                    let th = dot.acos();
                    (sine_table(th / n as f64, n), th.sin())
                });
                Turn::Spatial {
                    a: qa,
                    b: qb,
                    sines,
                }
            }
        };
        RigidSteps { a, b, t, n, turn }
    }

    /// The pose at point `k / n` (0 <= k <= n).
    pub fn pose(&self, k: usize) -> Pose {
        let (a, b, t) = (self.a, self.b, self.t);
        let s = k as f64 / self.n as f64;
        let p = |i: usize| a[i] + s * (b[i] - a[i]);
        let tr = Vector::new(p(0), p(1), if t > 2 { p(2) } else { 0.0 });
        let rot = match &self.turn {
            Turn::Fixed => Rot3::IDENTITY,
            Turn::Planar(v) => {
                let (c, s) = v[k];
                Rot3::from_xyzw(0.0, 0.0, s, c)
            }
            Turn::Spatial { a, b, sines } => {
                let (wa, wb) = match sines {
                    None => (1.0 - s, s),
                    Some((sin, sin_th)) => (sin[self.n - k] / sin_th, sin[k] / sin_th),
                };
                let q = [0, 1, 2, 3].map(|i| wa * a[i] + wb * b[i]);
                Rot3::from_xyzw(q[0], q[1], q[2], q[3]).normalize()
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
                    let steps = RigidSteps::new(&p.cspace, &a, &b, n);
                    for k in [0, 1, n / 3, n / 2, n - 1, n] {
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
