//! Byte-level mutations, the kinds that find length and bounds bugs: bit flips, boundary
//! values written over integers of every width, truncation, insertion, deletion and
//! duplication of ranges, and numbers swapped for non-finite or huge ones in text.

use rand::RngExt;

/// Values that break lengths and counts: zero, one, powers of two near the limits, all ones.
const SPECIAL: [u64; 9] = [
    0,
    1,
    0x7f,
    0xff,
    0xffff,
    1 << 31,
    1 << 40,
    1 << 63,
    u64::MAX,
];

/// Words that break numbers in text formats.
const WORDS: [&str; 8] = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-300", "0", "-1"];

/// Applies one mutation to `v`.
pub fn once(v: &mut Vec<u8>, rng: &mut impl RngExt) {
    if v.is_empty() {
        v.push(rng.random());
        return;
    }
    let at = rng.random_range(0..v.len());
    match rng.random_range(0..8) {
        0 => v[at] ^= 1 << rng.random_range(0..8),
        1 => v[at] = rng.random(),
        2 => {
            let width = [1usize, 2, 4, 8][rng.random_range(0..4)];
            let x = SPECIAL[rng.random_range(0..SPECIAL.len())].to_le_bytes();
            let end = (at + width).min(v.len());
            v[at..end].copy_from_slice(&x[..end - at]);
        }
        3 => v.truncate(at),
        4 => {
            let len = rng.random_range(1..=16.min(v.len() - at));
            v.drain(at..at + len);
        }
        5 => {
            let len = rng.random_range(1..=64.min(v.len() - at));
            let copy: Vec<u8> = v[at..at + len].to_vec();
            let to = rng.random_range(0..=v.len());
            v.splice(to..to, copy);
        }
        6 => {
            // A number in text (a run of digits) replaced by a word that breaks numbers.
            if let Some(start) = (at..v.len()).find(|&i| v[i].is_ascii_digit()) {
                let end = (start..v.len())
                    .find(|&i| !(v[i].is_ascii_digit() || v[i] == b'.'))
                    .unwrap_or(v.len());
                let w = WORDS[rng.random_range(0..WORDS.len())].as_bytes();
                v.splice(start..end, w.iter().copied());
            }
        }
        _ => {
            let n = rng.random_range(1..8);
            for _ in 0..n {
                v.insert(at, rng.random());
            }
        }
    }
}
