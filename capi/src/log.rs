//! Logs: opened on a problem, written one event at a time, each at the time the planner made
//! it, and closed with the run's time.

use crate::problem::{check_config, PlanscopeProblem};
use crate::{doubles, guard, text};
use planscope_recorder::planners::{Params, PlannerInfo, RunConfig};
use planscope_recorder::record::{McapOptions, McapRecorder};
use planscope_recorder::session;
use planscope_schemas as s;
use std::ffi::c_char;
use std::path::Path;

/// An open log (from [`planscope_log_open`]); [`planscope_log_close`] finishes and frees it.
pub struct PlanscopeLog {
    rec: Option<McapRecorder>,
    coords: usize,
    counts: s::Counts,
    last_ns: u64,
    trees: Option<bool>,
    start: Vec<f64>,
    goal: Vec<f64>,
}

/// Opens a log at `path` for the run of `planner` (its name as the log records it, e.g.
/// `ompl-rrtconnect`) with `seed` on `problem`, which the log embeds; `expansion_step` is a
/// tree planner's step in the problem's metric, or NaN. NULL on failure (see
/// `planscope_last_error`): a log is not written over the problem's own files, a directory or a
/// device, nor over a file another process is writing; an earlier log at `path` is replaced.
///
/// # Safety
/// `path` and `planner` are NUL-terminated strings; `problem` is a live problem.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_open(
    path: *const c_char,
    problem: *const PlanscopeProblem,
    planner: *const c_char,
    seed: u64,
    expansion_step: f64,
) -> *mut PlanscopeLog {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract.
        let (path, planner) = unsafe { (text(path, "log path")?, text(planner, "planner")?) };
        if problem.is_null() {
            return Err("problem: NULL".into());
        }
        // SAFETY: a live problem by the caller's contract.
        let (pr, inputs) = unsafe { (&(*problem).problem, &(*problem).inputs) };
        let inputs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
        planscope_problems::files::check_output(Path::new(path), &inputs)
            .map_err(|e| format!("{path}: {e}"))?;
        const INFO: PlannerInfo = PlannerInfo {
            name: "external",
            about: "a planner outside planscope, through the C ABI",
            params: &[],
            step_param: None,
            needs_goal: false,
            grows_trees: false,
            uses_live: false,
        };
        let mut start = session::run_start(pr, &INFO, &Params::default(), seed, s::Clock::Wall)
            .map_err(|e| e.to_string())?;
        start.planner.name = planner.to_string();
        start.planner.expansion_step = expansion_step.is_finite().then_some(expansion_step);
        let cfg = RunConfig {
            seed,
            ..RunConfig::default()
        };
        let meta = session::log_metadata(pr, &cfg, s::Clock::Wall, &start);
        let rec = McapOptions::new()
            .create(Path::new(path), &start, &session::attachments(pr), meta)
            .map_err(|e| e.to_string())?;
        Ok(Box::into_raw(Box::new(PlanscopeLog {
            rec: Some(rec),
            coords: pr.cspace.coords(),
            counts: s::Counts::default(),
            last_ns: 0,
            trees: None,
            start: pr.start.clone().unwrap_or_default(),
            goal: pr.goal.clone().unwrap_or_default(),
        })))
    })
}

/// # Safety
/// `log` is NULL or a live log.
unsafe fn get<'a>(log: *mut PlanscopeLog) -> Result<&'a mut PlanscopeLog, String> {
    if log.is_null() {
        return Err("log: NULL".into());
    }
    // SAFETY: a live log, used from one thread at a time, by the caller's contract.
    Ok(unsafe { &mut *log })
}

impl PlanscopeLog {
    fn time(&mut self, at_ns: u64) -> Result<u64, String> {
        if at_ns < self.last_ns {
            return Err(format!(
                "at_ns {at_ns} is before the previous event's {}",
                self.last_ns
            ));
        }
        self.last_ns = at_ns;
        Ok(at_ns)
    }

    fn config(&self, q: &[f64], what: &str) -> Result<Vec<f64>, String> {
        check_config(self.coords, q, what)?;
        Ok(q.to_vec())
    }

    fn node(&self, n: i64, what: &str) -> Result<Option<u64>, String> {
        match n {
            n if n < 0 => Ok(None),
            n if (n as u64) < self.counts.nodes => Ok(Some(n as u64)),
            n => Err(format!("{what} names node {n}, which was not added")),
        }
    }

    fn emit(&mut self, event: s::Event, at_ns: u64) -> Result<(), String> {
        let rec = self.rec.as_mut().ok_or("the log is closed")?;
        rec.record_at(event, at_ns);
        Ok(())
    }
}

/// Starts the planner's next iteration; returns its number (0 on failure).
///
/// # Safety
/// `log` is a live log.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_iteration(log: *mut PlanscopeLog) -> u64 {
    guard(0, || {
        // SAFETY: the caller's contract.
        let l = unsafe { get(log) }?;
        l.counts.iterations += 1;
        Ok(l.counts.iterations)
    })
}

/// A configuration the planner drew and checked (`valid` 0 or 1) with `checks` collision checks,
/// for `purpose` (`node`, `state`, ...), at `at_ns` nanoseconds since the run started (never
/// before the previous event). Returns its sample id, or -1.
///
/// # Safety
/// `log` is a live log; `q` points to `n` doubles; `purpose` is a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_sample(
    log: *mut PlanscopeLog,
    q: *const f64,
    n: usize,
    valid: i32,
    checks: u64,
    purpose: *const c_char,
    at_ns: u64,
) -> i64 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let (l, q, purpose) = unsafe {
            (
                get(log)?,
                doubles(q, n, "sample")?,
                text(purpose, "purpose")?,
            )
        };
        let config = l.config(q, "sample")?;
        let at = l.time(at_ns)?;
        let id = l.counts.samples;
        let ev = s::Event::Sample(s::Sample {
            id,
            iteration: l.counts.iterations,
            config,
            valid: valid != 0,
            purpose: purpose.into(),
            checks,
        });
        l.emit(ev, at)?;
        l.counts.samples += 1;
        l.counts.checks += checks;
        Ok(id as i64)
    })
}

/// A node at `q`: from sample `sample` (-1: none), in tree `tree` (-1: a roadmap node; every
/// node of a log names a tree, or none does) with parent `parent` (-1: none). Returns its id,
/// or -1.
///
/// # Safety
/// `log` is a live log; `q` points to `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_node(
    log: *mut PlanscopeLog,
    q: *const f64,
    n: usize,
    sample: i64,
    tree: i64,
    parent: i64,
    at_ns: u64,
) -> i64 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let (l, q) = unsafe { (get(log)?, doubles(q, n, "node")?) };
        let id = l.counts.nodes;
        let config = l.config(q, "node")?;
        let is_tree = tree >= 0;
        if *l.trees.get_or_insert(is_tree) != is_tree {
            return Err(format!(
                "node {id}: every node of a log names a tree, or none does"
            ));
        }
        let tree = u32::try_from(tree).ok();
        let parent = l.node(parent, &format!("node {id}'s parent"))?;
        if sample >= l.counts.samples as i64 {
            return Err(format!("node {id}: sample {sample} was not logged"));
        }
        let at = l.time(at_ns)?;
        let ev = s::Event::Node(s::NodeAdded {
            node: id,
            sample: u64::try_from(sample).ok(),
            iteration: l.counts.iterations,
            config,
            tree,
            parent,
        });
        l.emit(ev, at)?;
        l.counts.nodes += 1;
        Ok(id as i64)
    })
}

/// One local-planner call from node `from` to node `to` (or, with `to` = -1, towards `target`,
/// `n` doubles; NULL when `to` is a node), `success` and `added` 0 or 1, with `checks`
/// collision checks and the motion's `length` in the problem's metric. 0, or -1.
///
/// # Safety
/// `log` is a live log; `target` is NULL or points to `n` doubles; `purpose` is a
/// NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_edge(
    log: *mut PlanscopeLog,
    from: i64,
    to: i64,
    target: *const f64,
    n: usize,
    success: i32,
    added: i32,
    checks: u64,
    length: f64,
    purpose: *const c_char,
    at_ns: u64,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let (l, purpose) = unsafe { (get(log)?, text(purpose, "purpose")?) };
        let from = l
            .node(from, "edge 'from'")?
            .ok_or("edge 'from': give a node")?;
        let to = l.node(to, "edge 'to'")?;
        let target = match (to, target.is_null()) {
            (Some(_), _) => None,
            // SAFETY: the caller's contract.
            (None, false) => Some(l.config(unsafe { doubles(target, n, "target")? }, "target")?),
            (None, true) => return Err("an edge to no node needs a target".into()),
        };
        if added != 0 && (to.is_none() || success == 0) {
            return Err("an added edge needs a 'to' node and a successful motion".into());
        }
        if !length.is_finite() || length < 0.0 {
            return Err(format!("edge length {length}: give the motion's length"));
        }
        let at = l.time(at_ns)?;
        let ev = s::Event::Edge(s::EdgeAttempt {
            from,
            to,
            target,
            success: success != 0,
            added: added != 0,
            checks,
            length,
            iteration: l.counts.iterations,
            purpose: purpose.into(),
            unchecked: false,
        });
        l.emit(ev, at)?;
        l.counts.edges += 1;
        l.counts.edges_added += (added != 0) as u64;
        l.counts.checks += checks;
        Ok(0)
    })
}

/// A tree growth attempt from node `site` towards `target` (`n` doubles): `outcome` 0 reached,
/// 1 advanced, 2 trapped; `step` its length; `tree` the site's tree (-1: none); `new_node` the
/// node it added (-1: none). 0, or -1.
///
/// # Safety
/// `log` is a live log; `target` points to `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn planscope_log_growth(
    log: *mut PlanscopeLog,
    site: i64,
    target: *const f64,
    n: usize,
    outcome: i32,
    step: f64,
    tree: i64,
    new_node: i64,
    at_ns: u64,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let (l, target) = unsafe { (get(log)?, doubles(target, n, "growth target")?) };
        let site = l
            .node(site, "growth site")?
            .ok_or("growth site: give a node")?;
        let new_node = l.node(new_node, "growth's new node")?;
        let target = l.config(target, "growth target")?;
        let outcome = match outcome {
            0 => s::GrowthOutcome::Reached,
            1 => s::GrowthOutcome::Advanced,
            2 => s::GrowthOutcome::Trapped,
            o => {
                return Err(format!(
                    "growth outcome {o}: 0 reached, 1 advanced, 2 trapped"
                ))
            }
        };
        if !step.is_finite() {
            return Err(format!("growth step {step}: not finite"));
        }
        let at = l.time(at_ns)?;
        let ev = s::Event::Growth(s::GrowthAttempt {
            site,
            tree: u32::try_from(tree).ok(),
            target,
            outcome,
            new_node,
            step,
            iteration: l.counts.iterations,
        });
        l.emit(ev, at)?;
        l.counts.growth += 1;
        Ok(0)
    })
}

/// The witness query `start-goal` (the problem's start and goal) answered by the `count` node
/// ids at `path` (0: not solved), of total `length`. 0, or -1.
///
/// # Safety
/// `log` is a live log; `path` points to `count` node ids (or is NULL when `count` is 0).
#[no_mangle]
pub unsafe extern "C" fn planscope_log_query(
    log: *mut PlanscopeLog,
    path: *const u64,
    count: usize,
    length: f64,
    at_ns: u64,
) -> i32 {
    guard(-1, || {
        // SAFETY: the caller's contract.
        let l = unsafe { get(log) }?;
        let ids: Vec<u64> = if count == 0 {
            Vec::new()
        } else if path.is_null() || count as u64 > l.counts.nodes {
            return Err(format!(
                "query path: {count} ids at NULL, or more than the log's nodes"
            ));
        } else {
            // SAFETY: `count` readable ids by the caller's contract.
            unsafe { std::slice::from_raw_parts(path, count) }.to_vec()
        };
        if let Some(n) = ids.iter().find(|&&n| n >= l.counts.nodes) {
            return Err(format!("query path names node {n}, which was not added"));
        }
        let at = l.time(at_ns)?;
        let solved = !ids.is_empty();
        let ev = s::Event::Query(s::Query {
            name: "start-goal".into(),
            start: l.start.clone(),
            goal: l.goal.clone(),
            solved,
            path: ids,
            length: (solved && length.is_finite()).then_some(length),
            iteration: l.counts.iterations,
            nodes: l.counts.nodes,
        });
        l.emit(ev, at)?;
        l.counts.queries += 1;
        Ok(0)
    })
}

/// Finishes the log (`/run/end` with `stop_reason`: nodes, iterations, time, solved,
/// interrupted, planner, or anything else as `other`; the run's `total_ns`, at least the last
/// event's time) and frees it. 0, or -1 if the file could not be finished.
///
/// # Safety
/// `log` is NULL or a live log, not used after this call; `stop_reason` is a NUL-terminated
/// string or NULL (`interrupted`).
#[no_mangle]
pub unsafe extern "C" fn planscope_log_close(
    log: *mut PlanscopeLog,
    stop_reason: *const c_char,
    total_ns: u64,
) -> i32 {
    if log.is_null() {
        return 0;
    }
    // SAFETY: from Box::into_raw in planscope_log_open, freed once, by the caller's contract.
    let mut l = unsafe { Box::from_raw(log) };
    guard(-1, move || {
        // SAFETY: the caller's contract.
        let reason = unsafe { text(stop_reason, "stop reason") }.unwrap_or("interrupted");
        let stop_reason = match reason {
            "nodes" => s::StopReason::Nodes,
            "iterations" => s::StopReason::Iterations,
            "time" => s::StopReason::Time,
            "solved" => s::StopReason::Solved,
            "interrupted" => s::StopReason::Interrupted,
            "planner" => s::StopReason::Planner,
            _ => s::StopReason::Other,
        };
        let total = total_ns.max(l.last_ns);
        let end = s::RunEnd {
            stop_reason,
            counts: l.counts.clone(),
            time: s::Timing {
                total_ns: Some(total),
                ..s::Timing::default()
            },
        };
        let rec = l.rec.take().ok_or("the log is closed")?;
        rec.finish_at(end, total).map_err(|e| e.to_string())?;
        Ok(0)
    })
}
