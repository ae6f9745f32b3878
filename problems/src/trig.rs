//! Sines and cosines of the angles that place a robot: every collision check of an SO(2)
//! body or a chain's revolute joint needs one. glibc's `sincos` (what `f64::sin_cos` calls)
//! spends ~125 instructions on a half angle in [-pi/2, pi/2]; the `libm` crate's (FreeBSD
//! msun, also < 1 ulp) ~90, as it goes straight to its polynomials when |x| <= pi/4 and needs
//! one cheap reduction step up to 5pi/4 (callgrind, 100 000 such angles). It is also the same
//! code on every platform, so poses do not depend on the system's C library.

use parry3d_f64::math::{Rotation, Vector};

/// (sin x, cos x).
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The rotation by `angle` about the unit vector `axis`.
#[inline]
pub(crate) fn axis_angle(axis: Vector, angle: f64) -> Rotation {
    let (s, c) = sin_cos(0.5 * angle);
    Rotation::from_xyzw(axis.x * s, axis.y * s, axis.z * s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_std_to_an_ulp_or_two() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            // Joint-sized angles densely, then a few large and tiny ones.
            let x = i as f64 * 1e-4 * std::f64::consts::PI;
            for x in [x, x * 1e3, x * 1e-9] {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
        }
        assert!(worst <= 2.0 * f64::EPSILON, "worst difference {worst:e}");
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn axis_angle_matches_glam() {
        for (axis, a) in [(Vector::Z, 1.3), (Vector::X, -2.9), (Vector::Y, 3.1)] {
            let ours = axis_angle(axis, a);
            let theirs = Rotation::from_axis_angle(axis, a);
            assert!((ours.dot(theirs) - 1.0).abs() < 1e-15, "{axis:?} {a}");
        }
    }
}
