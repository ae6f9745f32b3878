//! Triangle meshes built from parts (tessellated boxes, cylinders, fans, spikes), written as
//! Wavefront OBJ: the project's own tool for the heavy benchmark problems.

use std::fmt::Write as _;
use std::path::Path;

/// A triangle soup with shared vertices per part.
#[derive(Default)]
pub struct Mesh {
    pub v: Vec<[f64; 3]>,
    pub f: Vec<[u32; 3]>,
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

impl Mesh {
    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        self.v.push(p);
        (self.v.len() - 1) as u32
    }

    /// A grid of `nu` x `nv` quads (two triangles each) spanning `origin + s u + t v`, s, t in
    /// [0, 1].
    pub fn grid(&mut self, origin: [f64; 3], u: [f64; 3], v: [f64; 3], nu: usize, nv: usize) {
        let base = self.v.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                let p = add(
                    origin,
                    add(
                        scale(u, i as f64 / nu as f64),
                        scale(v, j as f64 / nv as f64),
                    ),
                );
                self.vertex(p);
            }
        }
        let at = |i: usize, j: usize| base + (j * (nu + 1) + i) as u32;
        for j in 0..nv {
            for i in 0..nu {
                self.f.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                self.f.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }

    /// A closed box from `lo` to `hi`, each face an `n` x `n` grid (`n` scaled down on short
    /// sides so quads stay roughly square).
    pub fn boxed(&mut self, lo: [f64; 3], hi: [f64; 3], cell: f64) {
        let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let n = |k: usize| ((d[k] / cell).round() as usize).max(1);
        let e = |k: usize| {
            let mut a = [0.0; 3];
            a[k] = d[k];
            a
        };
        // Two faces per axis, at lo and at hi.
        for k in 0..3 {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            self.grid(lo, e(b), e(a), n(b), n(a));
            self.grid(add(lo, e(k)), e(a), e(b), n(a), n(b));
        }
    }

    /// A capped cylinder along z from `base`, `segments` around (long thin side triangles for a
    /// tall thin cylinder, fans of slivers for the caps).
    pub fn cylinder(&mut self, base: [f64; 3], radius: f64, height: f64, segments: usize) {
        let ring = |z: f64, m: &mut Mesh| -> u32 {
            let first = m.v.len() as u32;
            for s in 0..segments {
                let a = std::f64::consts::TAU * s as f64 / segments as f64;
                m.vertex(add(base, [radius * a.cos(), radius * a.sin(), z]));
            }
            first
        };
        let (lo, hi) = (ring(0.0, self), ring(height, self));
        let (c0, c1) = (
            self.vertex(base),
            self.vertex(add(base, [0.0, 0.0, height])),
        );
        let n = segments as u32;
        for s in 0..n {
            let t = (s + 1) % n;
            self.f.push([lo + s, lo + t, hi + t]);
            self.f.push([lo + s, hi + t, hi + s]);
            self.f.push([c0, lo + t, lo + s]);
            self.f.push([c1, hi + s, hi + t]);
        }
    }

    /// A cone from a `segments`-gon of `radius` at `base` to the apex `base + axis`: long thin
    /// triangles when the axis is long.
    pub fn spike(&mut self, base: [f64; 3], axis: [f64; 3], radius: f64, segments: usize) {
        let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let w = scale(axis, 1.0 / len);
        // Any two unit vectors orthogonal to w.
        let t = if w[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let u = cross(w, t);
        let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let u = scale(u, 1.0 / un);
        let v = cross(w, u);
        let first = self.v.len() as u32;
        for s in 0..segments {
            let a = std::f64::consts::TAU * s as f64 / segments as f64;
            let off = add(scale(u, radius * a.cos()), scale(v, radius * a.sin()));
            self.vertex(add(base, off));
        }
        let apex = self.vertex(add(base, axis));
        let centre = self.vertex(base);
        let n = segments as u32;
        for s in 0..n {
            let t = (s + 1) % n;
            self.f.push([first + s, first + t, apex]);
            self.f.push([centre, first + t, first + s]);
        }
    }

    /// Wavefront OBJ text.
    pub fn write_obj(&self, path: &Path) -> std::io::Result<()> {
        let mut s = String::with_capacity(40 * (self.v.len() + self.f.len()));
        for p in &self.v {
            let _ = writeln!(s, "v {:.6} {:.6} {:.6}", p[0], p[1], p[2]);
        }
        for t in &self.f {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        std::fs::write(path, s)
    }

    /// Shares of triangles whose longest edge is at least 20 times their shortest height
    /// (slivers).
    pub fn sliver_share(&self) -> f64 {
        let len = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        let slivers = self
            .f
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| self.v[i as usize]);
                let e = [len(a, b), len(b, c), len(c, a)];
                let s = (e[0] + e[1] + e[2]) / 2.0;
                let area = (s * (s - e[0]) * (s - e[1]) * (s - e[2])).max(0.0).sqrt();
                let longest = e[0].max(e[1]).max(e[2]);
                area > 0.0 && longest >= 20.0 * (2.0 * area / longest)
            })
            .count();
        slivers as f64 / self.f.len().max(1) as f64
    }
}
