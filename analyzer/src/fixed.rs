//! Six-decimal cells written without `core::fmt`'s exact float formatting: the region tables
//! hold millions of such cells, and `{:.6}` (an exact big-number rounding per value) was a
//! tenth of an analysis. The text is the same as `{:.6}`'s for every value: the fast path takes
//! only values whose rounding it can decide for certain, the rest go to `{:.6}` itself.

use std::borrow::Borrow;
use std::fmt::{self, Write as _};

/// `x` as `{:.6}` writes it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Six(pub(crate) f64);

/// Values whose scaled magnitude stays below this are taken by the fast path: `|x| * 1e6`
/// is then below 2^40, so its one rounding error is under 2^-12 and cannot move a fraction
/// from one side of 1/2 to the other unless it lies within [`TIE_MARGIN`] of it.
const FAST_BELOW: f64 = 1e6;

/// How far from a half the scaled fraction must be for the fast path to round it.
const TIE_MARGIN: f64 = 1e-3;

impl Six {
    /// Appends the text to `out`: the fast path pushes the digits itself, without `core::fmt`.
    pub(crate) fn put(self, out: &mut String) {
        let x = self.0;
        let a = x.abs();
        if a.is_nan() || a >= FAST_BELOW {
            // NaN, infinities and large values: the standard formatting.
            let _ = write!(out, "{x:.6}");
            return;
        }
        let y = a * 1e6;
        let whole = y.floor();
        let frac = y - whole;
        if (frac - 0.5).abs() <= TIE_MARGIN {
            let _ = write!(out, "{x:.6}");
            return;
        }
        // Below 2^40: exact as an integer.
        let n = whole as u64 + u64::from(frac > 0.5);
        if x.is_sign_negative() {
            out.push('-');
        }
        let mut digits = itoa::Buffer::new();
        out.push_str(digits.format(n / 1_000_000));
        out.push('.');
        let dec = digits.format(n % 1_000_000);
        out.push_str(&"000000"[dec.len()..]);
        out.push_str(dec);
    }
}

impl fmt::Display for Six {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::with_capacity(24);
        self.put(&mut s);
        f.write_str(&s)
    }
}

/// The items of `0()` as [`Six`], separated by `;` (a list or an optional value: empty when
/// `None`).
pub(crate) struct SixJoined<F>(pub(crate) F);

impl<F, I> fmt::Display for SixJoined<F>
where
    F: Fn() -> I,
    I: IntoIterator,
    I::Item: Borrow<f64>,
{
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, x) in (self.0)().into_iter().enumerate() {
            if i > 0 {
                f.write_char(';')?;
            }
            Six(*x.borrow()).fmt(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Six;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn same(x: f64) {
        assert_eq!(
            Six(x).to_string(),
            format!("{x:.6}"),
            "{x:e} ({:#x})",
            x.to_bits()
        );
    }

    #[test]
    fn six_decimals_are_those_of_the_standard_formatting() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-7,
            -1e-7,
            4e-7,
            5e-7,
            -5e-7,
            6e-7,
            0.0000005,
            0.0078125,
            1.0 / 1024.0,
            0.1234565,
            999_999.999_999_5,
            999_999.999_999_4,
            1e6,
            -1e6,
            1e6 - 1e-7,
            123_456.789,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            same(x);
        }
        // Dyadic values with an exact half in the seventh decimal: the ties.
        for k in 0..4096 {
            same(k as f64 / 128.0);
            same(k as f64 / 2f64.powi(20));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for _ in 0..50_000 {
            // Every magnitude the cells hold, and values just around a rounding half.
            let e = rng.random_range(-12.0..8.0);
            let x = rng.random_range(-1.0..1.0) * 10f64.powf(e);
            same(x);
            let half = (rng.random_range(0..2_000_000_000u64) as f64 + 0.5) / 1e6;
            same(half);
            same(f64::from_bits(half.to_bits() + 1));
            same(f64::from_bits(half.to_bits() - 1));
            same(f64::from_bits(rng.random::<u64>()));
        }
    }
}
