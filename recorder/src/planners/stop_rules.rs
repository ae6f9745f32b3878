//! Stop rules: when a run ends (nodes, iterations, time, solved queries, an interrupt).

use planscope_schemas::StopReason;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// The longest time limit a run takes, in seconds (about 31 years): past it a limit is surely a
/// typo, and `Duration::from_secs_f64` panics somewhere above 1.8e19.
pub const MAX_TIME_S: f64 = 1e9;

/// Checks a time limit in seconds: finite, positive and at most [`MAX_TIME_S`].
pub fn check_time_limit(t: f64) -> Result<Duration, String> {
    if t.is_finite() && t > 0.0 && t <= MAX_TIME_S {
        Ok(Duration::from_secs_f64(t))
    } else {
        Err(format!(
            "{t}: must be a positive number of seconds, at most {MAX_TIME_S:e}"
        ))
    }
}

/// Stop rules and run settings.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Seed of the run's ChaCha8 RNG.
    pub seed: u64,
    /// Stop after this many nodes.
    pub max_nodes: Option<u64>,
    /// Stop after this many iterations.
    pub max_iterations: Option<u64>,
    /// Stop after this long.
    pub max_time: Option<Duration>,
    /// Stop once every witness query is solved.
    pub stop_when_solved: bool,
    /// Witness queries are tried every this many new nodes (one bin).
    pub query_every: u64,
    /// Set from outside (Ctrl-C) to stop.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Measure phase times (false under the logical clock, where no wall time is written).
    pub timing: bool,
    /// Nodes so far, published for a progress display (one relaxed store per node).
    pub progress: Option<Arc<AtomicU64>>,
    /// Set once, when every witness query has first been solved (for a summary line).
    pub first_solution: Option<Arc<OnceLock<FirstSolution>>>,
}

/// When a run first had every witness query solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstSolution {
    /// Nodes then.
    pub nodes: u64,
    /// Collision checks made until then.
    pub checks: u64,
    /// Iteration then.
    pub iteration: u64,
    /// Time from the start of planning.
    pub elapsed: Duration,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            seed: 1,
            max_nodes: Some(500),
            max_iterations: None,
            max_time: None,
            stop_when_solved: false,
            query_every: 20,
            interrupt: None,
            timing: true,
            progress: None,
            first_solution: None,
        }
    }
}

/// Iterations a run may take when no `--iterations` is given: whatever the other rules, no run
/// goes on forever (a planner that keeps few of its samples, like visibility-PRM, may never
/// reach a node count). At least [`MIN_ITERATION_CAP`], and [`ITERATIONS_PER_NODE`] per node
/// asked for.
pub const MIN_ITERATION_CAP: u64 = 1_000_000;

/// See [`MIN_ITERATION_CAP`].
pub const ITERATIONS_PER_NODE: u64 = 1000;

impl RunConfig {
    /// The iteration limit in force: `max_iterations`, or the default cap.
    pub fn iteration_cap(&self) -> u64 {
        self.max_iterations.unwrap_or_else(|| {
            self.max_nodes
                .map_or(0, |n| n.saturating_mul(ITERATIONS_PER_NODE))
                .max(MIN_ITERATION_CAP)
        })
    }

    /// The first stop rule that holds for a run at `nodes` nodes and `iteration`, started at
    /// `started`, with `all_solved` telling whether every witness query is solved (`None`: the
    /// problem has none).
    pub fn stop_reason(
        &self,
        nodes: u64,
        iteration: u64,
        started: Instant,
        all_solved: Option<bool>,
    ) -> Option<StopReason> {
        if self
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            return Some(StopReason::Interrupted);
        }
        if self.max_nodes.is_some_and(|m| nodes >= m) {
            return Some(StopReason::Nodes);
        }
        if iteration >= self.iteration_cap() {
            return Some(StopReason::Iterations);
        }
        if self.max_time.is_some_and(|m| started.elapsed() >= m) {
            return Some(StopReason::Time);
        }
        if self.stop_when_solved && all_solved == Some(true) {
            return Some(StopReason::Solved);
        }
        None
    }

    /// Publishes the node count for a progress display.
    pub(crate) fn publish(&self, nodes: u64) {
        if let Some(p) = &self.progress {
            p.store(nodes, Ordering::Relaxed);
        }
    }
}
