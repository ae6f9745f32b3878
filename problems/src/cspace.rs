//! Configuration spaces: the layout of a configuration vector, sampling, distance and
//! interpolation.
//!
//! A configuration is a flat `Vec<f64>`: the base translation (2 or 3 coordinates), then the base
//! rotation (none; `theta` for SO(2); `qx qy qz qw` for SO(3)), then one angle per revolute joint.

use rand::{Rng, RngExt};
use std::f64::consts::PI;

/// Rotation of the robot's base.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rotation {
    /// Translation only.
    None,
    /// Planar rotation about z, one angle in `[-pi, pi)`.
    So2,
    /// Spatial rotation, a unit quaternion `qx qy qz qw`.
    So3,
}

/// Which metric [`CSpace::distance`] computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metric {
    /// Weight of the squared translational distance.
    pub translation_weight: f64,
    /// Weight of the squared rotational distance (base rotation and joints, radians).
    pub rotation_weight: f64,
    /// `true` for the plain Euclidean metric (both weights 1).
    pub plain: bool,
}

impl Metric {
    /// The seed's scaled Euclidean metric, 50 % translation and 50 % rotation.
    pub const SCALED_DEFAULT: Metric = Metric {
        translation_weight: 0.5,
        rotation_weight: 0.5,
        plain: false,
    };
    /// Plain Euclidean distance over translation and angles.
    pub const EUCLIDEAN: Metric = Metric {
        translation_weight: 1.0,
        rotation_weight: 1.0,
        plain: true,
    };

    /// The metric a log names, with its weights.
    pub fn from_log(name: &str, translation_weight: f64, rotation_weight: f64) -> Metric {
        Metric {
            translation_weight,
            rotation_weight,
            plain: name == "euclidean",
        }
    }

    /// Name as written in logs.
    pub fn name(&self) -> &'static str {
        if self.plain {
            "euclidean"
        } else {
            "scaled-euclidean"
        }
    }
}

/// A configuration space.
#[derive(Debug, Clone)]
pub struct CSpace {
    /// `[low, high]` of each base translation coordinate (2 or 3 of them).
    pub translation: Vec<[f64; 2]>,
    /// Base rotation.
    pub rotation: Rotation,
    /// `[low, high]` of each revolute joint angle.
    pub joints: Vec<[f64; 2]>,
    /// Distance metric.
    pub metric: Metric,
    /// Largest distance from the base origin to any robot point, for motion extents.
    pub robot_radius: f64,
}

impl CSpace {
    /// The diagonal of the translation bounds: the scale of step sizes, resolutions and radii
    /// given as fractions of the workspace.
    pub fn translation_diagonal(&self) -> f64 {
        self.translation
            .iter()
            .map(|[lo, hi]| (hi - lo).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// The C-space a log describes: its coordinate names and bounds (as [`CSpace::coord_names`]
    /// and [`CSpace::coord_bounds`] write them) and its metric. The robot is unknown there, so
    /// `robot_radius` is 0: enough for distances, not for motion extents.
    pub fn from_layout(
        names: &[String],
        bounds: &[[f64; 2]],
        metric: Metric,
    ) -> Result<CSpace, String> {
        if names.len() != bounds.len() {
            return Err(format!(
                "{} coordinate names but {} bounds",
                names.len(),
                bounds.len()
            ));
        }
        let t = names
            .iter()
            .zip(["x", "y", "z"])
            .take_while(|(n, e)| n.as_str() == *e)
            .count();
        if t < 2 {
            return Err(format!(
                "coordinates must start with x, y: {}",
                names.join(", ")
            ));
        }
        let rest: Vec<&str> = names[t..].iter().map(String::as_str).collect();
        let (rotation, r) = match rest.as_slice() {
            ["theta", ..] => (Rotation::So2, 1),
            ["qx", "qy", "qz", "qw", ..] => (Rotation::So3, 4),
            _ => (Rotation::None, 0),
        };
        for (i, n) in rest[r..].iter().enumerate() {
            if *n != format!("j{}", i + 1) {
                return Err(format!(
                    "coordinate '{n}' is not a joint name (j1, j2, ...)"
                ));
            }
        }
        Ok(CSpace {
            translation: bounds[..t].to_vec(),
            rotation,
            joints: bounds[t + r..].to_vec(),
            metric,
            robot_radius: 0.0,
        })
    }

    /// Number of coordinates of a configuration vector.
    pub fn coords(&self) -> usize {
        self.translation.len() + self.rotation_coords() + self.joints.len()
    }

    fn rotation_coords(&self) -> usize {
        match self.rotation {
            Rotation::None => 0,
            Rotation::So2 => 1,
            Rotation::So3 => 4,
        }
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        let rot = match self.rotation {
            Rotation::None => 0,
            Rotation::So2 => 1,
            Rotation::So3 => 3,
        };
        self.translation.len() + rot + self.joints.len()
    }

    /// Name of each coordinate.
    pub fn coord_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["x", "y", "z"][..self.translation.len()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        match self.rotation {
            Rotation::None => {}
            Rotation::So2 => names.push("theta".into()),
            Rotation::So3 => names.extend(["qx", "qy", "qz", "qw"].map(String::from)),
        }
        names.extend((1..=self.joints.len()).map(|i| format!("j{i}")));
        names
    }

    /// `[low, high]` of each coordinate.
    pub fn coord_bounds(&self) -> Vec<[f64; 2]> {
        let mut b = self.translation.clone();
        match self.rotation {
            Rotation::None => {}
            Rotation::So2 => b.push([-PI, PI]),
            Rotation::So3 => b.extend([[-1.0, 1.0]; 4]),
        }
        b.extend(self.joints.iter().copied());
        b
    }

    /// Distance weight of each coordinate.
    pub fn coord_weights(&self) -> Vec<f64> {
        let t = self.translation.len();
        (0..self.coords())
            .map(|i| {
                if i < t {
                    self.metric.translation_weight
                } else {
                    self.metric.rotation_weight
                }
            })
            .collect()
    }

    /// Index of the first rotation coordinate.
    fn rot_start(&self) -> usize {
        self.translation.len()
    }

    fn joint_start(&self) -> usize {
        self.rot_start() + self.rotation_coords()
    }

    /// A configuration drawn uniformly (Shoemake's method for SO(3)).
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        let mut q = Vec::with_capacity(self.coords());
        for [lo, hi] in &self.translation {
            q.push(uniform(rng, *lo, *hi));
        }
        match self.rotation {
            Rotation::None => {}
            Rotation::So2 => q.push(uniform(rng, -PI, PI)),
            Rotation::So3 => q.extend(random_quaternion(rng)),
        }
        for [lo, hi] in &self.joints {
            q.push(uniform(rng, *lo, *hi));
        }
        q
    }

    /// Whether every coordinate is finite and within its bounds (a quaternion must be unit).
    pub fn in_bounds(&self, q: &[f64]) -> bool {
        let t = self.translation.len();
        let j = self.joint_start();
        if q.len() != j + self.joints.len() {
            return false;
        }
        // One pass per block; a NaN fails the comparisons, so only infinities need is_finite.
        let within = |bounds: &[[f64; 2]], v: &[f64]| {
            bounds
                .iter()
                .zip(v)
                .all(|([lo, hi], v)| *lo <= *v && *v <= *hi && v.is_finite())
        };
        if !within(&self.translation, &q[..t]) || !within(&self.joints, &q[j..]) {
            return false;
        }
        match self.rotation {
            Rotation::None => true,
            Rotation::So2 => q[t].is_finite(),
            Rotation::So3 => {
                let n: f64 = q[t..j].iter().map(|v| v * v).sum();
                // Written so that a NaN norm is out of bounds too.
                (n - 1.0).abs() <= 1e-6
            }
        }
    }

    /// Distance between two configurations in the space's metric.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.distance_from(self.weighted_translation_sq(a, b), a, b)
    }

    /// The distance, given its weighted translational term `wt`
    /// ([`CSpace::weighted_translation_sq`]), for callers that looked at that term first.
    pub fn distance_from(&self, wt: f64, a: &[f64], b: &[f64]) -> f64 {
        (wt + self.metric.rotation_weight * self.rotation_sq(a, b)).sqrt()
    }

    /// Whether `distance(a, b) <= r`, with exactly that answer, but without the rotational part
    /// (an `acos` in SO(3)) when the translation alone is already clearly too far: range
    /// queries reject most candidates that way.
    pub fn within(&self, a: &[f64], b: &[f64], r: f64) -> bool {
        let wt = self.weighted_translation_sq(a, b);
        // The full sum only adds non-negative terms, so it is at least the translational one;
        // the margin covers the rounding of r * r.
        if wt > r * r * (1.0 + 1e-12) {
            return false;
        }
        self.distance_from(wt, a, b) <= r
    }

    /// The weighted translational term of the squared distance; its square root is a lower
    /// bound of `distance(a, b)`, also in floating point (the full sum only adds non-negative
    /// terms).
    pub fn weighted_translation_sq(&self, a: &[f64], b: &[f64]) -> f64 {
        let t = self.translation.len();
        let dt: f64 = (0..t).map(|i| (a[i] - b[i]).powi(2)).sum();
        self.metric.translation_weight * dt
    }

    /// The rotational and joint term of the squared distance, unweighted.
    fn rotation_sq(&self, a: &[f64], b: &[f64]) -> f64 {
        let t = self.translation.len();
        let mut dr = match self.rotation {
            Rotation::None => 0.0,
            Rotation::So2 => angle_diff(a[t], b[t]).powi(2),
            Rotation::So3 => quat_angle(&a[t..t + 4], &b[t..t + 4]).powi(2),
        };
        let j = self.joint_start();
        dr += (j..a.len()).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>();
        dr
    }

    /// Upper bound of how far any robot point moves along the straight motion from `a` to `b`
    /// (translation plus robot radius times the summed rotation angles).
    pub fn motion_extent(&self, a: &[f64], b: &[f64]) -> f64 {
        let t = self.translation.len();
        let dt: f64 = (0..t).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
        let mut angle = match self.rotation {
            Rotation::None => 0.0,
            Rotation::So2 => angle_diff(a[t], b[t]).abs(),
            Rotation::So3 => quat_angle(&a[t..t + 4], &b[t..t + 4]),
        };
        let j = self.joint_start();
        angle += (j..a.len()).map(|i| (a[i] - b[i]).abs()).sum::<f64>();
        dt + self.robot_radius * angle
    }

    /// Writes into `out` the configuration a fraction `s` of the way from `a` to `b`
    /// (shortest arc for SO(2), slerp for SO(3)).
    pub fn interpolate(&self, a: &[f64], b: &[f64], s: f64, out: &mut Vec<f64>) {
        out.clear();
        let t = self.translation.len();
        out.extend((0..t).map(|i| a[i] + s * (b[i] - a[i])));
        match self.rotation {
            Rotation::None => {}
            Rotation::So2 => out.push(wrap_angle(a[t] + s * angle_diff(b[t], a[t]))),
            Rotation::So3 => out.extend(slerp(&a[t..t + 4], &b[t..t + 4], s)),
        }
        let j = self.joint_start();
        out.extend((j..a.len()).map(|i| a[i] + s * (b[i] - a[i])));
    }

    /// The straight motion from `a` to `b`, set up once so that each point along it costs no
    /// inverse trigonometry (same values as [`CSpace::interpolate`], bit for bit).
    pub fn interpolator<'a>(&self, a: &'a [f64], b: &'a [f64]) -> Interpolator<'a> {
        let t = self.translation.len();
        let quat =
            (self.rotation == Rotation::So3).then(|| SlerpSetup::new(&a[t..t + 4], &b[t..t + 4]));
        Interpolator {
            a,
            b,
            t,
            rotation: self.rotation,
            joints: self.joint_start(),
            quat,
        }
    }

    /// Brings a configuration back into canonical form: angles wrapped, quaternion normalised,
    /// translations and joints clamped to their bounds.
    pub fn normalize(&self, q: &mut [f64]) {
        let t = self.translation.len();
        for (i, [lo, hi]) in self.translation.iter().enumerate() {
            q[i] = q[i].clamp(*lo, *hi);
        }
        match self.rotation {
            Rotation::None => {}
            Rotation::So2 => q[t] = wrap_angle(q[t]),
            Rotation::So3 => {
                let n = q[t..t + 4].iter().map(|v| v * v).sum::<f64>().sqrt();
                if n > 1e-12 {
                    q[t..t + 4].iter_mut().for_each(|v| *v /= n);
                } else {
                    q[t..t + 4].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
                }
            }
        }
        let j = self.joint_start();
        for (k, [lo, hi]) in self.joints.iter().enumerate() {
            q[j + k] = q[j + k].clamp(*lo, *hi);
        }
    }

    /// A configuration at distance about `d` from `q` in a uniformly random direction
    /// (the direction is drawn in coordinate space and scaled in the metric).
    pub fn random_near(&self, q: &[f64], d: f64, rng: &mut impl Rng) -> Vec<f64> {
        let dir = self.random_direction(rng);
        self.step_along(q, &dir, d)
    }

    /// A random tangent direction: a displacement per coordinate with unit metric length
    /// (for SO(3) the displacement is applied through a rotation vector).
    pub fn random_direction(&self, rng: &mut impl Rng) -> Vec<f64> {
        let n = self.dof();
        let mut v: Vec<f64> = (0..n).map(|_| gaussian(rng)).collect();
        let t = self.translation.len();
        let wt = self.metric.translation_weight.sqrt();
        let wr = self.metric.rotation_weight.sqrt();
        let norm = v
            .iter()
            .enumerate()
            .map(|(i, x)| (x * if i < t { wt } else { wr }).powi(2))
            .sum::<f64>()
            .sqrt()
            .max(1e-12);
        v.iter_mut().for_each(|x| *x /= norm);
        v
    }

    /// Moves `q` by `d` times the tangent direction `dir` (length [`CSpace::dof`]) and normalises.
    pub fn step_along(&self, q: &[f64], dir: &[f64], d: f64) -> Vec<f64> {
        let t = self.translation.len();
        let mut out = q.to_vec();
        for i in 0..t {
            out[i] += d * dir[i];
        }
        let (rot_dofs, rs) = match self.rotation {
            Rotation::None => (0, t),
            Rotation::So2 => {
                out[t] += d * dir[t];
                (1, t + 1)
            }
            Rotation::So3 => {
                let w = [d * dir[t], d * dir[t + 1], d * dir[t + 2]];
                let r = quat_from_rotvec(w);
                let cur = [q[t], q[t + 1], q[t + 2], q[t + 3]];
                out[t..t + 4].copy_from_slice(&quat_mul(r, cur));
                (3, t + 4)
            }
        };
        for (k, i) in (rs..out.len()).enumerate() {
            out[i] += d * dir[t + rot_dofs + k];
        }
        self.normalize(&mut out);
        out
    }
}

fn uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}

/// A standard normal draw (Box-Muller), so no extra distribution crate is needed.
pub fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Wraps an angle into `[-pi, pi)`.
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w >= PI {
        -PI
    } else {
        w
    }
}

/// Signed shortest difference `a - b` of two angles.
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b)
}

/// Angle of the rotation between two unit quaternions, in `[0, pi]`.
pub fn quat_angle(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    // atan2 of chord lengths stays accurate near 0, where acos(dot) loses half the digits.
    let (mut diff, mut sum) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        diff += (x - s * y).powi(2);
        sum += (x + s * y).powi(2);
    }
    4.0 * diff.sqrt().atan2(sum.sqrt())
}

fn random_quaternion(rng: &mut impl Rng) -> [f64; 4] {
    let u1: f64 = rng.random();
    let u2: f64 = rng.random::<f64>() * 2.0 * PI;
    let u3: f64 = rng.random::<f64>() * 2.0 * PI;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    [a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos()]
}

/// A straight C-space motion ready to be sampled (see [`CSpace::interpolator`]).
#[derive(Debug, Clone)]
pub struct Interpolator<'a> {
    a: &'a [f64],
    b: &'a [f64],
    t: usize,
    rotation: Rotation,
    joints: usize,
    quat: Option<SlerpSetup>,
}

impl Interpolator<'_> {
    /// Writes into `out` the configuration a fraction `s` of the way.
    pub fn at(&self, s: f64, out: &mut Vec<f64>) {
        let (a, b, t) = (self.a, self.b, self.t);
        out.clear();
        out.extend((0..t).map(|i| a[i] + s * (b[i] - a[i])));
        match (self.rotation, &self.quat) {
            (Rotation::So2, _) => out.push(wrap_angle(a[t] + s * angle_diff(b[t], a[t]))),
            (Rotation::So3, Some(q)) => out.extend(q.at(&a[t..t + 4], s)),
            _ => {}
        }
        out.extend((self.joints..a.len()).map(|i| a[i] + s * (b[i] - a[i])));
    }
}

/// Slerp between two quaternions with the angle worked out once.
#[derive(Debug, Clone)]
struct SlerpSetup {
    b: [f64; 4],
    /// (theta, sin theta), or none when the two are so close that slerp is a lerp.
    angle: Option<(f64, f64)>,
}

impl SlerpSetup {
    fn new(a: &[f64], b: &[f64]) -> Self {
        let mut dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let mut b = [b[0], b[1], b[2], b[3]];
        if dot < 0.0 {
            dot = -dot;
            b.iter_mut().for_each(|v| *v = -*v);
        }
        let angle = (dot <= 0.9995).then(|| {
            let th = dot.acos();
            (th, th.sin())
        });
        SlerpSetup { b, angle }
    }

    fn at(&self, a: &[f64], s: f64) -> [f64; 4] {
        let (wa, wb) = match self.angle {
            None => (1.0 - s, s),
            Some((th, sin)) => (((1.0 - s) * th).sin() / sin, (s * th).sin() / sin),
        };
        let mut q = [0.0; 4];
        for i in 0..4 {
            q[i] = wa * a[i] + wb * self.b[i];
        }
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        q.map(|v| v / n)
    }
}

fn slerp(a: &[f64], b: &[f64], s: f64) -> [f64; 4] {
    SlerpSetup::new(a, b).at(a, s)
}

fn quat_from_rotvec(w: [f64; 3]) -> [f64; 4] {
    let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if th < 1e-12 {
        return [0.0, 0.0, 0.0, 1.0];
    }
    let s = (th / 2.0).sin() / th;
    [w[0] * s, w[1] * s, w[2] * s, (th / 2.0).cos()]
}

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

#[cfg(test)]
mod tests;
