//! Six-decimal cells written without `core::fmt`'s exact float formatting: the region tables
//! hold millions of such cells, and `{:.6}` (an exact big-number rounding per value) was a
//! tenth of an analysis. The text is the same as `{:.6}`'s for every value: the fast path takes
//! only values whose rounding it can decide for certain, the rest go to `{:.6}` itself.

use std::borrow::Borrow;
use std::fmt;
use std::io::Write as _;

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
    pub(crate) fn put(self, out: &mut Vec<u8>) {
        let x = self.0;
        let a = x.abs();
        if a.is_nan() || a >= FAST_BELOW {
            // NaN, infinities and large values: the standard formatting.
            let _ = write!(out, "{x:.6}");
            return;
        }
        let y = a * 1e6;
        // Truncation is the floor here (0 <= y < 2^40), and `floor` is a library call on the
        // baseline x86-64 target.
        let whole = y as i64;
        let frac = y - whole as f64;
        if (frac - 0.5).abs() <= TIE_MARGIN {
            let _ = write!(out, "{x:.6}");
            return;
        }
        // Below 2^40: exact as an integer.
        let n = whole as u64 + u64::from(frac > 0.5);
        // Laid out in one fixed-size buffer, copied whole and cut to length: a cell is then one
        // 16-byte move, where pushes of a few bytes each are a capacity check and a copy call.
        let mut int = n / 1_000_000;
        let mut dec = (n % 1_000_000) as usize;
        let sign = usize::from(x.is_sign_negative());
        // Below 2^40 / 10^6: at most 7 integer digits, so sign, digits, point and 6 decimals fit.
        let mut digits = 1;
        while digits < 7 && int >= POW10[digits] {
            digits += 1;
        }
        let mut buf = [b'-'; 16];
        let point = sign + digits;
        for at in (sign..point).rev() {
            buf[at] = b'0' + (int % 10) as u8;
            int /= 10;
        }
        buf[point] = b'.';
        for k in (0..3).rev() {
            let at = point + 1 + 2 * k;
            buf[at..at + 2].copy_from_slice(&PAIRS[2 * (dec % 100)..2 * (dec % 100) + 2]);
            dec /= 100;
        }
        let len = out.len();
        out.extend_from_slice(&buf);
        out.truncate(len + point + 7);
    }
}

/// 10^0 to 10^6.
const POW10: [u64; 7] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000];

/// "00" to "99", two bytes each.
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

impl fmt::Display for Six {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = Vec::with_capacity(24);
        self.put(&mut s);
        f.write_str(&String::from_utf8_lossy(&s))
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
                f.write_str(";")?;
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
