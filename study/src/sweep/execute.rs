//! Running a sweep's runs on worker threads, each to `<id>.mcap.part`, renamed when complete.

use super::{Manifest, SweepRun};
use crate::error::{Error, Result};
use crate::run_spec::{RunRequest, RunSpec};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, StopReason};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What one finished (or failed) run reports to the caller's progress display.
#[derive(Debug)]
pub struct RunDone<'a> {
    /// Runs finished so far, this one included.
    pub finished: usize,
    /// Runs in this execution.
    pub total: usize,
    /// The run.
    pub run: &'a SweepRun,
    /// Nodes of its log, or why it failed.
    pub outcome: &'a Result<u64>,
    /// How long it took.
    pub elapsed: Duration,
}

/// Runs `todo` on `jobs` threads until done or interrupted; returns the number of runs that
/// finished with a complete log and the failures (`id: error`; runs stopped by the interrupt
/// are neither). `on_done` is called once per run from the worker that ran it.
pub fn execute(
    m: &Manifest,
    todo: &[SweepRun],
    out: &Path,
    jobs: usize,
    interrupt: &Arc<AtomicBool>,
    on_done: &(dyn Fn(RunDone<'_>) + Sync),
) -> (usize, Vec<String>) {
    // Problems are Sync (checks are counted by the caller, not in the problem): the workers
    // share the manifest's.
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let completed = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(todo.len()) {
            let problems = &m.problems;
            let (next, finished, completed, failures) = (&next, &finished, &completed, &failures);
            s.spawn(move || loop {
                if interrupt.load(Ordering::Relaxed) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(run) = todo.get(i) else { break };
                let started = Instant::now();
                let outcome = one_run(problems, run, out, interrupt);
                let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
                on_done(RunDone {
                    finished: k,
                    total: todo.len(),
                    run,
                    outcome: &outcome,
                    elapsed: started.elapsed(),
                });
                match outcome {
                    Ok(_) => {
                        completed.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(Error::Interrupted(_)) => {}
                    Err(e) => {
                        if let Ok(mut f) = failures.lock() {
                            f.push(format!("{}: {e}", run.id));
                        }
                    }
                }
            });
        }
    });
    (
        completed.into_inner(),
        failures.into_inner().unwrap_or_default(),
    )
}

/// Records one run to `<id>.mcap.part`, renamed to `<id>.mcap` once the log is finished; an
/// interrupted run keeps its `.part` file, which the next invocation overwrites.
fn one_run(
    problems: &BTreeMap<String, (String, Problem)>,
    run: &SweepRun,
    out: &Path,
    interrupt: &Arc<AtomicBool>,
) -> Result<u64> {
    let spec = spec(problems, run, interrupt)?;
    let fin = out.join(run.log_name());
    let part = out.join(format!("{}.part", run.log_name()));
    let end = spec.run(Some(&part))?.end;
    if end.stop_reason == StopReason::Interrupted {
        return Err(Error::Interrupted(part));
    }
    std::fs::rename(&part, &fin).map_err(|e| Error::io(&fin, e))?;
    Ok(end.counts.nodes)
}

/// The run as `record` would run it: its problem, its planners with their parameters, its
/// stages, stop rules and clock.
pub(super) fn spec<'a>(
    problems: &'a BTreeMap<String, (String, Problem)>,
    run: &SweepRun,
    interrupt: &Arc<AtomicBool>,
) -> Result<RunSpec<'a>> {
    let (_, problem) = problems
        .get(&run.problem)
        .ok_or_else(|| Error::Usage(format!("problem {} was not loaded", run.problem)))?;
    RunRequest {
        then: run.then.clone(),
        seed: run.seed,
        stop: run.stop.clone(),
        sets: run.set.clone(),
        stop_at: run.stop_at.clone(),
        switch_at: run.switch_at.clone(),
        clock: if run.logical_clock {
            Clock::Logical
        } else {
            Clock::Wall
        },
        query_every: run.query_every,
        ..RunRequest::new(run.planner.clone())
    }
    .spec(problem, Some(interrupt.clone()))
}

/// Why the log at `path` is not a finished log of `run` (`None`: it is): it must be complete
/// (renamed from its `.part` file only when finished, and ending in the MCAP magic) and its
/// `/run/start` and stop rule must be the ones the manifest gives the run (problem file by
/// sha256, planner, parameters, seed, clock, stop rule).
pub fn stale(m: &Manifest, run: &SweepRun, path: &Path) -> Option<String> {
    use std::io::{Read, Seek, SeekFrom};
    let mut tail = [0u8; 8];
    let ends = std::fs::File::open(path).and_then(|mut f| {
        f.seek(SeekFrom::End(-8))?;
        f.read_exact(&mut tail)
    });
    if ends.is_err() || &tail != planscope_analyzer::reader::layout::MAGIC {
        return Some("not a finished log".into());
    }
    let mut log = match planscope_analyzer::reader::LogReader::open(path) {
        Ok(r) => r,
        Err(e) => return Some(e.to_string()),
    };
    let expected = (|| -> Result<_> {
        let spec = spec(&m.problems, run, &Arc::new(AtomicBool::new(false)))?;
        Ok((
            spec.run_start()?,
            session::stop_rule(&spec.cfg),
            spec.problem,
        ))
    })();
    let (want, stop, problem) = match expected {
        Ok(x) => x,
        Err(e) => return Some(e.to_string()),
    };
    let got = &log.start;
    let differs = [
        ("problem sha256", got.problem.sha256 != want.problem.sha256),
        ("planner", got.planner.name != want.planner.name),
        ("parameters", got.planner.params != want.planner.params),
        ("phases", got.switch != want.switch),
        ("seed", got.seed != want.seed),
        ("clock", got.clock != want.clock),
        (
            "stop rule",
            log.metadata
                .get(planscope_schemas::METADATA_NAME)
                .and_then(|m| m.get(session::STOP_METADATA))
                != Some(&stop),
        ),
    ];
    let what: Vec<&str> = differs.iter().filter(|d| d.1).map(|d| d.0).collect();
    if !what.is_empty() {
        return Some(format!("recorded with another {}", what.join(", ")));
    }
    // The sha256 is the main file's: a mesh it names may have changed since.
    match log.problem_files() {
        Some((_, files)) if files == problem.files.files => {}
        Some(_) => return Some("recorded with other problem files (a mesh changed)".into()),
        None => return Some("the log does not embed its problem".into()),
    }
    // A log is reused only if every chunk reads, to the end.
    loop {
        match log.next_item() {
            Ok(Some(_)) => {}
            Ok(None) => break,
            Err(e) => return Some(format!("does not read to its end ({e})")),
        }
    }
    if log.truncated || !log.saw_end || !log.warnings.is_empty() || log.salvaged > 0 {
        return Some("does not read to its end cleanly".into());
    }
    None
}
