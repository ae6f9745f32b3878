//! The C ABI called as C would call it: a problem opened and checked on, a log written event by
//! event at given times and analyzed, and every refused call answered with -1 (or NULL) and a
//! line saying why, the log still finished.

#![allow(unsafe_code)]

use planscope_capi::*;
use std::ffi::{CStr, CString};
use std::path::Path;

fn problem_path() -> CString {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../problems/planar-point.toml");
    CString::new(p.to_str().unwrap()).unwrap()
}

fn last_error() -> String {
    // SAFETY: planscope_last_error returns a NUL-terminated string owned by this thread.
    unsafe { CStr::from_ptr(planscope_last_error()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_log_written_through_the_abi_is_analyzed_on_its_own_clock() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.mcap");
    let path = CString::new(out.to_str().unwrap()).unwrap();
    let planner = CString::new("c-prm").unwrap();
    let (node, state) = (c"node", c"connect");
    // SAFETY: every pointer below is a live CString, slice or handle of this test.
    unsafe {
        let p = planscope_problem_open(problem_path().as_ptr());
        assert!(!p.is_null(), "{}", last_error());
        assert_eq!(planscope_problem_coords(p), 2);
        let (a, b) = ([1.0, 1.0], [2.0, 2.0]);
        assert_eq!(planscope_problem_is_valid(p, a.as_ptr(), 2), 1);
        assert_eq!(
            planscope_problem_is_valid(p, [1.0f64, f64::NAN].as_ptr(), 2),
            -1
        );
        assert!(last_error().contains("non-finite"), "{}", last_error());
        let pr =
            planscope_recorder::Problem::load(Path::new(problem_path().to_str().unwrap())).unwrap();
        assert_eq!(
            planscope_problem_distance(p, a.as_ptr(), b.as_ptr(), 2),
            pr.cspace.distance(&a, &b)
        );
        let log = planscope_log_open(path.as_ptr(), p, planner.as_ptr(), 7, f64::NAN);
        assert!(!log.is_null(), "{}", last_error());
        planscope_log_iteration(log);
        let s = planscope_log_sample(log, a.as_ptr(), 2, 1, 1, node.as_ptr(), 1_000);
        assert_eq!(s, 0);
        assert_eq!(planscope_log_node(log, a.as_ptr(), 2, s, -1, -1, 1_000), 0);
        let s2 = planscope_log_sample(log, b.as_ptr(), 2, 1, 1, node.as_ptr(), 2_000);
        assert_eq!(planscope_log_node(log, b.as_ptr(), 2, s2, -1, -1, 2_000), 1);
        let len = pr.cspace.distance(&a, &b);
        let r = planscope_log_edge(
            log,
            0,
            1,
            std::ptr::null(),
            0,
            1,
            1,
            5,
            len,
            state.as_ptr(),
            3_000,
        );
        assert_eq!(r, 0, "{}", last_error());
        // Refused: a node that is not there, an edge added though it failed, time going back,
        // a tree node in a roadmap log, a wrong length; each says why.
        let refused: [(&dyn Fn() -> i64, &str); 6] = [
            (
                &|| {
                    planscope_log_edge(
                        log,
                        0,
                        9,
                        std::ptr::null(),
                        0,
                        1,
                        1,
                        5,
                        len,
                        state.as_ptr(),
                        4_000,
                    ) as i64
                },
                "node 9",
            ),
            (
                &|| {
                    planscope_log_edge(
                        log,
                        0,
                        1,
                        std::ptr::null(),
                        0,
                        0,
                        1,
                        5,
                        len,
                        state.as_ptr(),
                        4_000,
                    ) as i64
                },
                "successful",
            ),
            (
                &|| planscope_log_sample(log, a.as_ptr(), 2, 1, 1, node.as_ptr(), 10),
                "before the previous",
            ),
            (
                &|| planscope_log_node(log, a.as_ptr(), 2, -1, 0, -1, 5_000),
                "names a tree",
            ),
            (
                &|| planscope_log_node(log, a.as_ptr(), 1, -1, -1, -1, 5_000),
                "1 values for 2",
            ),
            (
                &|| planscope_log_growth(log, 0, b.as_ptr(), 2, 7, 1.0, -1, -1, 5_000) as i64,
                "outcome 7",
            ),
        ];
        for (call, why) in refused {
            assert_eq!(call(), -1, "{why}");
            assert!(last_error().contains(why), "{why}: {}", last_error());
        }
        let ids = [0u64, 1];
        assert_eq!(
            planscope_log_query(log, ids.as_ptr(), 2, len, 250_000_000),
            0,
            "{}",
            last_error()
        );
        assert_eq!(
            planscope_log_close(log, c"solved".as_ptr(), 400_000_000),
            0,
            "{}",
            last_error()
        );
        // A log is not written over the problem it embeds.
        let over = planscope_log_open(problem_path().as_ptr(), p, planner.as_ptr(), 7, f64::NAN);
        assert!(
            over.is_null() && last_error().contains("input"),
            "{}",
            last_error()
        );
        planscope_problem_free(p);
        assert!(planscope_problem_open(c"/nonexistent.toml".as_ptr()).is_null());
        assert!(last_error().contains("nonexistent"), "{}", last_error());
    }
    let report = planscope_analyzer::replay::analyze(&out, &Default::default()).unwrap();
    let s = &report.summary;
    assert_eq!((s.nodes, s.edges), (2, 1));
    assert_eq!(s.run_end.as_ref().unwrap().time.total_ns, Some(400_000_000));
    let first = s.first_solution.as_ref().expect("the query was solved");
    assert_eq!(first.log_time, 250_000_000);
}
