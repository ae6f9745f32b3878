//! Problems: opened from a file, their space's bounds and ends, states checked on them.

use crate::{doubles, guard, text};
use planscope_recorder::Problem;
use std::ffi::c_char;
use std::path::Path;

/// An open problem (from [`planscope_problem_open`]).
pub struct PlanscopeProblem {
    pub(crate) problem: Problem,
    /// The files it was read from: a log may not be written over one of them.
    pub(crate) inputs: Vec<std::path::PathBuf>,
}

/// Opens the problem file at `path` (planscope's TOML, or OMPL.app's `.cfg` with its meshes);
/// NULL on failure (see `planscope_last_error`). Free it with [`planscope_problem_free`].
///
/// # Safety
/// `path` is a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_open(path: *const c_char) -> *mut PlanscopeProblem {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract.
        let path = unsafe { text(path, "problem path") }?;
        let main = Path::new(path);
        let problem = Problem::load(main).map_err(|e| e.to_string())?;
        let dir = main.parent().unwrap_or(Path::new("."));
        let inputs = std::iter::once(main.to_path_buf())
            .chain(problem.files.files.keys().map(|n| dir.join(n)))
            .collect();
        Ok(Box::into_raw(Box::new(PlanscopeProblem {
            problem,
            inputs,
        })))
    })
}

/// Frees a problem (NULL is ignored). Logs opened on it must be closed first.
///
/// # Safety
/// `p` is NULL or came from [`planscope_problem_open`] and was not freed.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_free(p: *mut PlanscopeProblem) {
    if !p.is_null() {
        // SAFETY: from Box::into_raw in planscope_problem_open, freed once.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// # Safety
/// `p` is NULL or a live problem.
unsafe fn get<'a>(p: *const PlanscopeProblem) -> Result<&'a Problem, String> {
    if p.is_null() {
        return Err("problem: NULL".into());
    }
    // SAFETY: a live problem by the caller's contract.
    Ok(unsafe { &(*p).problem })
}

/// Coordinates of a configuration: x y theta (planar rigid body), x y z qx qy qz qw (spatial),
/// then joint angles. 0 if `p` is NULL.
///
/// # Safety
/// `p` is NULL or a live problem.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_coords(p: *const PlanscopeProblem) -> usize {
    // SAFETY: the caller's contract.
    guard(0, || Ok(unsafe { get(p) }?.cspace.coords()))
}

/// Translation axes of the base: 2 (planar) or 3 (spatial); 0 if `p` is NULL.
///
/// # Safety
/// `p` is NULL or a live problem.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_translation_axes(p: *const PlanscopeProblem) -> usize {
    // SAFETY: the caller's contract.
    guard(0, || Ok(unsafe { get(p) }?.cspace.translation.len()))
}

/// Writes the bounds of the `n` translation axes to `low` and `high`; 0, or -1 on failure.
///
/// # Safety
/// `p` is a live problem; `low` and `high` point to `n` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_bounds(
    p: *const PlanscopeProblem,
    low: *mut f64,
    high: *mut f64,
    n: usize,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let t = &unsafe { get(p) }?.cspace.translation;
        if low.is_null() || high.is_null() || n != t.len() {
            return Err(format!("bounds: give {} translation axes", t.len()));
        }
        for (i, [lo, hi]) in t.iter().enumerate() {
            // SAFETY: i < n writable doubles each, by the caller's contract.
            unsafe {
                *low.add(i) = *lo;
                *high.add(i) = *hi;
            }
        }
        Ok(0)
    })
}

/// Writes the problem's start (`goal` = 0) or goal (`goal` = 1) configuration, `n`
/// coordinates, to `q`; 0, or -1 if the problem has none or `n` is not its coordinates.
///
/// # Safety
/// `p` is a live problem; `q` points to `n` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_end(
    p: *const PlanscopeProblem,
    goal: i32,
    q: *mut f64,
    n: usize,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let pr = unsafe { get(p) }?;
        let (end, what) = if goal != 0 {
            (&pr.goal, "goal")
        } else {
            (&pr.start, "start")
        };
        let end = end
            .as_ref()
            .ok_or_else(|| format!("{}: the problem has no {what}", pr.name))?;
        if q.is_null() || n != end.len() {
            return Err(format!("{what}: give {} coordinates", end.len()));
        }
        // SAFETY: n writable doubles by the caller's contract, n == end.len().
        unsafe { std::ptr::copy_nonoverlapping(end.as_ptr(), q, n) };
        Ok(0)
    })
}

/// Whether `q` (`n` coordinates) is within bounds and collision-free: 1 valid, 0 not, -1 on
/// failure (a wrong length, a non-finite value).
///
/// # Safety
/// `p` is a live problem; `q` points to `n` readable doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_is_valid(
    p: *const PlanscopeProblem,
    q: *const f64,
    n: usize,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let (pr, q) = unsafe { (get(p)?, doubles(q, n, "state")?) };
        check_config(pr.cspace.coords(), q, "state")?;
        Ok(pr.is_valid(q) as i32)
    })
}

/// The distance from `a` to `b` (`n` coordinates each) in the problem's metric; NaN on failure.
///
/// # Safety
/// `p` is a live problem; `a` and `b` point to `n` readable doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_problem_distance(
    p: *const PlanscopeProblem,
    a: *const f64,
    b: *const f64,
    n: usize,
) -> f64 {
    guard(f64::NAN, || {
        // SAFETY: the caller's contract.
        let (pr, a, b) = unsafe { (get(p)?, doubles(a, n, "a")?, doubles(b, n, "b")?) };
        check_config(pr.cspace.coords(), a, "a")?;
        check_config(pr.cspace.coords(), b, "b")?;
        Ok(pr.cspace.distance(a, b))
    })
}

/// `q` has `want` coordinates, every one finite.
pub(crate) fn check_config(want: usize, q: &[f64], what: &str) -> Result<(), String> {
    if q.len() != want {
        return Err(format!("{what}: {} values for {want} coordinates", q.len()));
    }
    if let Some(i) = q.iter().position(|x| !x.is_finite()) {
        return Err(format!("{what}: the non-finite {} at {i}", q[i]));
    }
    Ok(())
}
