//! The replay of a log file: reads it (on a thread of its own, a batch ahead, or inline),
//! checks its events and feeds them to a [`Replay`] stream, and makes the report.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::fold::Fold;
use crate::metrics::offline::Offline;
use crate::reader::{Item, LogReader, Message};
use crate::report::{file_sha256, Report};
use crate::stream::{Replay, Setup};
use crate::trace::TraceFold;
use std::path::Path;

/// A goal region: centre and radius.
type Goal = (Vec<f64>, f64);

/// The goal region (from `/run/start`; for 1.x logs, which do not carry it there, from the
/// embedded problem) and the offline tester for p > 0.
#[cfg(feature = "offline")]
fn problem_parts(r: &LogReader, config: &Config) -> Result<(Option<Goal>, Option<Offline>)> {
    use crate::metrics::offline::embedded_problem;
    let logged_goal = r
        .start
        .goal_region
        .as_ref()
        .map(|g| (g.center.clone(), g.radius));
    let problem = if config.needs_problem() {
        let why = format!("node.expansion_probability = {}", config.probability_text());
        Some(embedded_problem(r, &why)?)
    } else if logged_goal.is_none() && old_major(&r.start) {
        embedded_problem(r, "the goal region").ok()
    } else {
        None
    };
    let goal = logged_goal.or_else(|| {
        problem
            .as_ref()
            .and_then(|p| p.goal_region.as_ref().map(|g| (g.center.clone(), g.radius)))
    });
    let offline = problem.and_then(|p| Offline::for_run(p, &r.start, config));
    Ok((goal, offline))
}

/// Without the `offline` feature: the goal region from `/run/start` only, and p > 0 refused.
#[cfg(not(feature = "offline"))]
fn problem_parts(r: &LogReader, config: &Config) -> Result<(Option<Goal>, Option<Offline>)> {
    if config.needs_problem() {
        return Err(Error::Config(format!(
            "node.expansion_probability = {} needs offline tests, and this analyzer was built without its `offline` feature",
            config.probability_text()
        )));
    }
    let goal = r
        .start
        .goal_region
        .as_ref()
        .map(|g| (g.center.clone(), g.radius));
    Ok((goal, None))
}

/// Whether the log is of a contract version before `goal_region` was in `/run/start`.
#[cfg(feature = "offline")]
fn old_major(start: &planscope_schemas::RunStart) -> bool {
    planscope_schemas::major_version(&start.schema_version).is_some_and(|m| m < 2)
}

/// Messages handed from the reading thread to the fold at a time.
const READ_BATCH: usize = 1024;

/// Progress of a replay: bytes read of the file's length, and warnings. The library never
/// prints; the binary renders both.
pub trait Progress {
    /// Called now and then with bytes read so far and the file length.
    fn update(&mut self, read: u64, len: u64);

    /// Something the user should know that does not stop the analysis (e.g. a truncated log,
    /// which the report also marks). Ignored by default.
    fn warn(&mut self, message: &str) {
        let _ = message;
    }
}

impl Progress for () {
    fn update(&mut self, _: u64, _: u64) {}
}

/// Replays the log at `path` with the analysis `config`.
pub fn analyze(path: &Path, config: &Config) -> Result<Report> {
    analyze_with(path, config, &mut ())
}

/// [`analyze`], reporting progress.
pub fn analyze_with(path: &Path, config: &Config, progress: &mut dyn Progress) -> Result<Report> {
    analyze_on(path, config, progress, Reading::Thread, true)
}

/// [`analyze`] with folds of the caller's run after planscope's ([`Replay::with_fold`]): each
/// sees every event and bin as planscope's folds do, and the columns it declares
/// ([`Fold::columns`]) follow planscope's in the report's `bins.csv`. See
/// `examples/custom_metric.rs`.
pub fn analyze_with_folds(
    path: &Path,
    config: &Config,
    folds: Vec<Box<dyn Fold>>,
) -> Result<Report> {
    let r = LogReader::open(path)?;
    let sha = hash_beside(path);
    analyze_reader(path, r, config, &mut (), Reading::Thread, true, folds, sha)
}

/// [`analyze_with`] keeping the roadmap as the log built it: the report's artefacts hold a
/// [`Trace`](crate::trace::Trace), from which the roadmap figure and the Foxglove view are drawn.
pub fn analyze_traced(path: &Path, config: &Config, progress: &mut dyn Progress) -> Result<Report> {
    let r = LogReader::open(path)?;
    let trace = TraceFold::new(r.start.clone(), r.problem_files());
    let sha = hash_beside(path);
    analyze_reader(
        path,
        r,
        config,
        progress,
        Reading::Thread,
        true,
        vec![Box::new(trace)],
        sha,
    )
}

/// The log's hash for the report, computed on a thread of its own beside the reading and the
/// folds (one of which leaves a core mostly idle) instead of after them; joined by calling
/// the result.
fn hash_beside(path: &Path) -> impl FnOnce() -> Result<String> {
    let sha = {
        let path = path.to_path_buf();
        std::thread::Builder::new()
            .name("log-sha256".into())
            .spawn(move || file_sha256(&path))
    };
    let path = path.to_path_buf();
    move || match sha {
        Ok(handle) => handle.join().map_err(|_| Error::Log {
            path: path.clone(),
            message: "hashing thread panicked".into(),
        })?,
        // No thread to be had: hash here.
        Err(_) => file_sha256(&path),
    }
}

/// Where the log is read and decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// On a thread of its own, a batch ahead of the fold: fastest for one log.
    Thread,
    /// In the calling thread: for many logs analyzed in parallel, where the cores are already
    /// busy and a second thread per log only adds hand-overs.
    Inline,
}

/// Batches of read messages, from a reading thread or read in place.
enum Source {
    Thread {
        rx: std::sync::mpsc::Receiver<Result<(Vec<Message>, u64)>>,
        handle: std::thread::JoinHandle<LogReader>,
    },
    Inline {
        r: Box<LogReader>,
        done: bool,
    },
}

/// Reads up to [`READ_BATCH`] messages, their JSON decoded if `decode`; `true` once the log
/// is exhausted.
fn read_batch(r: &mut LogReader, decode: bool) -> Result<(Vec<Message>, bool)> {
    let mut batch = Vec::with_capacity(READ_BATCH);
    while batch.len() < READ_BATCH {
        match r.next_message(decode)? {
            Some(m) => batch.push(m),
            None => return Ok((batch, true)),
        }
    }
    Ok((batch, false))
}

impl Source {
    /// `share_decoding`: the reading thread leaves every other batch's JSON to the fold
    /// thread. Decoding is most of the reading thread's work, so when the folds are light
    /// (no regions, no offline tests: the reader was the bottleneck, 1.35 G instructions
    /// against the folds' 0.35 G on a 3000-node Basic-PRM log) this splits it across the two.
    fn new(r: LogReader, reading: Reading, share_decoding: bool) -> Source {
        match reading {
            Reading::Inline => Source::Inline {
                r: Box::new(r),
                done: false,
            },
            Reading::Thread => {
                let (tx, rx) = std::sync::mpsc::sync_channel(4);
                let handle = std::thread::spawn(move || {
                    let mut r = r;
                    let mut batches = 0u64;
                    loop {
                        batches += 1;
                        let decode = !share_decoding || batches.is_multiple_of(2);
                        let (out, stop) = match read_batch(&mut r, decode) {
                            Ok((b, done)) => (Ok((b, r.bytes_read)), done),
                            Err(e) => (Err(e), true),
                        };
                        if tx.send(out).is_err() || stop {
                            return r;
                        }
                    }
                });
                Source::Thread { rx, handle }
            }
        }
    }

    fn next(&mut self) -> Option<Result<(Vec<Message>, u64)>> {
        match self {
            Source::Thread { rx, .. } => rx.recv().ok(),
            Source::Inline { done: true, .. } => None,
            Source::Inline { r, done } => Some(read_batch(r, true).map(|(b, end)| {
                *done = end;
                (b, r.bytes_read)
            })),
        }
    }

    /// The reader back, once every batch was taken (None: the reading thread panicked).
    fn finish(self) -> Option<LogReader> {
        match self {
            Source::Thread { rx, handle } => {
                drop(rx);
                handle.join().ok()
            }
            Source::Inline { r, .. } => Some(*r),
        }
    }
}

/// [`analyze_with`], choosing where the log is read, and whether per-region statistics (the
/// rows of `regions.csv`, box splits, memberships) are computed; without them the report still
/// has every bin, node class, visibility group count and coverage rate.
pub fn analyze_on(
    path: &Path,
    config: &Config,
    progress: &mut dyn Progress,
    reading: Reading,
    region_rows: bool,
) -> Result<Report> {
    let r = LogReader::open(path)?;
    let log_sha256 = hash_beside(path);
    analyze_reader(
        path,
        r,
        config,
        progress,
        reading,
        region_rows,
        Vec::new(),
        log_sha256,
    )
}

/// [`analyze`] of a log held in memory (`name` stands for it in messages and in the
/// summary), read in the calling thread: for logs that never were files, and the fuzz target.
pub fn analyze_bytes(
    name: &Path,
    data: Vec<u8>,
    config: &Config,
    region_rows: bool,
) -> Result<Report> {
    use sha2::{Digest, Sha256};
    let sha = Sha256::digest(&data)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>();
    let r = LogReader::from_reader(name, std::io::Cursor::new(data))?;
    analyze_reader(
        name,
        r,
        config,
        &mut (),
        Reading::Inline,
        region_rows,
        Vec::new(),
        || Ok(sha),
    )
}

/// The replay of an open log, with `folds` after planscope's; `log_sha256` gives the log's
/// hash once the reading is done.
#[allow(clippy::too_many_arguments)]
fn analyze_reader(
    path: &Path,
    r: LogReader,
    config: &Config,
    progress: &mut dyn Progress,
    reading: Reading,
    region_rows: bool,
    folds: Vec<Box<dyn Fold>>,
    log_sha256: impl FnOnce() -> Result<String>,
) -> Result<Report> {
    let config = &config.for_run(&r.start);
    for w in &r.warnings {
        progress.warn(&format!("{}: {w}", path.display()));
    }
    let (goal, offline) = problem_parts(&r, config)?;
    let start = r.start.clone();
    let mut replay = Replay::new(Setup {
        start: &start,
        config,
        goal,
        offline,
        region_rows,
        classes: true,
    });
    for f in folds {
        replay = replay.with_fold(f);
    }
    let file_len = r.file_len;
    let share_decoding = !config.regions.enabled && !config.needs_problem();
    let mut src = Source::new(r, reading, share_decoding);
    let log_err = |message: String| Error::Log {
        path: path.into(),
        message,
    };
    while let Some(batch) = src.next() {
        let (items, read) = batch?;
        progress.update(read, file_len);
        for item in items {
            match item.decode(path)? {
                Item::End(e) => replay.end(e),
                Item::Event {
                    sequence,
                    log_time,
                    event,
                } => replay
                    .push(sequence, log_time, &event)
                    .map_err(|e| log_err(e.to_string()))?,
            }
        }
    }
    let r = src
        .finish()
        .ok_or_else(|| log_err("the reading thread panicked".into()))?;
    progress.update(r.file_len, r.file_len);
    if r.truncated {
        let cut = match r.salvaged {
            0 => String::new(),
            n => format!(
                ", and {n} messages of the chunk the end of the file cuts (whole records; the chunk's CRC cannot check them)"
            ),
        };
        progress.warn(&format!(
            "{}: log is truncated (no footer or no /run/end); analysed up to its last complete chunk{cut}",
            path.display()
        ));
    }
    let mut findings = replay.finish();
    findings.truncated = r.truncated;
    let log_sha256 = log_sha256()?;
    let mut report = Report::new(path, &start, log_sha256, config.clone(), findings);
    report.summary.stop_at = r.metadata.get(STOP_AT_METADATA).cloned();
    Ok(report)
}

/// Name of the metadata record in which `record --stop-at` keeps its decision.
pub const STOP_AT_METADATA: &str = "planscope.stop-at";
