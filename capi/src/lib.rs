//! planscope's recorder through a C ABI, for planners written in C or C++: open a problem
//! (planscope's formats and OMPL.app's `.cfg`), check states on it, and write a planscope log
//! (MCAP, the same contract as every other log) one event at a time, each at the time the
//! planner made it.
//!
//! The header is `include/planscope.h`, generated from this crate by cbindgen (a test keeps it
//! equal to what cbindgen writes). `include/planscope_ompl.hpp` builds on it for OMPL's C++
//! planners: a validity checker and a motion validator that record every call (partial motions
//! as OMPL's `DiscreteMotionValidator` gives them), and the replay of those calls onto OMPL's
//! `PlannerData`.
//!
//! Every function reports failure by its return value (`NULL`, `-1`, `NaN`) and leaves one line
//! saying what and where in [`planscope_last_error`]; nothing panics across the boundary, and a
//! log is finished (readable) whatever the events before [`planscope_log_close`] were.

mod log;
mod problem;

pub use log::*;
pub use problem::*;

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};

/// The most coordinates a configuration may have (planscope's reader refuses more).
pub const PLANSCOPE_MAX_COORDS: usize = 4096;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Keeps `msg` as this thread's last error.
fn set_error(msg: String) {
    let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// Runs `f`, turning an error or a panic into `fallback` and this thread's last error.
fn guard<T>(fallback: T, f: impl FnOnce() -> Result<T, String>) -> T {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => v,
        Ok(Err(msg)) => {
            set_error(msg);
            fallback
        }
        Err(_) => {
            set_error("planscope: internal error (a panic, caught at the C boundary)".into());
            fallback
        }
    }
}

/// The last error of the calling thread, as one line (empty if none); valid until the thread's
/// next failing call.
#[no_mangle]
pub extern "C" fn planscope_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// `p` as a string.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string that outlives the call.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what}: NULL"));
    }
    // SAFETY: not null, and NUL-terminated by the caller's contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map_err(|_| format!("{what}: not UTF-8"))
}

/// The `n` doubles at `p`.
///
/// # Safety
/// `p` is null or points to `n` readable doubles that outlive the call.
unsafe fn doubles<'a>(p: *const f64, n: usize, what: &str) -> Result<&'a [f64], String> {
    if p.is_null() {
        return Err(format!("{what}: NULL"));
    }
    if n > PLANSCOPE_MAX_COORDS {
        return Err(format!(
            "{what}: {n} values (at most {PLANSCOPE_MAX_COORDS})"
        ));
    }
    // SAFETY: not null, and `n` readable doubles by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}
